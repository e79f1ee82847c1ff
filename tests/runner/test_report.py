"""`harness report DIR`: a self-contained HTML page, per-plan records behind its failure maps,
damaged folders named on the page, and (where Chromium is installed) a real browser renders it."""

from __future__ import annotations

import json
import shutil
import subprocess
import textwrap
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from harness.cli import main
from harness.runner.engine import run_suite
from harness.runner.report import build_report, write_report

SUITE = textwrap.dedent("""\
    name: report-test
    seeds: [0]
    agents:
      - {name: random}
      - {name: greedy}
      - {name: dqn, train_maps: [toy-horizontal], params: {net: small, batch_size: 8}}
    augmentations: [none]
    train_maps: [toy-horizontal, halifax]
    test_maps: [toy-horizontal, toy-vertical, halifax]
    env: {d_max: 0.02, obstacles: 10}
    train: {batches: 2, plans: 3, test_plans: 3}
    evaluate: {plans: 12}
    """)

VOID = {"meta", "img", "br", "hr", "input", "link", "source", "wbr", "col", "area", "base"}


class _Checker(HTMLParser):
    """Tag balance and a census of what the page holds."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.errors: list[str] = []
        self.counts: dict[str, int] = {}
        self.ids: set[str] = set()
        self.img_src: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.counts[tag] = self.counts.get(tag, 0) + 1
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.img_src.append(a.get("src", ""))
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes <{self.stack[-1] if self.stack else None}>")
            return
        self.stack.pop()


def _check(page: str) -> _Checker:
    c = _Checker()
    c.feed(page)
    c.close()
    assert not c.errors, c.errors[:5]
    assert not c.stack, f"unclosed: {c.stack}"
    assert page.startswith("<!DOCTYPE html>")
    return c


@pytest.fixture(scope="module")
def results_dir(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("report")
    (tmp / "suite.yaml").write_text(SUITE)
    summary = run_suite(tmp / "suite.yaml", out_dir=tmp / "out", jobs=1, progress=False)
    assert summary.ok, summary.failed
    return tmp / "out"


def _files(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*") if p.is_file()}


def test_result_json_keeps_bounded_per_plan_records_and_provenance(results_dir: Path) -> None:
    from harness.results import PLAN_COLUMNS, load_plans

    plans = load_plans(results_dir)
    assert not list(results_dir.glob("cells/*/plans.parquet"))  # packed into the folder's file
    assert (results_dir / "plans.parquet").is_file()
    for path in results_dir.glob("cells/*/result.json"):
        text = path.read_text()
        assert "\n" not in text  # compact
        res = json.loads(text)
        assert res["packages"]["torch"] and res["packages"]["numpy"]
        assert res["cpu"]["capability"] and res["cpu"]["model"] and res["cpu"]["cores"] >= 1
        assert isinstance(res["hyperparameters"]["values"], dict)
        for tmap, ev in res["evaluation"].items():
            assert "plan_records" not in ev
            rec = plans[(plans.cell == res["cell"]) & (plans.test_map == tmap)].sort_values("plan")
            assert len(rec) == ev["recorded"] == ev["plans"] == 12
            assert rec.plan.tolist() == list(range(12))
            assert set(rec.columns) >= {c for c in PLAN_COLUMNS if c not in (
                "min_distance_m", "near_miss", "encounters", "give_way", "compliant")}
            assert rec.success.sum() == ev["successes"]
            for outcome, n in rec[~rec.success].outcome.value_counts().items():
                assert n == ev["outcomes"].get(outcome, 0)


def test_evaluate_records_at_most_record_plans() -> None:
    import gymnasium

    import harness  # noqa: F401
    from harness.agents import make_agent
    from harness.training.loop import evaluate

    env = gymnasium.make("harness/GridWorld-v0", map="toy-horizontal")
    agent = make_agent("random", env, seed=0)
    ev = evaluate(agent, env, plans=7, seed=3, record_plans=4)
    assert ev.plans == 7 and len(ev.plan_records) == 4
    assert [r.success for r in ev.plan_records] == ev.plan_results[:4]
    assert all(r.steps >= 1 for r in ev.plan_records)


def test_report_is_one_valid_self_contained_page(results_dir: Path, tmp_path: Path) -> None:
    before = _files(results_dir)
    out = write_report(results_dir, out=tmp_path / "r.html")
    assert _files(results_dir) == before, "the report must not write into the results folder"
    page = out.read_text()
    c = _check(page)
    assert {"leaderboard", "summary"} <= c.ids
    assert "http://" not in page and "https://" not in page, "nothing may be fetched"
    assert all(src.startswith("data:image/png;base64,") for src in c.img_src)
    board_rows = sum(len(json.loads(p.read_text())["evaluation"])
                     for p in results_dir.glob("cells/*/result.json"))
    section = page.split('id="leaderboard"')[1].split("</table>")[0]
    assert section.count("<tr>") == board_rows + 1  # + the header row
    # figures, learning curves, one failure map per agent x map, two episodes (best, worst)
    assert page.count('alt="ratd_by_map"') == 1 and page.count('alt="learning curves"') == 1
    assert page.count(" on toy-vertical ") >= 3 and page.count("on halifax floyd+rdp") >= 2
    assert page.count('class="episode"') == 2
    assert "<b>best</b>" in page and "<b>worst</b>" in page
    assert page.count("<pre>") >= 1 and "name: report-test" in page  # the suite file
    assert "Fewer than 5 seeds" in page
    for res in (json.loads(p.read_text()) for p in results_dir.glob("cells/*/result.json")):
        assert res["dirname"] in page
        assert not res["git_commit"] or res["git_commit"][:10] in page
        assert f'{res["cpu"]["model"]} {res["cpu"]["capability"]}' in page


def test_report_cli_default_path_and_bad_folders(results_dir: Path, tmp_path: Path, capsys) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(results_dir, copy)
    assert main(["report", str(copy), "--episodes", "0"]) == 0
    assert (copy / "report.html").is_file()
    assert capsys.readouterr().out.strip().endswith("report.html")
    assert main(["report", str(tmp_path / "nope")]) == 2
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("harness: error: ") for e in err)
    assert "not a results folder" in err[1]
    assert main(["report", str(copy), "--episodes", "-1"]) == 2


def test_report_names_damaged_and_missing_cells(results_dir: Path, tmp_path: Path) -> None:
    copy = tmp_path / "damaged"
    shutil.copytree(results_dir, copy)
    cells = sorted(p for p in (copy / "cells").iterdir())
    (cells[0] / "result.json").write_text('{"cell": "trunc')
    (cells[1] / "result.json").unlink()
    (cells[2] / "result.json").write_text(json.dumps({"cell": "x", "dirname": cells[2].name,
                                                      "status": "failed", "error": "boom"}))
    (copy / "suite.json").unlink()
    page, folder = build_report(copy)
    _check(page)
    assert f"cell {cells[0].name}: result.json is damaged" in page
    assert f"cell {cells[1].name}: no result.json" in page
    assert f"cell {cells[2].name}: failed" in page and "boom" in page
    assert "suite.json is missing" in page
    assert len(folder.ok) == len(cells) - 3


CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(n)), None)

_PROBE = """<script>
window.addEventListener('load', function () {
  var imgs = Array.from(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var t = document.getElementById('leaderboard');
  var r = t.getBoundingClientRect();
  t.tHead.rows[0].cells[9].click();  // sort by ratd, descending
  var col = Array.from(t.tBodies[0].rows).map(function (x) { return parseFloat(x.cells[9].dataset.v); });
  var sorted = col.every(function (v, i) { return i == 0 || col[i - 1] >= v; });
  document.title = 'PROBE ' + imgs.length + ' ' + ok + ' ' + Math.round(r.width) + ' ' +
    Math.round(r.height) + ' ' + t.tBodies[0].rows.length + ' ' + sorted;
});
</script>"""


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (CI installs it: "
                                             "apt-get install -y chromium)")
def test_a_real_browser_renders_the_table_and_the_images(results_dir: Path, tmp_path: Path) -> None:
    import cv2

    page = write_report(results_dir, out=tmp_path / "report.html").read_text()
    probe = tmp_path / "probe.html"
    probe.write_text(page.replace("</body>", _PROBE + "</body>"))
    base = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
            "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([*base, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                         capture_output=True, text=True, timeout=120)
    title = dom.stdout.split("<title>")[1].split("</title>")[0]
    _, n_img, n_ok, width, height, n_rows, is_sorted = title.split()
    assert int(n_img) >= 8 and n_ok == n_img, f"{n_ok} of {n_img} images decoded"
    assert int(width) > 600 and int(height) > 20 * int(n_rows) > 0
    assert is_sorted == "true"
    shot = tmp_path / "shot.png"
    subprocess.run([*base, "--window-size=1280,1600", f"--screenshot={shot}", probe.as_uri()],
                   capture_output=True, timeout=120)
    img = cv2.imread(str(shot))
    assert img is not None and img.shape[:2] == (1600, 1280)
    assert float(np.std(img)) > 10, "the screenshot is blank"


def test_the_report_leads_with_the_answer_and_keeps_the_tables_last() -> None:
    """The first section is the answer (best learned agent against the strongest baseline, per
    test map and condition), with the suite's claims when it has a file; the tables come last,
    collapsed."""
    import re

    from harness.runner.report import build_report

    folder = Path(__file__).resolve().parents[2] / "results" / "reference" / "paper-generalization-small"
    page, _ = build_report(folder, episodes=0)
    heads = re.findall(r"<h[23]>(.*?)</h[23]>", page)
    assert heads[:2] == ["The answer", "The suite's claims"] and heads.index("Figures") == 2
    answer = page.split('id="answer"')[1].split("</table>")[0]
    assert answer.count("<tr>") == 1 + 2 * 2  # velocities 0.001 and 0.0005 x halifax, montreal
    assert "planner-only" in answer and ("above the baseline" in answer or "below the baseline" in answer
                                          or "not distinguishable" in answer)
    claims = page.split('id="claims"')[1].split("</table>")[0]
    assert "CVN beats VNPLV" in claims and "disagree" in claims
    details = page.index("<details>")
    assert details > page.index("<h2>Figures</h2>") and page.index('id="leaderboard"') > details
