"""Leaderboard maths and files, independent of training: Wilson, bootstrap, atomic writes, lock."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from harness.cache import atomic_write_text
from harness.errors import HarnessError
from harness.runner.folder import FolderLock
from harness.runner.leaderboard import LEADERBOARD_COLUMNS, write_tables
from harness.runner.stats import bootstrap_mean_ci, wilson_interval


def test_wilson_interval_known_values():
    low, high = wilson_interval(50, 100)
    assert math.isclose(low, 40.383, abs_tol=0.01) and math.isclose(high, 59.617, abs_tol=0.01)
    low, high = wilson_interval(0, 10)
    assert low == 0 and math.isclose(high, 27.75, abs_tol=0.05)
    assert wilson_interval(10, 10)[1] == 100


def test_bootstrap_is_deterministic_and_brackets_mean():
    vals = [10.0, 20.0, 30.0, 40.0]
    a, b = bootstrap_mean_ci(vals), bootstrap_mean_ci(vals)
    assert a == b
    mean, lo, hi = a
    assert mean == 25 and lo < mean < hi
    assert bootstrap_mean_ci([5.0]) == (5.0, 5.0, 5.0)


def _result(cell: str, label: str, aug: str, seed: int, evals: dict, status: str = "ok") -> dict:
    return {"cell": cell, "status": status, "train_steps": 100, "wall_s": 1.5,
            "config": {"suite": "t", "agent": {"name": "dqn", "display": label},
                       "augmentation": {"name": aug, "params": {}},
                       "planners": {"planner": "floyd", "simplifier": "rdp"},
                       "train_map": {"name": "halifax", "params": {}}, "env_kind": "nav",
                       "env": {"d_max": 0.02, "velocity": 0.001, "obstacles": 30}, "seed": seed},
            "evaluation": {m: {"plans": n, "successes": s, "outcomes": {"hit_land": n - s}}
                           for m, (n, s) in evals.items()}}


def _write(out: Path, res: dict) -> None:
    d = out / "cells" / res["cell"]
    d.mkdir(parents=True)
    (d / "result.json").write_text(json.dumps(res))


def test_leaderboard_and_summary_from_results(tmp_path):
    _write(tmp_path, _result("c1", "A1", "none", 0, {"halifax": (100, 60), "montreal": (100, 30)}))
    _write(tmp_path, _result("c2", "A1", "none", 1, {"halifax": (100, 80), "montreal": (100, 50)}))
    _write(tmp_path, _result("c3", "A2", "sar", 0, {"halifax": (100, 90), "montreal": (100, 85)}))
    _write(tmp_path, _result("c4", "A3", "none", 0, {}, status="failed"))
    (tmp_path / "cells" / "c5").mkdir()
    (tmp_path / "cells" / "c5" / "result.json").write_text("{ half-writ")
    board, summary = write_tables(tmp_path)
    assert list(board.columns) == LEADERBOARD_COLUMNS
    assert len(board) == 6
    assert board["ratd"].tolist() == sorted(board["ratd"], reverse=True)
    row = board[(board.cell == "c1") & (board.test_map == "montreal")].iloc[0]
    assert row.ratd == 30 and row.hit_land == 70 and row.ratd_low < 30 < row.ratd_high
    a1_m = summary[(summary.label == "A1") & (summary.test_map == "montreal")].iloc[0]
    assert a1_m.seeds == 2 and a1_m.ratd_mean == 40
    assert a1_m.generalisation_gap == pytest.approx(40 - 70)
    # paired by seed: both seeds lose exactly 30 points, so the interval is a point
    assert a1_m.gap_seeds == 2 and a1_m.gap_ci_low == pytest.approx(-30) == a1_m.gap_ci_high
    a2_m = summary[(summary.label == "A2") & (summary.test_map == "montreal")].iloc[0]
    assert a2_m.gap_seeds == 1 and a2_m.generalisation_gap == pytest.approx(-5)
    on_disk = pd.read_csv(tmp_path / "leaderboard.csv")
    assert len(on_disk) == 6 and (tmp_path / "summary.csv").exists()


def test_cells_first_run_under_another_suite_count_as_the_folders(tmp_path):
    """A cell's key leaves the suite name out, so --resume keeps (and users copy in) cells run
    under another suite: the tables name the folder's suite and pool their seeds."""
    (tmp_path / "suite.json").write_text(json.dumps({"fingerprint": "x", "suite": "name: mine\n"}))
    _write(tmp_path, _result("c1", "A1", "none", 0, {"halifax": (100, 60)}))
    other = _result("c2", "A1", "none", 1, {"halifax": (100, 80)})
    other["config"]["suite"] = "an-earlier-run"
    _write(tmp_path, other)
    board, summary = write_tables(tmp_path)
    assert set(board["suite"]) == {"mine"}
    assert len(summary) == 1 and summary.iloc[0].seeds == 2


