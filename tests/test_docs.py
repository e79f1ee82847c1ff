"""The documentation runs: every ```bash / ```sh and ```python block of README.md and docs/*.md.

How (also in docs/plugins.md, "Documentation that runs"):
- Each page runs in its own temporary folder that looks like a checkout (the project's folders
  linked read-only in, ``results/`` copied, ``../shared`` linked when present), with ``HOME``
  there too, so nothing a block writes lands in the repository. Blocks of a page run in order
  and share that folder; Python blocks of a page share one namespace, as doctest does.
- A block followed directly by an ```` ```output ```` block must print what that block shows
  (doctest's rules: ``...`` stands for any text within a line, a line of only ``...`` for any
  lines; trailing spaces are ignored; the output may hold more before and after).
- A block whose lines hold ``# docs-test: skip — <reason>`` is not run and is reported as
  skipped with its reason (``pytest -rs`` lists them; the terminal summary counts them).
- Small-budget substitutions, applied to the text that runs and nowhere else:
  ``harness run …`` gets ``--scale 0.005`` (1 plan per batch) and ``make quick`` gets
  ``SCALE=0.005``; ``plans=N`` in Python gets
  ``plans=2``. A block that reads ``../shared`` is skipped when the shared data are absent, and
  a Python block that needs an optional extra (TorchRL, SB3, ...) when it is not installed.
- Figures stated in prose are checked against what the code computes (``FIGURES`` below).
"""

from __future__ import annotations

import contextlib
import functools
import io
import os
import re
import shutil
import subprocess
import sys
import types
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from filelock import FileLock

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("HARNESS_SHARED", REPO.parent / "shared"))
#: README, CONTRIBUTING and every docs page (the dated studies of docs/lab-notes/ record how
#: a figure was measured; they are not instructions)
PAGES = [REPO / "README.md", REPO / "CONTRIBUTING.md",
         *sorted(p for p in (REPO / "docs").rglob("*.md") if "lab-notes" not in p.parts)]
RUN_LANGS = {"bash": "bash", "sh": "bash", "shell": "bash", "python": "python", "py": "python"}
SKIP = re.compile(r"#\s*docs-test:\s*skip\b\s*[—–:-]*\s*(.*)$")
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([\w+-]*)")
#: folders and files of the checkout linked into each page's folder (read-only use)
LINKED = ["harness", "plugins", "suites", "examples", "docs", "tests", "pyproject.toml",
          "Makefile", "constraints.txt", "README.md", ".venv"]
BLOCK_TIMEOUT_S = 300
#: packages of the optional extras: a Python block that needs one that is missing is skipped
OPTIONAL_MODULES = {"torchrl", "tensordict", "stable_baselines3", "supersuit", "ray", "pyais"}


@dataclass
class Block:
    page: Path
    line: int  # 1-based line of the opening fence
    lang: str  # "bash" or "python"
    text: str
    skip: str | None = None
    expect: str | None = None  # the ```output block right after it, if any

    @property
    def id(self) -> str:
        return f"{self.page.relative_to(REPO)}:{self.line}"


def collect_blocks(page: Path) -> list[Block]:
    """Every fenced block of ``page`` in a language that runs (bash/sh, python)."""
    lines = page.read_text().splitlines()
    blocks, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = m.group(1), m.group(2), m.group(3).lower()
        j = i + 1
        while j < len(lines) and not lines[j].strip().startswith(fence):
            j += 1
        body = [ln[len(indent):] if ln.startswith(indent) else ln.lstrip() for ln in lines[i + 1:j]]
        if lang in RUN_LANGS:
            text = "\n".join(body) + "\n"
            reasons = [s.group(1).strip() for ln in body if (s := SKIP.search(ln))]
            skip = (reasons[0] or "marked docs-test: skip") if reasons else None
            blocks.append(Block(page, i + 1, RUN_LANGS[lang], text, skip))
        elif lang == "output" and blocks and blocks[-1].page == page and _adjacent(lines, blocks[-1], i):
            blocks[-1].expect = "\n".join(body) + "\n"
        i = j + 1
    return blocks


