"""``harness more-plans`` (harness.runner.more_plans): re-evaluation on more plans starts with
the cell's own plans, and its comparison reads B - A."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from harness.cli import main
from harness.errors import HarnessError
from harness.runner import more_plans as mod

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "results" / "reference" / "long-halifax"


@pytest.fixture(autouse=True)
def _one_thread(one_torch_thread):
    """One torch thread (conftest.one_torch_thread)."""


def greedy_cell(root: Path) -> Path:
    return next((root / "cells").glob("greedy__none__halifax__s0__*"))


@pytest.mark.skipif(not REF.is_dir(), reason="needs the committed long-halifax reference")
def test_more_plans_begin_with_the_cells_own_plans(tmp_path):
    rows = mod.evaluate_cells(str(ROOT / "suites/long-halifax.yaml"), "greedy", str(REF),
                              "montreal", 120, seeds=[0])
    recorded = json.loads((greedy_cell(REF) / "result.json").read_text())["evaluation"]["montreal"]
    assert rows[0]["plans"] == 120 and len(rows[0]["results"]) == 120
    assert sum(rows[0]["results"][:100]) == recorded["successes"]
    # a cell whose recorded RATD its plans do not give is refused
    run = tmp_path / "run"
    cell = run / "cells" / greedy_cell(REF).name
    cell.mkdir(parents=True)
    shutil.copy(greedy_cell(REF) / "result.json", cell / "result.json")
    res = json.loads((cell / "result.json").read_text())
    res["evaluation"]["montreal"]["ratd"] = 50.0
    (cell / "result.json").write_text(json.dumps(res))
    with pytest.raises(HarnessError, match="not the cell's agent or plans"):
        mod.evaluate_cells(str(ROOT / "suites/long-halifax.yaml"), "greedy", str(run),
                           "montreal", 100, seeds=[0])


def test_compare_reads_b_minus_a():
    a = [{"seed": s, "ratd": 80.0 + s, "results": [1, 0, 0, 1]} for s in range(5)]
    b = [{"seed": s, "ratd": 90.0 + s, "results": [1, 1, 0, 0]} for s in range(5)]
    out = mod.compare(a, b)
    assert out["iqm_difference"][0] == pytest.approx(10.0)
    assert out["p_b_better"][0] == pytest.approx(1.0)  # every B seed above every A seed
    assert out["b_wins"] == [1] * 5 and out["b_losses"] == [1] * 5
    back = mod.compare(b, a)
    assert back["iqm_difference"][0] == pytest.approx(-10.0) and back["p_b_better"][0] == 0.0


def test_a_run_without_the_cell_is_a_one_line_error(tmp_path):
    with pytest.raises(HarnessError, match="no readable evaluation on 'montreal'"):
        mod.evaluate_cells(str(ROOT / "suites/long-halifax.yaml"), "greedy", str(tmp_path),
                                "montreal", 10, seeds=[0])


def test_a_label_with_two_augmentations_needs_one_named(tmp_path):
    suite = tmp_path / "two.yaml"
    suite.write_text("name: two\nseeds: [0]\nagents: [{name: dqn}]\naugmentations: [none, sar]\n"
                     "train_maps: [halifax]\ntest_maps: [montreal]\n")
    with pytest.raises(HarnessError, match=r"augmentations \['none', 'sar'\].*--augmentation"):
        mod.evaluate_cells(str(suite), "dqn", str(tmp_path), "montreal", 10)
    # naming one selects its cells (here: no run, so the cell's missing result is the error)
    with pytest.raises(HarnessError, match=r"dqn__sar__halifax__s0.*no readable evaluation"):
        mod.evaluate_cells(str(suite), "dqn", str(tmp_path), "montreal", 10,
                                augmentation="sar")
    with pytest.raises(HarnessError, match="and the augmentation 'her'"):
        mod.evaluate_cells(str(suite), "dqn", str(tmp_path), "montreal", 10,
                                augmentation="her")


def test_bad_command_lines_are_one_line_errors(tmp_path, capsys):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"seed": 0}\n')
    for argv in (["compare", str(tmp_path / "missing.jsonl"), str(bad)], ["compare", str(bad), str(bad)]):
        assert main(["more-plans", *argv]) == 2
        err = capsys.readouterr().err
        assert "not a file of `harness more-plans evaluate` rows" in err and err.count("\n") == 1
    for argv, what in ((["evaluate", "s.yaml", "dqn", "run", "montreal", "0"], "above 0"),
                       (["evaluate", "s.yaml", "dqn", "run", "montreal", "10", "--seeds", "a,b"],
                        "comma-separated list of seeds")):
        with pytest.raises(SystemExit) as exc:
            main(["more-plans", *argv])
        assert exc.value.code == 2 and what in capsys.readouterr().err
    # a run without the cell: one line, exit 2
    assert main(["more-plans", "evaluate", str(ROOT / "suites/long-halifax.yaml"), "greedy",
                 str(tmp_path), "montreal", "10", "--seeds", "0"]) == 2
    assert "no readable evaluation on 'montreal'" in capsys.readouterr().err


@pytest.mark.skipif(not (REF / "more-plans").is_dir(), reason="needs the committed 1,000-plan files")
def test_compare_prints_b_minus_a_of_the_committed_files(capsys):
    files = REF / "more-plans"
    assert main(["more-plans", "compare", str(files / "greedy-montreal.jsonl"),
                 str(files / "residual-td3-montreal.jsonl")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("seeds [0, 1, 2, 3, 4]\n") and "IQM difference B - A: -0.8" in out