def test_atomic_write_leaves_old_file_on_failure(tmp_path, monkeypatch):
    target = tmp_path / "x.json"
    atomic_write_text(target, "old")

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr("os.replace", boom)
    with pytest.raises(OSError):
        atomic_write_text(target, "new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


def test_lock_refuses_second_run(tmp_path):
    with FolderLock(tmp_path), pytest.raises(HarnessError, match="another `harness run`"), FolderLock(tmp_path):
        pass
    with FolderLock(tmp_path):  # released after the first
        pass


def test_generalisation_gaps_pair_seeds_and_mixes(tmp_path, capsys):
    """harness.runner.gaps (``harness gaps``): train-set minus test RATD per seed; a mix's
    training set is the mean over its component maps."""
    from harness.cli import main
    from harness.runner import gaps as mod

    _write(tmp_path, _result("h0", "A", "none", 0, {"halifax": (100, 90), "boston": (100, 70)}))
    _write(tmp_path, _result("h1", "A", "none", 1, {"halifax": (100, 80), "boston": (100, 70)}))
    mix = _result("m0", "A", "none", 0, {"halifax": (100, 50), "boston": (100, 70),
                                         "sydney": (100, 90)})
    mix["config"]["train_map"] = {"name": "mix", "label": "mix2",
                                  "params": {"maps": ["boston", "sydney"]}}
    _write(tmp_path, mix)
    df = mod.gaps(tmp_path)
    h = df[(df.train_map == "halifax") & (df.test_map == "boston")].iloc[0]
    assert h.seeds == 2 and h.gap == pytest.approx(15) and h.train_ratd == pytest.approx(85)
    m = df[(df.train_map == "mix2") & (df.test_map == "halifax")].iloc[0]
    assert m.training_set == "boston+sydney" and m.gap == pytest.approx(80 - 50)
    assert bool(df[(df.train_map == "mix2") & (df.test_map == "sydney")].iloc[0].in_training_set)
    assert "| boston |" in mod.markdown(df, "halifax")
    # held out: maps no condition trained on (halifax is trained on, boston and sydney too)
    _write(tmp_path, _result("h2", "A", "none", 0, {"halifax": (100, 90), "bosphorus": (100, 40)}))
    _write(tmp_path, _result("m1", "A", "none", 0, {"bosphorus": (100, 60)}))
    mix2 = json.loads((tmp_path / "cells" / "m1" / "result.json").read_text())
    mix2["config"]["train_map"] = {"name": "mix", "label": "mix2",
                                   "params": {"maps": ["boston", "sydney"]}}
    (tmp_path / "cells" / "m1" / "result.json").write_text(json.dumps(mix2))
    ho = mod.held_out(tmp_path)
    r = ho.iloc[0]
    assert r.maps == 1 and r.a == "halifax" and r.b == "mix2"
    assert r.a_ratd == pytest.approx(40) and r.b_ratd == pytest.approx(60)
    assert r.b_minus_a == pytest.approx(20) and "+20.0" in mod.held_out_markdown(ho)
    # the command: the CSV, the tables; a doc without the block is one line, exit 2
    assert main(["gaps", str(tmp_path), "--out", str(tmp_path / "g.csv"), "--markdown"]) == 0
    out = capsys.readouterr().out
    assert f"rows -> {tmp_path / 'g.csv'}" in out and "| boston |" in out and "+20.0" in out
    assert pd.read_csv(tmp_path / "g.csv").shape[0] == len(mod.gaps(tmp_path))
    (tmp_path / "doc.md").write_text("no block here\n")
    assert main(["gaps", str(tmp_path), "--write-doc", str(tmp_path / "doc.md")]) == 2
    assert "has no <!-- generalisation-gap:begin -->" in capsys.readouterr().err
    assert main(["gaps", str(tmp_path / "nothing")]) == 2  # not a results directory


def test_results_doc_generalisation_tables_are_generated():
    """docs/results.md's cross-harbour tables are harness.runner.gaps's block on the committed
    results (regenerate with ``harness gaps ... --write-doc docs/results.md``)."""
    from harness.runner.gaps import doc_block

    repo = Path(__file__).resolve().parents[2]
    block = doc_block(repo / "results" / "reference" / "generalization-world-small")
    assert block in (repo / "docs" / "results.md").read_text(), \
        "run harness gaps results/reference/generalization-world-small --write-doc docs/results.md"


REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"
REFERENCE_FOLDERS = sorted(p.parent for p in REFERENCE.glob("*/cells"))


@pytest.mark.parametrize("folder", REFERENCE_FOLDERS, ids=[p.name for p in REFERENCE_FOLDERS])
def test_committed_tables_are_rebuilt_exactly_from_their_cells(folder: Path) -> None:
    """A committed leaderboard.csv / summary.csv (/ scenarios.csv) is what its cells give,
    byte for byte: a hand-edited or stale table fails here (the docs tests compare the docs
    with these tables, so this closes the chain cells -> tables -> docs)."""
    from harness.runner.leaderboard import table_texts

    texts, _, _ = table_texts(folder)
    assert {"leaderboard.csv", "summary.csv"} <= set(texts)
    for name, text in texts.items():
        assert (folder / name).read_text() == text, (
            f"{folder.name}/{name} differs from the table its cells give; rebuild it with "
            f"harness.runner.leaderboard.write_tables")


@pytest.mark.parametrize("folder", REFERENCE_FOLDERS, ids=[p.name for p in REFERENCE_FOLDERS])
def test_reference_folders_are_in_the_parquet_layout(folder: Path) -> None:
    """Every committed reference folder keeps its per-plan records in one plans.parquet and
    compact result.json files (`harness results migrate`), none left in a cell."""
    from harness.runner.records import RECORDS_NAME, RecordsIndex
    from harness.runner.results import read_result

    index = RecordsIndex(folder)
    assert not index.problems and not list(folder.glob(f"cells/*/{RECORDS_NAME}"))
    for path in folder.glob("cells/*/result.json"):
        res, problem = read_result(path)
        assert res is not None, problem
        assert "\n" not in path.read_text().strip(), f"{path} is indented"
        assert all("plan_records" not in ev for ev in res.get("evaluation", {}).values()), path
        assert res.get("status") != "ok" or index.has(res), f"{path}: records missing"


def test_the_tracked_results_stay_small() -> None:
    """Issue "Results that fit in git": the committed results stay small enough to clone. Issue
    #41 set 10 MB for its day's 554 cells; the reporting-seed reruns (20 seeds a claim) add
    cells, so the guard is per cell (what a format regression, e.g. indented JSON or
    per-episode records back in result.json, would break) with a ceiling for the whole."""
    import subprocess

    repo = REFERENCE.parents[1]
    files = [f for f in subprocess.run(["git", "ls-files", "-z", "results"], cwd=repo,
                                       capture_output=True, check=True).stdout.decode().split("\0")
             if f and (repo / f).is_file()]
    total = sum((repo / f).stat().st_size for f in files)
    reference = sum((repo / f).stat().st_size for f in files if f.startswith("results/reference/"))
    cells = sum(f.endswith("/result.json") for f in files)
    assert total <= 15_000_000, f"results/ holds {total / 1e6:.1f} MB of tracked files"
    assert reference / cells <= 10_000, (
        f"results/reference/ holds {reference / cells / 1e3:.1f} kB per cell ({cells} cells)")


def test_every_rate_is_in_percent_in_both_tables():
    """One unit rule (docs/reference/results.md): rates in % in leaderboard.csv and summary.csv."""
    import pandas as pd

    folder = REFERENCE / "quick"
    board = pd.read_csv(folder / "leaderboard.csv")
    summary = pd.read_csv(folder / "summary.csv")
    rates = ["ratd", "hit_land", "hit_obstacle", "vanish", "timeout", "collision", "spl"]
    assert ((board[rates] >= 0) & (board[rates] <= 100)).all().all()
    assert board["spl"].max() > 1 and board["ratd"].max() > 1  # percent, not fractions
    for metric in ("ratd", "spl", "timeout", "collision"):
        lo, hi = summary[f"{metric}_iqm"].min(), summary[f"{metric}_iqm"].max()
        assert board[metric].min() - 1e-9 <= lo and hi <= board[metric].max() + 1e-9, metric