def _adjacent(lines: list[str], block: Block, fence_index: int) -> bool:
    """True when only blank lines separate ``block``'s closing fence from line ``fence_index``."""
    k = fence_index - 1
    while k >= 0 and not lines[k].strip():
        k -= 1
    return k >= block.line and lines[k].strip().startswith(("```", "~~~")) and \
        k == block.line + block.text.count("\n")


def output_matches(expected: str, actual: str) -> bool:
    """doctest-style: ``...`` is any text in a line, a line of ``...`` any lines."""
    parts = []
    for line in expected.rstrip("\n").splitlines():
        line = line.rstrip()
        if line.strip() == "...":
            parts.append(r"(?:[^\n]*\n)*?")
        else:
            parts.append(re.escape(line).replace(r"\.\.\.", r"[^\n]*") + r"\n")
    actual = "\n".join(ln.rstrip() for ln in actual.splitlines()) + "\n"
    return re.search("(?m)^" + "".join(parts), actual) is not None


BLOCKS = [b for page in PAGES for b in collect_blocks(page)]


def substitute(block: Block) -> str:
    """The documented small-budget substitutions (module docstring)."""
    text = block.text
    if block.lang == "bash":
        def scale(m: re.Match) -> str:
            line = re.sub(r"\s--scale[ =]\S+", "", m.group(0))
            return line + " --scale 0.005"

        text = re.sub(r"^[ \t]*(?:\S*/)?harness run [^\n#]*?(?=\s*(?:#.*)?$)", scale, text, flags=re.M)
        text = re.sub(r"^([ \t]*make quick)\b", r"\1 SCALE=0.005", text, flags=re.M)
    else:
        text = re.sub(r"\bplans=\d+", "plans=2", text)
    return text


@dataclass
class PageState:
    folder: Path
    namespace: dict[str, Any] = field(default_factory=dict)
    done: dict[int, str] = field(default_factory=dict)  # line -> "ok" | "failed" | "skipped"


_STATE: dict[Path, PageState] = {}


@functools.cache
def _tracked_results() -> list[str]:
    """The folders of results/ that git tracks (all of them without git)."""
    if not (REPO / "results").is_dir():
        return []
    folders = sorted(p.name for p in (REPO / "results").iterdir() if p.is_dir())
    if shutil.which("git") is None:
        return folders
    out = subprocess.run(["git", "ls-files", "results"], cwd=REPO, capture_output=True,
                         text=True, timeout=60)
    if out.returncode != 0:
        return folders
    tracked = {line.split("/")[1] for line in out.stdout.splitlines() if line.count("/") >= 2}
    return [f for f in folders if f in tracked]


def _page_folder(page: Path, root: Path) -> Path:
    work = root / page.stem / "work"
    work.mkdir(parents=True)
    for name in LINKED:
        if (REPO / name).exists():
            (work / name).symlink_to(REPO / name)
    for name in _tracked_results():  # not a local run's results/quick, which pages make anew
        shutil.copytree(REPO / "results" / name, work / "results" / name, symlinks=False,
                        ignore=shutil.ignore_patterns("*.pt", "latest.json"))
    if SHARED.is_dir():
        (work.parent / "shared").symlink_to(SHARED)
    (work / "home").mkdir()
    return work


def _run_bash(block: Block, work: Path) -> None:
    env = {**os.environ, "HOME": str(work / "home"), "PATH": f"{Path(sys.executable).parent}:"
           f"{os.environ.get('PATH', '')}", "MPLBACKEND": "Agg"}
    script = "set -eo pipefail\n" + substitute(block)
    out = subprocess.run(["bash", "-c", script], cwd=work, env=env, capture_output=True, text=True,
                         timeout=BLOCK_TIMEOUT_S)
    if out.returncode != 0:
        pytest.fail(f"{block.id} (bash) exited {out.returncode}\n--- block as run ---\n{script}"
                    f"--- stdout ---\n{out.stdout[-3000:]}\n--- stderr ---\n{out.stderr[-3000:]}",
                    pytrace=False)
    _check_output(block, out.stdout + out.stderr)


