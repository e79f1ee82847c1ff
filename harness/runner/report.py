"""``harness report DIR``: one self-contained HTML page per results folder.

The page opens from disk and fetches nothing: tables are HTML (sortable by a few lines of
inline JavaScript), pictures are PNGs embedded as ``data:`` URIs. It shows the summary and the
leaderboard with their intervals, the figures of ``harness plot``, every cell's learning curve
(the kept batch marked), where each agent's plans fail on the real map, rendered first and last
frames of an episode of the best and the worst cell, and the provenance of every cell (suite
file, versions, git commit, seeds, hyper-parameters and preset). Missing or damaged cells are
named on the page, never skipped silently.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import math
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.cache import atomic_write_text
from harness.errors import ConfigError
from harness.runner.report_figures import (
    cell_name,
    failure_map_panels,
    learning_curves_png,
)
from harness.runner.results import read_result, read_suite_record


@dataclass
class ResultsFolder:
    """What a results folder holds, read defensively: damaged cells are listed, not dropped."""

    path: Path
    suite_text: str | None
    results: list[dict[str, Any]]
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> list[dict[str, Any]]:
        return [r for r in self.results if r.get("status") == "ok"]


def read_folder(path: str | Path) -> ResultsFolder:
    """Read ``suite.json`` and every ``cells/*/result.json``; refuse a folder that is not one."""
    path = Path(path)
    if not path.is_dir():
        raise ConfigError(f"{path} does not exist or is not a folder; give the output folder of "
                          "`harness run` (e.g. results/quick)")
    cells_dir = path / "cells"
    if not cells_dir.is_dir():
        raise ConfigError(f"{path} is not a results folder of `harness run` (no cells/ folder); "
                          "give the folder `harness run` wrote (e.g. results/quick)")
    problems: list[str] = []
    suite_text = None
    meta = path / "suite.json"
    if not (meta.exists() or meta.is_symlink()):
        problems.append("suite.json is missing: the suite file and cell rendering are not available")
    else:
        suite_text = read_suite_record(path)
        if suite_text is None:
            problems.append("suite.json is damaged; the suite file is not shown")
    results = []
    for cell_dir in sorted(p for p in cells_dir.iterdir() if p.is_dir()):
        res_path = cell_dir / "result.json"
        if not (res_path.exists() or res_path.is_symlink()):
            problems.append(f"cell {cell_dir.name}: no result.json (never finished; "
                            "`harness run SUITE --resume --out DIR` runs it)")
            continue
        res, problem = read_result(res_path)  # the one schema (harness.runner.results)
        if res is None:
            line = " ".join(str(problem).split())[:300]
            problems.append(f"cell {cell_dir.name}: result.json is damaged ({line}); "
                            "`harness run SUITE --resume --out DIR` reruns it")
            continue
        if res.get("status") != "ok":
            problems.append(f"cell {cell_dir.name}: {res.get('status', 'no status')} — "
                            f"{str(res.get('error', 'no error recorded'))[:300]}")
        res["_dir"] = cell_dir
        results.append(res)
    if any(ev.get("recorded") for r in results if r.get("status") == "ok"
           for ev in r["evaluation"].values()):
        from harness.runner.records import RecordsIndex, attach

        records = RecordsIndex(path)
        problems.extend(records.problems)
        for res in results:
            if res.get("status") == "ok" and not records.has(res):
                problems.append(f"cell {res['_dir'].name}: its per-plan records are missing or "
                                "damaged; `harness run SUITE --resume --out DIR` reruns it")
        results = [r for r in results if r.get("status") != "ok" or records.has(r)]
        attach(results, records)
    if not results and not problems:
        problems.append("no cells yet: the run has not finished any cell")
    return ResultsFolder(path, suite_text, results, problems)


# -- small HTML helpers ---------------------------------------------------------------------------
def _e(value: Any) -> str:
    return html.escape("" if value is None else str(value))


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        return f"{value:.1f}" if abs(value) >= 1 or value == 0 else f"{value:.3g}"
    return _e(value)


def sortable_table(df: pd.DataFrame, table_id: str, columns: list[str]) -> str:
    cols = [c for c in columns if c in df.columns]
    head = "".join(f'<th onclick="sortTable(\'{table_id}\', {i})">{_e(c)}</th>'
                   for i, c in enumerate(cols))
    rows = []
    for _, row in df[cols].iterrows():
        cells = []
        for c in cols:
            v = row[c]
            sort_key = "" if (isinstance(v, float) and math.isnan(v)) else v
            cells.append(f'<td data-v="{_e(sort_key)}">{_fmt(v)}</td>')
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<table class="sortable" id="{table_id}"><thead><tr>{head}</tr></thead>'
            f'<tbody>{"".join(rows)}</tbody></table>')


def _img(png: bytes, alt: str, width: int | None = None) -> str:
    data = base64.b64encode(png).decode()
    w = f' width="{width}"' if width else ""
    return f'<img alt="{_e(alt)}" src="data:image/png;base64,{data}"{w}>'


# -- sections -------------------------------------------------------------------------------------
def _figures(folder: ResultsFolder) -> list[tuple[str, bytes]]:
    """``harness plot``'s figures, drawn into a temporary folder (the results folder is never
    written by the report)."""
    from harness.runner.plots import write_figures

    with tempfile.TemporaryDirectory() as tmp:
        paths = write_figures(folder.path, fig_dir=Path(tmp))
        return [(p.stem, p.read_bytes()) for p in paths]


def _suite_cells(suite_text: str) -> dict[str, Any]:
    """The suite's cells by directory name (the budgets of a ``--scale`` run re-applied)."""
    from harness.suite.cells import expand
    from harness.suite.load import parse_suite
    from harness.suite.overrides import scale_suite

    suite = parse_suite(suite_text, "suite.json")
    m = re.search(r"^# --scale ([0-9.eE+-]+)\s*$", suite_text, flags=re.M)
    if m:
        suite = scale_suite(suite, float(m.group(1)))
    return {c.dirname: c for c in expand(suite)}


def _encode_frame(frame: np.ndarray, max_width: int = 900) -> bytes:
    import cv2

    img = np.asarray(frame, dtype=np.uint8)
    if img.shape[1] > max_width:
        scale = max_width / img.shape[1]
        img = cv2.resize(img, (max_width, max(1, round(img.shape[0] * scale))),
                         interpolation=cv2.INTER_AREA)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()


def render_episode(cell: Any, res: dict[str, Any], map_name: str,
                   max_steps: int = 5_000) -> tuple[bytes, bytes, str]:
    """First and last frame of the cell's first evaluation plan on ``map_name`` (the agent as
    kept: ``best.pt`` loaded), and a caption with the plan's outcome."""
    from harness.runner.cell import eval_seed, is_multi, kept_agent_env

    if is_multi(cell):
        raise ValueError("episodes of the multi-vessel env are not rendered here")
    tmap = next(m for m in cell.test_maps if m.display == map_name)
    env, agent = kept_agent_env(cell, tmap, res["_dir"], render_mode="rgb_array")
    try:
        obs, step_info = env.reset(seed=eval_seed(cell, tmap, "evaluate"))
        agent.begin_episode()
        first = env.render()
        steps = 0
        while True:
            obs, _r, terminated, truncated, step_info = env.step(agent.act(obs, explore=False))
            steps += 1
            if step_info.get("plan_ended", terminated or truncated) or steps >= max_steps:
                break
            if terminated or truncated:
                obs, _ = env.reset()
                agent.begin_episode()
        last = env.render()
        outcome = step_info.get("outcome", "?")
    finally:
        env.close()
    return (_encode_frame(first), _encode_frame(last),
            f"first evaluation plan: {outcome} after {steps} steps")


def _episodes(folder: ResultsFolder, limit: int) -> tuple[list[str], list[str]]:
    """HTML blocks of rendered episodes for the best and the worst cells, and notes."""
    notes: list[str] = []
    ok = [r for r in folder.ok if r.get("evaluation")]
    if limit <= 0 or not ok:
        return [], notes
    if folder.suite_text is None:
        return [], ["episodes are not rendered: suite.json is missing or damaged"]
    try:
        cells = _suite_cells(folder.suite_text)
    except Exception as exc:
        return [], [f"episodes are not rendered: the suite in suite.json no longer loads ({exc})"]

    def mean_ratd(r: dict[str, Any]) -> float:
        return float(np.mean([ev["ratd"] for ev in r["evaluation"].values()]))

    ranked = sorted(ok, key=mean_ratd, reverse=True)
    picks: list[tuple[str, dict[str, Any]]] = [("best", r) for r in ranked[:limit]]
    picks += [("worst", r) for r in ranked[::-1][:limit] if r not in ranked[:limit]]
    blocks = []
    for tag, res in picks:
        cell = cells.get(res.get("dirname", ""))
        name = cell_name(res)
        if cell is None:
            notes.append(f"{tag} cell {name}: not in the suite of suite.json any more; not rendered")
            continue
        map_name = max(res["evaluation"], key=lambda m: res["evaluation"][m]["ratd"]) if tag == "best" \
            else min(res["evaluation"], key=lambda m: res["evaluation"][m]["ratd"])
        try:
            first, last, caption = render_episode(cell, res, map_name)
        except Exception as exc:
            notes.append(f"{tag} cell {name} on {map_name}: not rendered — {exc}")
            continue
        blocks.append(
            f'<figure class="episode"><figcaption><b>{_e(tag)}</b>: {_e(name)} on {_e(map_name)} '
            f'(mean RATD {mean_ratd(res):.1f} %); {_e(caption)}</figcaption>'
            f'<div class="frames">{_img(first, f"{name} first frame", 440)}'
            f'{_img(last, f"{name} last frame", 440)}</div></figure>')
    return blocks, notes


def _provenance(folder: ResultsFolder) -> str:
    rows = []
    for res in folder.results:
        cfg = res.get("config", {})
        hp = res.get("hyperparameters") or {}
        values = hp.get("values") or {}
        params = cfg.get("agent", {}).get("params", {})
        details = json.dumps({"suite params": params, "resolved": values}, indent=1, default=str)
        pk = res.get("packages") or {}
        cpu = res.get("cpu") or {}
        cpu_text = " ".join(str(cpu[k]) for k in ("model", "capability") if cpu.get(k)) or "(not recorded)"
        rows.append(
            "<tr>" + "".join(f"<td>{_e(v)}</td>" for v in (
                res.get("dirname", res.get("_dir", Path("?")).name), res.get("status"),
                cfg.get("seed"), cfg.get("cell_seed"), hp.get("preset") or "(not recorded)",
                res.get("version"), (res.get("git_commit") or "")[:10], res.get("python"),
                ", ".join(f"{k} {v}" for k, v in pk.items()), cpu_text,
                f"{res.get('wall_s', float('nan')):.0f}"))
            + f"<td><details><summary>{len(values) or len(params)} values</summary>"
              f"<pre>{_e(details)}</pre></details></td></tr>")
    head = "".join(f"<th>{h}</th>" for h in ("cell", "status", "seed", "cell seed", "preset",
                                              "harness", "git commit", "python", "packages",
                                              "CPU", "wall s", "hyper-parameters"))
    return f'<table class="prov"><thead><tr>{head}</tr></thead><tbody>{"".join(rows)}</tbody></table>'


PAGE_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:1.5em;color:#222;max-width:1500px}
h1{font-size:1.5em}h2{margin-top:1.6em;border-bottom:1px solid #ccc;padding-bottom:.2em}
table{border-collapse:collapse;font-size:12px;margin:.5em 0}
th,td{border:1px solid #ddd;padding:2px 6px;text-align:right}
th{background:#f0f3f7;cursor:pointer;position:sticky;top:0}
td:first-child,th:first-child{text-align:left}
.prov td{text-align:left;vertical-align:top}
.warn{background:#fff4e5;border-left:4px solid #ff9800;padding:.5em 1em}
.note{color:#555;font-size:13px}
img{margin:4px;border:1px solid #eee}
.frames{display:flex;flex-wrap:wrap}
pre{background:#f7f7f7;padding:.6em;overflow:auto;font-size:12px;max-height:28em}
.scroll{max-height:40em;overflow:auto}
"""

SORT_JS = """
function sortTable(id, col){
  var t=document.getElementById(id), b=t.tBodies[0], rows=Array.from(b.rows);
  var asc = t.dataset.col==col ? t.dataset.asc!=='1' : false;
  t.dataset.col=col; t.dataset.asc=asc?'1':'0';
  rows.sort(function(a,c){
    var x=a.cells[col].dataset.v, y=c.cells[col].dataset.v, nx=parseFloat(x), ny=parseFloat(y);
    var r = (!isNaN(nx)&&!isNaN(ny)) ? nx-ny : x.localeCompare(y);
    return asc ? r : -r;});
  rows.forEach(function(r){b.appendChild(r);});
}
"""


def _answer_section(board: pd.DataFrame, summary: pd.DataFrame, path: Path) -> list[str]:
    """The answer first: per condition and test map, the best agent against the strongest
    baseline (:mod:`harness.runner.answer`), then the suite's claims if it has a file."""
    from harness.runner.answer import answers, claims_of

    def ci(v: tuple[float, float, float], fmt: str = "+.1f") -> str:
        return f"{v[0]:{fmt}} [{v[1]:{fmt}}, {v[2]:{fmt}}]"

    rows = []
    for a in answers(board, summary):
        c = a.comparison
        rows.append({"condition": a.condition, "test map": a.test_map, "best learned agent": a.best,
                     "best IQM [95 % CI]": ci(c.iqm_b, ".1f") if c else "",
                     "strongest baseline": a.baseline or "(none in the suite)",
                     "baseline IQM [95 % CI]": ci(c.iqm_a, ".1f") if c else "",
                     "best - baseline [95 % CI]": ci(c.iqm_diff) if c else "",
                     "P(best better) [95 % CI]": ci(c.p_b_better, ".2f") if c else "",
                     "verdict": ({"B is better than A": "above the baseline",
                                  "A is better than B": "below the baseline"}
                                 .get(c.verdict, "not distinguishable") if c else "")})
    df = pd.DataFrame(rows)
    if not df["condition"].astype(bool).any():
        df = df.drop(columns="condition")
    out = ["<h2>The answer</h2><p class='note'>Per test map (and condition): the learned agent "
           "with the highest IQM RATD over seeds against the strongest agent that does not learn "
           "(random, greedy, avoid). Decided by the 95 % interval of the IQM difference (stratified "
           "bootstrap), as <code>harness compare</code> decides.</p>",
           '<div class="scroll">' + sortable_table(df, "answer", list(df.columns)) + "</div>"]
    claims = claims_of(path)
    if claims:
        crow = [{"claim": r.claim.text, "B - A [95 % CI]": ci(r.comparison.iqm_diff) if r.comparison else "",
                 "verdict": r.status + (f" ({r.note})" if r.note else "")} for r in claims]
        out += ["<h3>The suite's claims</h3>",
                '<div class="scroll">' + sortable_table(pd.DataFrame(crow), "claims", ["claim", "B - A [95 % CI]", "verdict"])
                + "</div>"]
    return out


def build_report(path: str | Path, episodes: int = 1) -> tuple[str, ResultsFolder]:
    """The page's HTML and what was read. ``episodes``: best and worst cells rendered (each)."""
    import matplotlib

    matplotlib.use("Agg")
    from harness import __version__
    from harness.runner.leaderboard import board_from_results, build_summary, folder_suite

    folder = read_folder(path)
    board = board_from_results(folder.ok, folder_suite(folder.path))
    summary = build_summary(board)
    notes = list(folder.problems)
    parts = [f"<h1>vessel-harness report: {_e(board['suite'].iloc[0] if not board.empty else folder.path.name)}</h1>",
             f'<p class="note">Folder <code>{_e(folder.path)}</code>; {len(folder.ok)} finished cell(s) of '
             f"{len(folder.results)} read; page made {_dt.datetime.now().isoformat(timespec='seconds')} "
             f"by vessel-harness {_e(__version__)}. Click a column header to sort.</p>"]
    body = []
    if board.empty:
        body.append("<p>No finished cells: nothing to tabulate.</p>")
    else:
        seeds = summary["seeds"].min()
        if seeds < 5:
            body.append(f'<p class="warn">Fewer than 5 seeds per group (min {int(seeds)}): '
                        "differences between agents are not established by this run.</p>")
        body += _answer_section(board, summary, folder.path)
        tables = ["<h2>Summary over seeds</h2><p class='note'>Mean RATD (%) over seeds with a "
                  "95 % bootstrap interval; gap = RATD on the test map minus on the train map.</p>"]
        moving = bool(board["traffic"].notna().any())  # moving traffic: its risk metrics
        steered = ["dynamics"] if board["dynamics"].dropna().ne("kinematic").any() else []
        tables.append('<div class="scroll">' + sortable_table(summary, "summary", [
            "label", "augmentation", "planner", "simplifier", "train_map", "test_map", "d_max",
            *(["traffic"] if moving else []), *steered,
            "seeds", "few_seeds", "ratd_mean", "ratd_ci_low", "ratd_ci_high", "ratd_median",
            "ratd_iqm", "ratd_iqm_low", "ratd_iqm_high", "collision_iqm", "timeout_iqm", "spl_iqm",
            *(["near_miss_iqm", "near_miss_iqm_low", "near_miss_iqm_high"] if moving else []),
            *[c for c in summary.columns if c.startswith("rule_") and c.endswith("_iqm")],
            "generalisation_gap"]) + "</div>")
        tables.append("<h2>Leaderboard</h2><p class='note'>One row per cell and test map; "
                      "95 % Wilson interval over plans; outcome shares of all plans (%).</p>")
        tables.append('<div class="scroll">' + sortable_table(board, "leaderboard", [
            "label", "augmentation", "planner", "simplifier", "train_map", "test_map", "d_max",
            *(["traffic"] if moving else []), *steered,
            "seed", "plans", "ratd", "ratd_low", "ratd_high", "hit_land", "hit_obstacle",
            "hit_vessel", "vanish", "timeout",
            *(["near_miss", "min_distance_m", "compliance"] if moving else []),
            *[c for c in board.columns if c.startswith("rule_")],
            "train_steps", "wall_s"]) + "</div>")
        body.append("<h2>Figures</h2>")
        body += [_img(png, name) for name, png in _figures(folder)]
        curves = learning_curves_png(folder.ok)
        body.append("<h2>Learning curves</h2>")
        body.append(_img(curves, "learning curves") if curves else
                    "<p>No cell has a training curve.</p>")
        panels, fnotes = failure_map_panels(folder.ok)
        notes += fnotes
        body.append("<h2>Where agents fail</h2><p class='note'>End points of failed evaluation plans "
                    "coloured by outcome (×), reached destinations in green, all seeds together.</p>")
        body += [_img(png, name, 460) for name, png in panels] or ["<p>No per-plan records.</p>"]
        blocks, enotes = _episodes(folder, episodes)
        notes += enotes
        body.append("<h2>Episodes of the best and the worst cells</h2>")
        body += blocks or ["<p>No episode rendered (see the notes above).</p>"]
        body.append("<details><summary><b>The tables</b> (summary over seeds, then one row per "
                    "cell and test map)</summary>" + "".join(tables) + "</details>")
    body.append("<h2>Provenance</h2>")
    body.append('<div class="scroll">' + _provenance(folder) + "</div>")
    if folder.suite_text is not None:
        body.append("<h3>Suite file</h3><pre>" + _e(folder.suite_text) + "</pre>")
    if notes:
        parts.append('<div class="warn"><b>Missing or not shown</b><ul>'
                     + "".join(f"<li>{_e(n)}</li>" for n in notes) + "</ul></div>")
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>vessel-harness report: {_e(folder.path.name)}</title>"
            f"<style>{PAGE_CSS}</style><script>{SORT_JS}</script></head><body>"
            + "".join(parts) + "".join(body) + "</body></html>\n")
    return page, folder


def write_report(path: str | Path, out: str | Path | None = None, episodes: int = 1) -> Path:
    """Write the report of results folder ``path`` (default ``path/report.html``), atomically."""
    from harness.runner.reference import refuse_reference

    refuse_reference(Path(out) if out else Path(path) / "report.html", "--out FILE.html")
    page, folder = build_report(path, episodes=episodes)
    target = Path(out) if out else folder.path / "report.html"
    target.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(target, page)
    return target
