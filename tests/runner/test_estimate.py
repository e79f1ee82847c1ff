"""``harness run --dry-run``: the estimate's arithmetic, and that nothing runs or is written."""

from __future__ import annotations

import textwrap

import pytest

from harness.cli import main
from harness.runner.engine import prepare_suite
from harness.runner.estimate import LEARNER_STEPS, Calibration, CellEstimate, makespan

TOY = textwrap.dedent("""\
    name: toy-dry
    seeds: [0, 1]
    agents:
      - {name: dqn, params: {net: small}}
      - {name: greedy}
    augmentations: [none]
    train_maps: [toy-horizontal]
    test_maps: [toy-horizontal, toy-vertical]
    train: {batches: 2, plans: 30, test_plans: 5, updates_per_step: 0.5}
    evaluate: {plans: 20}
    """)


def test_makespan_is_longest_first_scheduling():
    assert makespan([], 4) == 0
    assert makespan([5.0, 1.0], 1) == 6.0
    assert makespan([3, 3, 2, 2, 2], 2) == 7  # LPT: {3, 2, 2} and {3, 2}
    d = [7.0, 5.0, 4.0, 4.0, 3.0, 1.0]
    for workers in (1, 2, 3, 10):
        m = makespan(d, workers)
        assert max(d) <= m <= sum(d) and m >= sum(d) / workers


def test_cell_estimate_arithmetic(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(TOY)
    _suite, cells, _text = prepare_suite(path)
    dqn = next(c for c in cells if c.agent.name == "dqn")
    cal = Calibration(greedy_steps_per_plan=4.0, step_limit=50.0, train_step_s=0.01,
                      eval_step_s=0.001, updates_per_step=0.25, learns=True, setup_s=0.5,
                      env_kind="grid")
    e = CellEstimate(dqn, cal)
    assert e.train_plans == 60 and e.other_plans == 2 * 5 + 20 * 2
    low, mid, high = LEARNER_STEPS["grid"]
    assert e.steps_per_plan(1) == pytest.approx(4.0 * mid)
    assert e.train_steps(0) < e.train_steps(1) < e.train_steps(2)
    assert e.updates(1) == pytest.approx(60 * 4.0 * mid * 0.25)
    per_plan = 4.0 * mid
    assert e.wall_s(1) == pytest.approx(0.5 * 3 + 60 * per_plan * 0.01 + 50 * per_plan * 0.001)
    # the step limit caps a learner's steps; an agent that does not learn sails greedy's
    capped = CellEstimate(dqn, Calibration(40.0, 50.0, 0.01, 0.001, 1.0, True, 0.0, "grid"))
    assert capped.steps_per_plan(2) == 50.0
    still = CellEstimate(dqn, Calibration(4.0, 50.0, 0.01, 0.001, 0.0, False, 0.0, "grid"))
    assert still.steps_per_plan(2) == 4.0 and still.updates() == 0


def test_dry_run_prints_every_cell_and_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "s.yaml"
    path.write_text(TOY)
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["run", str(path), "--dry-run", "--jobs", "1", "--threads", "1",
                 "--seeds", "0-2", "--quiet"]) == 0
    out = capsys.readouterr().out
    _suite, cells, _text = prepare_suite(path, seeds=[0, 1, 2])
    assert len(cells) == 6
    for cell in cells:
        assert cell.dirname in out
    assert "6 cell(s)" in out and "gradient updates" in out and "Ray, 8 workers" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no results folder


def test_dry_run_refuses_a_bad_suite_in_one_line(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(TOY.replace("{name: greedy}", "{name: gredy}"))
    assert main(["run", str(path), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown agent 'gredy'" in err and len(err.splitlines()) == 1


def test_calibration_times_acting_and_updates_apart(tmp_path, monkeypatch):
    """A learner's step costs acting + environment + updates_per_step x one update() call,
    timed apart (an episode's worth of paper-CNN updates made most of a calibration); an agent
    that does not learn costs acting and the environment alone."""
    from harness.runner import estimate

    path = tmp_path / "s.yaml"
    path.write_text(TOY)
    _suite, cells, _text = prepare_suite(path, seeds=[0])
    timed = []
    real = estimate._time_updates

    def spy(agent, most, seconds=estimate.CALIBRATION_UPDATE_S):
        s = real(agent, most, seconds)
        timed.append((agent.__class__.__name__, s))
        return s

    monkeypatch.setattr(estimate, "_time_updates", spy)
    by_agent = {e.cell.agent.name: e.calibration for e in estimate.calibrate(cells)}
    assert [name for name, _ in timed] == ["DQN"]  # once: the seeds share a calibration
    dqn, greedy = by_agent["dqn"], by_agent["greedy"]
    assert dqn.learns and not greedy.learns
    update_s = timed[0][1]
    assert update_s > 0
    assert dqn.train_step_s >= 0.5 * update_s  # 0.5 updates per step in TOY
    assert dqn.train_step_s > dqn.eval_step_s



def test_dry_run_with_resume_estimates_only_the_cells_left(tmp_path, capsys, tiny_classical_suite):
    """What is left of a stopped run: the finished cells are kept, not estimated, and the
    results folder is only read."""
    from harness.runner.engine import run_suite

    path = tmp_path / "s.yaml"
    path.write_text(tiny_classical_suite)
    out = tmp_path / "out"
    run_suite(path, out_dir=out, jobs=1, progress=False)
    missing = next((out / "cells").glob("greedy*"))
    (missing / "result.json").unlink()
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    assert main(["run", str(path), "--dry-run", "--resume", "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert f"--resume into {out}: 3 of 4 cell(s) finished and kept; 1 left" in text
    assert missing.name in text and "1 cell(s)" in text
    assert not any(c.name in text for c in (out / "cells").iterdir() if c != missing)
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()} == before
    # without --resume every cell is estimated
    assert main(["run", str(path), "--dry-run", "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    assert "4 cell(s)" in capsys.readouterr().out
    # a changed suite is refused as `harness run --resume` refuses it
    path.write_text(tiny_classical_suite.replace("plans: 10", "plans: 11"))
    assert main(["run", str(path), "--dry-run", "--resume", "--out", str(out)]) == 2
    assert "fingerprint differs" in capsys.readouterr().err
    path.write_text(tiny_classical_suite)
    run_suite(path, out_dir=out, jobs=1, progress=False, resume=True)
    assert main(["run", str(path), "--dry-run", "--resume", "--out", str(out), "--quiet"]) == 0
    assert "4 of 4 cell(s) finished and kept; 0 left" in (t := capsys.readouterr().out) and "nothing left" in t