def _check_output(block: Block, printed: str) -> None:
    if block.expect is not None and not output_matches(block.expect, printed):
        pytest.fail(f"{block.id} printed other than its ```output block says\n--- expected ---\n"
                    f"{block.expect}--- printed ---\n{printed[-3000:]}", pytrace=False)


def _run_python(block: Block, state: PageState) -> None:
    code = compile(substitute(block), f"{block.id}", "exec")
    cwd = os.getcwd()
    os.chdir(state.folder)
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed):
            exec(code, state.namespace)  # noqa: S102 - the project's own documentation
    finally:
        os.chdir(cwd)
        sys.stdout.write(printed.getvalue())
    _check_output(block, printed.getvalue())


def _needs_shared(block: Block) -> bool:
    return "../shared" in block.text and not SHARED.is_dir()


def _run(block: Block, root: Path) -> None:
    state = _STATE.get(block.page)
    if state is None:
        state = _STATE[block.page] = PageState(_page_folder(block.page, root))
        # a real module, so that classes defined on the page work (dataclasses look it up)
        module = types.ModuleType("docs_" + re.sub(r"\W", "_", block.page.stem))
        sys.modules[module.__name__] = module
        state.namespace = module.__dict__
    for earlier in (b for b in BLOCKS if b.page == block.page and b.line < block.line):
        if earlier.line not in state.done:  # a page's blocks run in order, whatever -k selects
            _execute(earlier, state, quiet=True)
        if state.done[earlier.line] == "failed":
            pytest.fail(f"{block.id}: an earlier block of the page failed ({earlier.id})",
                        pytrace=False)
    _execute(block, state, quiet=False)


def _execute(block: Block, state: PageState, quiet: bool) -> None:
    if block.skip or _needs_shared(block):
        state.done[block.line] = "skipped"
        if not quiet:
            pytest.skip(f"docs-test: skip — {block.skip}" if block.skip
                        else f"needs ../shared, which is absent ({SHARED})")
        return
    try:
        if block.lang == "bash":
            _run_bash(block, state.folder)
        else:
            _run_python(block, state)
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.split(".")[0] in OPTIONAL_MODULES:  # an extra not installed
            state.done[block.line] = "skipped"
            if not quiet:
                pytest.skip(f"needs the optional package {exc.name.split('.')[0]} (an extra)")
            return
        state.done[block.line] = "failed"
        if quiet:
            return
        raise
    except BaseException:
        state.done[block.line] = "failed"
        if quiet:
            return
        raise
    state.done[block.line] = "ok"


def _venv_up_to_date() -> None:
    """Pages run ``make …`` in a folder that links this checkout's ``.venv``: were its stamp
    older than pyproject.toml, make would reinstall through the link and leave console
    scripts whose ``#!`` names the temporary folder. Bring it up to date here, by its path."""
    if shutil.which("make") is None or not (REPO / ".venv" / ".installed").exists():
        return
    with FileLock(str(REPO / ".venv" / ".harness-docs-setup.lock"), timeout=1800):  # xdist workers
        stale = subprocess.run(["make", "-q", "setup"], cwd=REPO, capture_output=True, timeout=60)
        if stale.returncode != 0:
            subprocess.run(["make", "-s", "setup"], cwd=REPO, check=True, timeout=1800)


@pytest.fixture(scope="module")
def docs_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    _venv_up_to_date()
    return tmp_path_factory.mktemp("docs")


def _git_status() -> str | None:
    if shutil.which("git") is None:
        return None
    out = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=REPO,
                         capture_output=True, text=True, timeout=60)
    return out.stdout if out.returncode == 0 else None


_STATUS_BEFORE = _git_status()


def test_blocks_were_found() -> None:
    assert len(BLOCKS) >= 40, f"only {len(BLOCKS)} runnable blocks found"
    assert {b.lang for b in BLOCKS} == {"bash", "python"}
    for b in BLOCKS:
        if b.skip is not None:
            assert len(b.skip) >= 10, f"{b.id}: a skip needs a reason (# docs-test: skip — why)"


@pytest.mark.parametrize("block", [  # one xdist worker per page: its blocks share one namespace
    pytest.param(b, id=b.id, marks=pytest.mark.xdist_group(f"docs-{b.page.name}")) for b in BLOCKS])
