"""The README's main job on a fresh clone: `make quick` must not meet committed results, and a
second `make quick` is not an error (it resumes: finished cells are kept, the leaderboard printed).
"""

from __future__ import annotations

import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO_ROOT = Path(__file__).resolve().parents[1]

SUITES = sorted(p for p in (REPO_ROOT / "suites").glob("*.yaml") if not p.name.endswith(".claims.yaml"))


def _git(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, timeout=30)


@pytest.fixture(scope="module")
def git_checkout() -> None:
    if shutil.which("git") is None or _git("rev-parse", "--is-inside-work-tree").returncode != 0:
        pytest.skip("not a git checkout")


@pytest.mark.parametrize("suite", SUITES, ids=[p.stem for p in SUITES])
def test_no_suite_default_output_folder_is_tracked(suite: Path, git_checkout: None) -> None:
    """`harness run SUITE` writes results/<suite name>/; a tracked file there would make the
    first run on a fresh clone refuse to start (and a user's run would overwrite references)."""
    name = yaml.safe_load(suite.read_text())["name"]
    tracked = _git("ls-files", f"results/{name}").stdout.split()
    assert not tracked, (f"{len(tracked)} tracked file(s) in results/{name}/, the default output of "
                         f"{suite.name}; committed results belong in results/reference/{name}/")
    assert not _git("check-ignore", "-q", f"results/{name}/leaderboard.csv").returncode, (
        f"results/{name}/ is not git-ignored: a user's run would show up as changes")


def _make_quick_command(out: Path) -> list[str]:
    """The command `make quick` runs (from the Makefile itself, so the test follows it)."""
    if shutil.which("make") is None:
        pytest.skip("make not installed")
    dry = subprocess.run(["make", "-n", "-s", "-o", ".venv/.installed", "quick", "SCALE=0.005",
                          f"OUT={out}"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=30)
    assert dry.returncode == 0, dry.stderr
    lines = [ln for ln in dry.stdout.splitlines() if "harness run" in ln]
    assert len(lines) == 1, dry.stdout
    cmd = shlex.split(lines[0])
    assert cmd[0].endswith("harness")
    return [sys.executable, "-m", "harness.cli", *cmd[1:]]  # this interpreter's harness


def test_make_quick_twice_runs_then_resumes(tmp_path: Path) -> None:
    out = tmp_path / "quick"
    cmd = [*_make_quick_command(out), "--quiet", "--no-plots"]
    first = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr[-2000:]
    assert (out / "leaderboard.csv").is_file()
    assert " 0 kept" in first.stdout
    second = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr[-2000:]
    assert "0 cell(s) run" in second.stdout and "0 failed" in second.stdout
    assert "ratd" in second.stdout  # the leaderboard is printed again


REFERENCE = REPO_ROOT / "results" / "reference"
REFERENCE_RUNS = sorted(p.parent for p in REFERENCE.glob("*/suite.json"))


@pytest.mark.parametrize("folder", REFERENCE_RUNS, ids=[p.name for p in REFERENCE_RUNS])
def test_committed_reference_results_are_marked_read_only(folder: Path) -> None:
    from harness.runner.reference import REFERENCE_MARKER

    assert (folder / REFERENCE_MARKER).is_file(), f"{folder} lacks its {REFERENCE_MARKER} marker"


def _cells_of_stored_suite(text: str) -> set[str]:
    from harness.runner.folder import stored_suite_cells

    return {cell.dirname for cell in stored_suite_cells(text)}


RUNS_WITH_CELLS = [p for p in REFERENCE_RUNS if (p / "cells").is_dir()]


@pytest.mark.parametrize("folder", RUNS_WITH_CELLS, ids=[p.name for p in RUNS_WITH_CELLS])
def test_committed_reference_results_hold_every_cell_of_their_suite(folder: Path) -> None:
    """A reference folder is a finished run: an unfinished one installed by mistake would give
    docs/results.md tables and claims over fewer seeds than its suite names."""
    import json

    want = _cells_of_stored_suite(json.loads((folder / "suite.json").read_text())["suite"])
    have = {p.parent.name for p in (folder / "cells").glob("*/result.json")}
    assert want - have == set(), f"{folder.name}: {len(want - have)} of {len(want)} cells missing"
    assert have - want == set(), f"{folder.name}: cells its suite does not name: {sorted(have - want)[:3]}"


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    return {str(p): (p.stat().st_mtime_ns, p.stat().st_size) for p in folder.rglob("*") if p.is_file()}


def test_no_command_writes_into_a_reference_folder(tmp_path: Path, capsys) -> None:
    import shutil as sh

    from harness.cli import main

    if not REFERENCE_RUNS:
        pytest.skip("no committed reference results")
    ref = tmp_path / "reference" / REFERENCE_RUNS[0].name
    sh.copytree(REFERENCE_RUNS[0], ref)
    before = _snapshot(ref)
    assert main(["leaderboard", str(ref)]) == 0  # reading is fine
    assert "ratd" in capsys.readouterr().out
    for argv in (["leaderboard", str(ref), "--write"], ["plot", str(ref)], ["report", str(ref)],
                 ["run", str(ref / "suite.yaml"), "--resume", "--out", str(ref)]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and "committed reference results" in err, err
    assert _snapshot(ref) == before
    assert main(["plot", str(ref), "--out", str(tmp_path / "figs")]) == 0
    assert main(["report", str(ref), "--out", str(tmp_path / "r.html"), "--episodes", "0"]) == 0
    assert _snapshot(ref) == before and (tmp_path / "r.html").is_file()


UNFINISHED_RUNS = sorted(p.parent for p in (REPO_ROOT / "results" / "unfinished").glob("*/suite.json"))


@pytest.mark.parametrize("folder", UNFINISHED_RUNS, ids=[p.name for p in UNFINISHED_RUNS])
def test_unfinished_runs_can_be_resumed(folder: Path) -> None:
    """results/unfinished/NAME is a stopped run kept for `harness run --resume`: its cells are
    its suite's, and a finished one belongs in results/reference/ instead."""
    import json

    from harness.runner.reference import REFERENCE_MARKER

    want = _cells_of_stored_suite(json.loads((folder / "suite.json").read_text())["suite"])
    have = {p.parent.name for p in (folder / "cells").glob("*/result.json")}
    assert have - want == set(), f"{folder.name}: cells its suite does not name: {sorted(have - want)[:3]}"
    assert have != want, f"{folder.name} is finished: install it into results/reference/{folder.name}/"
    assert not (folder / REFERENCE_MARKER).exists(), "a reference marker would refuse --resume"