def test_doc_block_runs(block: Block, docs_root: Path) -> None:
    _run(block, docs_root)
    if block is [b for b in BLOCKS if b.page == block.page][-1] and _STATUS_BEFORE is not None:
        # each page's last block checks the checkout too: under xdist the final check below
        # can run on another worker before this page's blocks have
        after = _git_status()
        assert after == _STATUS_BEFORE, f"{block.page.name}'s blocks changed the checkout:\n{after}"


# -- figures stated in prose, checked against the code -------------------------------------------
def _water(name: str, **params: Any) -> float:
    from harness.maps import load_map

    return 100 * load_map(name, **params).water_fraction


@functools.cache
def _figure_plans() -> dict[str, Any]:
    """The README / planners.md figure's plans: clearance (degrees) and points kept."""
    from harness.maps import load_map
    from harness.planning import path_clearance_deg
    from harness.registry import get_registry

    reg = get_registry()
    halifax = load_map("halifax")
    out: dict[str, Any] = {}
    for name in ("floyd", "modified-floyd"):
        res = reg.create("planner", name).prepare(halifax).plan((-63.5063, 44.6125), (-63.5389, 44.5887))
        out[name] = path_clearance_deg(halifax, res.path)
        for simp in ("rdp", "lardp"):
            out[f"{name}+{simp}"] = float(len(reg.create("simplifier", simp).simplify(res.path, halifax)))
    return out


def _summary_ratd(folder: str, label: str, augmentation: str, test_map: str,
                  column: str = "ratd_mean", **where: Any) -> float:
    import pandas as pd

    df = pd.read_csv(REPO / "results" / "reference" / folder / "summary.csv")
    m = (df["label"] == label) & (df["augmentation"] == augmentation) & (df["test_map"] == test_map)
    for k, v in where.items():
        m &= df[k] == v
    assert m.sum() == 1, f"{folder}: {m.sum()} summary rows for {label}/{augmentation}/{test_map} {where}"
    return float(df.loc[m, column].iloc[0])


@dataclass
class Figure:
    page: str
    text: str  # must appear on the page (regex); group 1 (and 2) are the stated figure(s)
    compute: Any  # () -> float or tuple of floats, in the page's unit
    tolerance: float


FIGURES = [
    Figure("docs/maps.md", r"--out h\.npz\s+# 400 x 300 px, water ([\d.]+) %",
           lambda: _water("halifax", resolution=0.0005), 0.05),
    Figure("docs/maps.md", r"--out m\.npz\s+# 800 x 400 px, water ([\d.]+) %",
           lambda: _water("montreal", resolution=0.0005), 0.05),
    Figure("docs/planners.md", r"`floyd` hugs the shore \(minimum clearance ([\d.]+)°\) where "
           r"`modified-floyd` goes round the\nother side of the island with ([\d.]+)°",
           lambda: (_figure_plans()["floyd"], _figure_plans()["modified-floyd"]), 0.00005),
    Figure("docs/planners.md", r"`rdp` keeps (\d+) points and one of\nits segments cuts across a "
           r"point of land, `lardp` keeps (\d+)",
           lambda: (_figure_plans()["floyd+rdp"], _figure_plans()["floyd+lardp"]), 0),
    Figure("docs/results.md", r"IQM A1 ([\d.]+) → ([\d.]+) % on Halifax",
           lambda: (_summary_ratd("paper-generalization-small", "A1", "none", "halifax", "ratd_iqm"),
                    _summary_ratd("paper-generalization-small", "A2", "sar", "halifax", "ratd_iqm")), 0.05),
    Figure("docs/results.md", r"\(([\d.]+) % vs ([\d.]+) % without, [\d.]+ % with HER",
           lambda: (_mean_vertical("sar"), _mean_vertical("none")), 0.05),
    Figure("docs/results.md", r"IQM ([\d.]+) % in `defaults-grid`",
           lambda: _summary_ratd("defaults-grid", "dqn", "none", "toy-horizontal", "ratd_iqm"), 0.05),
]


def _mean_vertical(aug: str) -> float:
    import pandas as pd

    df = pd.read_csv(REPO / "results" / "reference" / "paper-toy-sar-small" / "summary.csv")
    part = df[(df["label"] == "DQN") & (df["augmentation"] == aug) & (df["test_map"] == "toy-vertical")]
    assert len(part) == 1, part
    return float(part["ratd_mean"].iloc[0])


@pytest.mark.parametrize("fig", FIGURES, ids=[f"{f.page}:{f.text[:30]}" for f in FIGURES])
def test_figure_in_prose_matches_the_code(fig: Figure) -> None:
    text = (REPO / fig.page).read_text()
    m = re.search(fig.text, text)
    assert m, f"{fig.page} no longer states {fig.text!r}: update the page or this check"
    stated = tuple(float(g) for g in m.groups())
    computed = fig.compute()
    computed = computed if isinstance(computed, tuple) else (computed,)
    assert len(stated) == len(computed)
    for text, c in zip(m.groups(), computed):
        decimals = len(text.split(".")[1]) if "." in text else 0
        rounding = 0.5 * 10 ** -decimals if decimals else 0.0
        assert abs(float(text) - c) <= fig.tolerance + rounding, (
            f"{fig.page} says {text}, the code gives {c:.5g} ({fig.text!r})")


def results_tables(page: Path) -> list[tuple[str, int, list[str], list[list[str]]]]:
    """Markdown tables of agents (first header "agent" or empty) under a heading that names a
    committed results folder ``results/reference/<name>/``: (name, line, headers, rows)."""
    lines = page.read_text().splitlines()
    out, folder, i = [], None, 0
    while i < len(lines):
        if lines[i].startswith("#"):
            m = re.search(r"`results/reference/([\w.-]+)/`", lines[i])
            folder = m.group(1) if m else None
        if folder and lines[i].startswith("|") and i + 1 < len(lines) and lines[i + 1].startswith("| ---"):
            headers = [c.strip() for c in lines[i].strip("|").split("|")]
            rows, j = [], i + 2
            while j < len(lines) and lines[j].startswith("|"):
                rows.append([c.strip() for c in lines[j].strip("|").split("|")])
                j += 1
            if headers[0] in ("agent", ""):
                out.append((folder, i + 1, headers, rows))
            i = j
            continue
        i += 1
    return out


RESULT_TABLES = [(page, *tab) for page in PAGES for tab in results_tables(page)]


@pytest.mark.parametrize("page,folder,line,headers,rows", RESULT_TABLES,
                         ids=[f"{p.relative_to(REPO)}:{ln}" for p, _, ln, _, _ in RESULT_TABLES])
def test_results_tables_match_the_committed_summaries(page, folder, line, headers, rows) -> None:
    """Each RATD in an agent x test-map table equals the committed summary's mean over seeds."""
    import pandas as pd

    summary = pd.read_csv(REPO / "results" / "reference" / folder / "summary.csv")
    maps = set(summary["test_map"])
    checked = 0
    for row in rows:
        name = re.sub(r"\(.*?\)", "", row[0].replace("*", "")).strip()
        aug = next((a for a in ("sar", "her") if f"+ {a.upper()}" in name), "none")
        label = name.split()[0]
        for header, cell in zip(headers[1:], row[1:]):
            test_map = re.sub(r"\(.*?\)", "", header).strip().lower()
            number = re.match(r"\**([\d.]+)", cell)
            if test_map not in maps or not number:
                continue
            part = summary[(summary["label"] == label) & (summary["augmentation"] == aug)
                           & (summary["test_map"] == test_map)]
            assert len(part) == 1, f"{page.name}:{line}: no single summary row for {row[0]!r} on {test_map}"
            text = number.group(1)
            decimals = len(text.split(".")[1]) if "." in text else 0
            assert abs(float(text) - part["ratd_mean"].iloc[0]) <= 0.5 * 10 ** -decimals + 1e-9, (
                f"{page.name}:{line}: {row[0]!r} on {test_map} says {text}, "
                f"results/reference/{folder}/summary.csv has {part['ratd_mean'].iloc[0]:.2f}")
            checked += 1
    assert checked >= 4, f"{page.name}:{line}: only {checked} figures matched a summary row"


def test_results_doc_claims_tables_are_generated_not_written() -> None:
    """docs/results.md's claims tables are what `harness claims` gives on the committed results."""
    from harness.runner import docs_tables

    text = (REPO / "docs" / "results.md").read_text()
    assert len(docs_tables.BLOCK.findall(text)) >= 5
    assert docs_tables.regenerate(text, REPO) == text, \
        "run python -m harness.runner.docs_tables and commit docs/results.md"
    assert docs_tables.main(["--check", "--root", str(REPO)]) == 0


def test_docs_leave_the_repository_unchanged() -> None:
    """Runs after the blocks (file order): following the docs never modifies tracked files."""
    after = _git_status()
    if _STATUS_BEFORE is None or after is None:
        pytest.skip("not a git checkout")
    assert after == _STATUS_BEFORE, f"the docs tests changed the checkout:\n{after}"


@pytest.mark.parametrize("env_path,section", [
    ("harness.envs.nav.env:VesselNavEnv", "## harness/VesselNav-v0"),
    ("harness.envs.grid_world:GridWorldEnv", "## harness/GridWorld-v0"),
])
def test_every_env_parameter_is_documented(env_path: str, section: str) -> None:
    """The env class's docstring (Gymnasium's convention: its reference) and the parameter
    table of docs/environments.md name every argument of the constructor."""
    import importlib
    import inspect

    module, _, name = env_path.partition(":")
    cls = getattr(importlib.import_module(module), name)
    params = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    doc = (REPO / "docs" / "environments.md").read_text()
    part = doc[doc.index(section):]
    nxt = part.find("\n## ", 1)
    part = part if nxt < 0 else part[:nxt]
    missing = [p for p in params if f"| `{p}` |" not in part]
    assert not missing, f"docs/environments.md {section} lacks {missing}"
    if cls.__name__ == "VesselNavEnv":
        assert not [p for p in params if f"``{p}``" not in (cls.__doc__ or "")]


def test_output_blocks_match_doctest_style() -> None:
    printed = "header\nharness 0.1.0: 12 maps\n  halifax  1000 x 750\n  montreal 800 x 400\nend\n"
    assert output_matches("harness ...: 12 maps\n", printed)
    assert output_matches("header\n...\nend\n", printed)
    assert output_matches("  halifax  1000 x 750   \n", printed)
    assert not output_matches("harness ...: 13 maps\n", printed)
    assert not output_matches("end\nheader\n", printed)
    lines = ["```bash", "echo hi", "```", "", "```output", "hi", "```"]
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "x.md"
        page.write_text("\n".join(lines) + "\n")
        blocks = collect_blocks(page)
    assert len(blocks) == 1 and blocks[0].expect == "hi\n"


def test_the_readme_fits_a_screen_or_two():
    """Issue "The product's face": the README is at most 1,300 words (reference material and
    run logs live in docs/)."""
    words = len((REPO / "README.md").read_text().split())
    assert words <= 1300, f"README.md has {words} words"


def test_the_docs_site_builds_strict(tmp_path):
    """`make docs`: mkdocs-material with mkdocstrings, every page in the nav, no warning (a
    broken anchor, a missing page, a docstring mkdocstrings cannot read fails the build)."""
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(tmp_path / "site")],
                       cwd=REPO, capture_output=True, text=True, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "site" / "reference" / "api" / "index.html").read_text().count("register_agents") >= 1


def _suite_blocks() -> list[tuple[str, str]]:
    out = []
    for page in PAGES:
        for i, block in enumerate(re.findall(r"```yaml\n(.*?)```", page.read_text(), re.S)):
            if re.search(r"^name:", block, re.M) and re.search(r"^agents:", block, re.M):
                out.append((f"{page.relative_to(REPO)}#{i}", block))
    return out


@pytest.mark.parametrize("where,block", _suite_blocks(), ids=[w for w, _ in _suite_blocks()])
def test_suite_files_shown_in_the_docs_are_valid(where: str, block: str) -> None:
    """A suite file a page shows (a ```yaml block with name: and agents:) loads and expands."""
    from harness.suite.cells import expand
    from harness.suite.load import parse_suite

    assert expand(parse_suite(block, where))
