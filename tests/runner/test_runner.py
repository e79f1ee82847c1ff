"""`harness run` end to end on tiny suites: outputs, failures, resume, lock, executors."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import textwrap
from pathlib import Path

import pandas as pd
import pytest

from harness.cli import main
from harness.runner.engine import run_suite

TOY = textwrap.dedent("""\
    name: toy-test
    seeds: [0, 1]
    agents:
      - {name: random}
      - {name: greedy}
    augmentations: [none]
    train_maps: [toy-horizontal]
    test_maps: [toy-horizontal, toy-vertical]
    train: {batches: 2, plans: 5, test_plans: 5}
    evaluate: {plans: 20}
    """)


def _suite(tmp_path: Path, text: str = TOY, name: str = "suite.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _edit_results(out: Path, edit, pattern: str = "*") -> None:
    """Apply ``edit`` to every ``cells/<pattern>/result.json`` (as a dict) and write it back."""
    for p in (out / "cells").glob(f"{pattern}/result.json"):
        res = json.loads(p.read_text())
        edit(res)
        p.write_text(json.dumps(res))


def _board(out: Path) -> pd.DataFrame:
    df = pd.read_csv(out / "leaderboard.csv")
    return df.drop(columns=["wall_s"]).sort_values(["cell", "test_map"]).reset_index(drop=True)


def test_run_writes_results_leaderboard_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(_suite(tmp_path)), "--out", str(out), "--jobs", "1", "--quiet"]) == 0
    board = pd.read_csv(out / "leaderboard.csv")
    assert len(board) == 2 * 2 * 2  # agents x seeds x test maps
    for col in ["suite", "agent", "label", "augmentation", "planner", "simplifier", "train_map",
                "test_map", "d_max", "velocity", "seed", "plans", "ratd", "ratd_low", "ratd_high",
                "hit_land", "hit_obstacle", "vanish", "timeout", "train_steps", "wall_s"]:
        assert col in board.columns
    assert (board["plans"] == 20).all()
    assert ((board.ratd_low <= board.ratd) & (board.ratd <= board.ratd_high)).all()
    summary = pd.read_csv(out / "summary.csv")
    assert set(summary["seeds"]) == {2}
    cells = sorted((out / "cells").iterdir())
    assert len(cells) == 4
    res = json.loads((cells[0] / "result.json").read_text())
    assert res["status"] == "ok" and res["version"] and "training_curve" in res
    assert (cells[0] / "best.pt").exists() and (cells[0] / "train_log.csv").exists()
    assert (out / "figures" / "ratd_by_map.png").exists()
    assert "toy-vertical" in capsys.readouterr().out
    assert main(["leaderboard", str(out)]) == 0


def test_same_seed_same_leaderboard_for_any_jobs_and_order(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    run_suite(_suite(tmp_path), out_dir=a, jobs=1, progress=False)
    reordered = TOY.replace("seeds: [0, 1]", "seeds: [1, 0]").replace(
        "  - {name: random}\n  - {name: greedy}", "  - {name: greedy}\n  - {name: random}")
    run_suite(_suite(tmp_path, reordered, "r.yaml"), out_dir=b, jobs=2, progress=False)
    pd.testing.assert_frame_equal(_board(a), _board(b))


def test_threads_option_sets_and_restores_torch_threads(tmp_path, monkeypatch, capsys):
    import torch

    from harness.runner.engine import resolve_threads

    before = torch.get_num_threads()
    seen = []
    import harness.runner.cell as cell_mod

    real = cell_mod.run_cell
    monkeypatch.setattr(cell_mod, "run_cell", lambda *a, **k: (seen.append(torch.get_num_threads()),
                                                              real(*a, **k))[1])
    out = tmp_path / "out"
    rc = main(["run", str(_suite(tmp_path)), "--out", str(out), "--jobs", "1", "--threads", "1",
               "--quiet", "--no-plots"])
    assert rc == 0, capsys.readouterr().err
    assert seen and set(seen) == {1} and torch.get_num_threads() == before
    assert resolve_threads(2) == resolve_threads(1) == 1  # never from jobs or cores
    monkeypatch.setenv("HARNESS_THREADS", "3")
    assert resolve_threads(1) == 3 and resolve_threads(1, 2) == 2
    monkeypatch.setenv("HARNESS_THREADS", "many")
    assert main(["run", str(_suite(tmp_path)), "--out", str(tmp_path / "o2"), "--quiet"]) == 2
    assert "HARNESS_THREADS must be a positive integer" in capsys.readouterr().err
    monkeypatch.delenv("HARNESS_THREADS")
    assert main(["run", str(_suite(tmp_path)), "--out", str(tmp_path / "o3"), "--threads", "0",
                 "--quiet"]) == 2
    assert "--threads" in capsys.readouterr().err and not (tmp_path / "o3").exists()
    assert not (tmp_path / "o2").exists()


@pytest.fixture
def crashing_agent(monkeypatch):
    """A third-party-style agent that raises during training (registered in-process)."""
    import types

    import harness.registry as registry_mod
    from harness.hookspecs import hookimpl
    from harness.registry import Registry

    base = registry_mod.get_registry().get("agent", "random")

    class Crashing(base):
        """Raises on its third action."""

        name = "crashing"

        def act(self, obs, explore=True):
            self._calls = getattr(self, "_calls", 0) + 1
            if self._calls >= 3:
                raise RuntimeError("simulated agent bug")
            return super().act(obs, explore=explore)

    mod = types.ModuleType("crashing_plugin")
    mod.register_agents = hookimpl(lambda: [Crashing])
    monkeypatch.setattr(registry_mod, "_REGISTRY", Registry.discover(extra_plugins=[mod]))
    yield
    registry_mod.reset_registry()


def test_failing_cell_is_recorded_and_others_finish(tmp_path, capsys, crashing_agent):
    out = tmp_path / "out"
    path = _suite(tmp_path, TOY.replace("{name: greedy}", "{name: crashing}"))
    code = main(["run", str(path), "--out", str(out), "--jobs", "1", "--quiet"])
    assert code == 1
    results = [json.loads(p.read_text()) for p in (out / "cells").glob("*/result.json")]
    failed = [r for r in results if r["status"] == "failed"]
    assert len(failed) == 2
    assert all("simulated agent bug" in r["traceback"] for r in failed)
    assert len([r for r in results if r["status"] == "ok"]) == 2
    assert "failed cells" in capsys.readouterr().err
    assert len(pd.read_csv(out / "leaderboard.csv")) == 4  # the finished cells are kept


def test_resume_reruns_only_missing_cells_and_keeps_finished(tmp_path):
    out = tmp_path / "out"
    path = _suite(tmp_path)
    run_suite(path, out_dir=out, jobs=1, progress=False)
    results = sorted((out / "cells").glob("*/result.json"))
    before = {p: (p.stat().st_mtime_ns, p.read_text()) for p in results}
    # simulate a run killed in the middle of a cell: its result is gone, a temp file is left
    victim = results[1]
    victim.unlink()
    (victim.parent / ".result.json.abc.tmp").write_text("{ partial")
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False)
    assert summary.ran == [victim.parent.name] and len(summary.skipped) == 3
    for p, (mtime, text) in before.items():
        if p != victim:
            assert p.stat().st_mtime_ns == mtime and p.read_text() == text
    assert json.loads(victim.read_text())["status"] == "ok"


def test_resume_keeps_results_written_before_n_envs_existed(tmp_path):
    """Cells finished before the train budget had ``n_envs`` (one env) are kept by --resume."""
    out = tmp_path / "out"
    path = _suite(tmp_path)
    run_suite(path, out_dir=out, jobs=1, progress=False)
    _edit_results(out, lambda res: res["config"]["train"].pop("n_envs"))
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False)
    assert summary.ran == [] and len(summary.skipped) == 4


LEARNER = TOY.replace("{name: random}", "{name: dqn, params: {net: small, learning_starts: 16}}")


def test_resume_reruns_cells_whose_agent_defaults_changed_and_keeps_their_old_results(
        tmp_path, monkeypatch, capsys):
    """A user who pulls new defaults and resumes gets no mix of old and new hyper-parameters:
    the cells that ran with the old preset row are rerun, their old folders kept aside."""
    from harness.registry import get_registry

    out = tmp_path / "out"
    path = _suite(tmp_path, LEARNER)
    run_suite(path, out_dir=out, jobs=1, progress=False)
    dqn_results = sorted((out / "cells").glob("dqn*/result.json"))
    old = {p.parent.name: p.read_text() for p in dqn_results}
    assert json.loads(dqn_results[0].read_text())["hyperparameters"]["family"] == "grid"
    cls = get_registry().get("agent", "dqn")
    table = {k: {f: dict(v) for f, v in fams.items()} for k, fams in cls.hyperparameter_table.items()}
    table["default"]["grid"]["gamma"] = 0.5
    monkeypatch.setattr(cls, "hyperparameter_table", table)
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=True)
    assert sorted(summary.ran) == sorted(old) and len(summary.skipped) == 2  # greedy kept
    assert [why for _, why in summary.rerun_changed] == ["gamma 0.85 -> 0.5"] * 2
    assert "2 finished cell(s) ran with other hyper-parameters" in capsys.readouterr().out
    for name, text in old.items():
        assert (out / "superseded" / name / "result.json").read_text() == text
        rerun = json.loads((out / "cells" / name / "result.json").read_text())
        assert rerun["hyperparameters"]["values"]["gamma"] == 0.5
    assert len(pd.read_csv(out / "leaderboard.csv")) == 8  # the superseded cells are not in it
    again = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False)
    assert again.ran == [] and again.rerun_changed == []


def test_resume_keeps_cells_whose_result_lacks_a_field_added_at_its_default(tmp_path):
    """A Config field added later counts as having run at its default (value_planes=False
    here keeps the cell; True, what the grid row sets, does not)."""
    out = tmp_path / "out"
    path = _suite(tmp_path, LEARNER.replace("learning_starts: 16", "learning_starts: 16, value_planes: false"))
    run_suite(path, out_dir=out, jobs=1, progress=False)
    def drop_value_planes(res: dict) -> None:
        del res["hyperparameters"]["values"]["value_planes"]

    _edit_results(out, drop_value_planes, "dqn*")
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False)
    assert summary.ran == [] and len(summary.skipped) == 4
    _edit_results(out, lambda res: res.pop("hyperparameters"), "dqn*")  # nothing recorded: kept
    assert run_suite(path, out_dir=out, resume=True, jobs=1, progress=False).ran == []
    path.write_text(LEARNER)  # the same cells with the grid row's value_planes=True
    out2 = tmp_path / "out2"
    run_suite(path, out_dir=out2, jobs=1, progress=False)
    _edit_results(out2, drop_value_planes, "dqn*")
    summary = run_suite(path, out_dir=out2, resume=True, jobs=1, progress=False)
    assert [why for _, why in summary.rerun_changed] == ["value_planes False -> True"] * 2


def test_results_do_not_depend_on_jobs_and_record_the_thread_count(tmp_path):
    """A learning agent's cells give the same leaderboard in this process (--jobs 1) and in
    worker processes (--jobs 2): the thread count is 1 either way unless given."""
    import torch

    path = _suite(tmp_path, LEARNER)
    one, two = tmp_path / "one", tmp_path / "two"
    before = torch.get_num_threads()
    torch.set_num_threads(2)  # what torch picks by itself on a 2-core machine
    try:
        run_suite(path, out_dir=one, jobs=1, progress=False)
    finally:
        torch.set_num_threads(before)
    run_suite(path, out_dir=two, jobs=2, progress=False)
    pd.testing.assert_frame_equal(_board(one), _board(two))
    res = json.loads(next((one / "cells").glob("dqn*/result.json")).read_text())
    assert res["torch_threads"] == 1


def test_rerun_without_resume_and_changed_suite_are_refused(tmp_path, capsys):
    out = tmp_path / "out"
    path = _suite(tmp_path)
    run_suite(path, out_dir=out, jobs=1, progress=False)
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    assert "already holds results" in capsys.readouterr().err
    path.write_text(TOY.replace("plans: 20", "plans: 21"))
    assert main(["run", str(path), "--out", str(out), "--resume", "--quiet"]) == 2
    assert "suite file, --scale or --seeds changed" in capsys.readouterr().err


def test_resume_accepts_a_suite_whose_comments_and_layout_changed(tmp_path, capsys):
    """Editing a suite file's comments (or its flow/block layout) leaves its cells as they
    were: --resume goes on; the folder's suite.yaml then holds the new text."""
    out = tmp_path / "out"
    path = _suite(tmp_path)
    run_suite(path, out_dir=out, jobs=1, progress=False, seeds=[0])
    edited = "# a note added after the first run\n" + TOY.replace(
        "evaluate: {plans: 20}", "evaluate:\n  plans: 20   # per test map")
    path.write_text(edited)
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False, seeds=[0])
    assert summary.ran == [] and len(summary.skipped) == 2
    assert (out / "suite.yaml").read_text().startswith("# a note added")
    capsys.readouterr()  # the --seeds tag still counts, as do the values
    assert main(["run", str(path), "--out", str(out), "--resume", "--quiet", "--seeds", "1"]) == 2
    assert "--seeds changed" in capsys.readouterr().err


def test_resume_may_add_seeds_and_runs_only_their_cells(tmp_path, capsys):
    """Seeds 0 then 0-1 into one folder: the second run keeps seed 0's cells and runs seed 1's;
    giving fewer seeds (or others) is still refused."""
    out = tmp_path / "out"
    path = _suite(tmp_path)
    run_suite(path, out_dir=out, jobs=1, progress=False, seeds=[0])
    first = {c.name: (c / "result.json").read_bytes() for c in (out / "cells").iterdir()}
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False, seeds=[0, 1])
    assert len(summary.skipped) == len(first) and len(summary.ran) == len(first)
    assert all((out / "cells" / n / "result.json").read_bytes() == b for n, b in first.items())
    assert sorted(pd.read_csv(out / "leaderboard.csv")["seed"].unique()) == [0, 1]
    assert "# --seeds 0,1" in (out / "suite.yaml").read_text()
    # the suite file's own seeds list may grow too
    path.write_text(TOY.replace("seeds: [0, 1]", "seeds: [0, 1, 2]"))
    assert "seeds: [0, 1, 2]" in path.read_text()
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False)
    assert len(summary.ran) == len(first)
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(out), "--resume", "--quiet", "--seeds", "0-1"]) == 2
    assert "only adding seeds resumes" in capsys.readouterr().err


def test_seeds_option_replaces_the_suites_seeds_and_subsets_merge(tmp_path, capsys):
    path = _suite(tmp_path)
    whole, part = tmp_path / "whole", tmp_path / "part"
    assert main(["run", str(path), "--out", str(whole), "--jobs", "1", "--quiet", "--seeds", "0-2"]) == 0
    assert sorted(pd.read_csv(whole / "leaderboard.csv")["seed"].unique()) == [0, 1, 2]
    # a subset run gives the same cell folders, with the same results
    assert main(["run", str(path), "--out", str(part), "--jobs", "1", "--quiet", "--seeds", "2"]) == 0
    for cell in (part / "cells").iterdir():
        ours = json.loads((cell / "result.json").read_text())["evaluation"]
        assert ours == json.loads((whole / "cells" / cell.name / "result.json").read_text())["evaluation"]
    # the seed list is part of the fingerprint that --resume checks
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(part), "--resume", "--quiet", "--seeds", "3"]) == 2
    assert "--seeds changed" in capsys.readouterr().err
    for bad in ["4-1", "a", "0,0", "1,,2"]:
        assert main(["run", str(path), "--out", str(tmp_path / "x"), "--seeds", bad]) == 2
        assert "--seeds" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_bad_suite_is_refused_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "out"
    path = _suite(tmp_path, TOY.replace("{name: greedy}", "{name: gredy}"))
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "unknown agent 'gredy'" in err and "greedy" in err
    assert not out.exists()


def test_a_run_takes_its_cells_seed_by_seed(tmp_path):
    """A run stopped part-way leaves whole seeds: every agent of seed 0 before any of seed 1,
    in the suite's seed order, and --dry-run lists them so."""
    from harness.runner.estimate import dry_run

    path = _suite(tmp_path, TOY.replace("seeds: [0, 1]", "seeds: [1, 0]"))
    summary = run_suite(path, out_dir=tmp_path / "out", jobs=1, progress=False)
    assert [name.split("__")[-2] for name in summary.ran] == ["s1", "s1", "s0", "s0"]
    assert [name.split("__")[0] for name in summary.ran] == ["greedy", "random"] * 2
    listing = dry_run(str(path), jobs=1)
    assert listing.index("__s1__") < listing.index("__s0__")


def test_a_folders_suite_yaml_replays_its_run(tmp_path):
    """`harness run DIR/suite.yaml --resume --out DIR` (the command install and claims print)
    is the run DIR came from, --seeds included: before, the file's `# --seeds` line passed the
    fingerprint but the run took the YAML's seeds and added their cells to the folder."""
    out = tmp_path / "out"
    first = run_suite(_suite(tmp_path), out_dir=out, jobs=1, progress=False, seeds=[3, 4])
    again = run_suite(out / "suite.yaml", out_dir=out, resume=True, jobs=1, progress=False)
    assert again.ran == [] and sorted(again.skipped) == sorted(first.ran)
    assert len(list(out.glob("cells/*"))) == 4


def test_claims_on_a_run_in_progress_say_so(tmp_path, capsys):
    """`harness claims` (and `compare`) read a folder whose run is not finished, and say on
    stderr how far it is; a finished one gets no such line."""
    from harness.cli import main

    path = _suite(tmp_path)
    out = tmp_path / "out"
    run_suite(path, out_dir=out, jobs=1, progress=False)
    claims = tmp_path / "c.claims.yaml"
    claims.write_text("claims:\n  - {id: g, text: greedy beats random, a: {label: random}, "
                      "b: {label: greedy}}\n")
    assert main(["claims", str(out), "--claims", str(claims)]) == 0
    assert "in progress" not in capsys.readouterr().err
    shutil.rmtree(next(out.glob("cells/greedy__*__s1__*")))
    assert main(["claims", str(out), "--claims", str(claims)]) == 0
    captured = capsys.readouterr()
    assert "a run in progress: 3 of 4 cells finished" in captured.err and "--resume" in captured.err
    assert "greedy beats random" in captured.out
    assert main(["compare", str(out), "random", "greedy", "--min-seeds", "1"]) == 0
    assert "a run in progress: 3 of 4 cells finished" in capsys.readouterr().err


def test_resume_after_a_really_killed_run(tmp_path):
    """SIGKILL `harness run` after its first cell finished: --resume keeps that cell untouched."""
    import signal
    import subprocess
    import sys
    import time

    slow = TOY.replace("plans: 20", "plans: 1500")
    path = _suite(tmp_path, slow)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "harness.cli", "run", str(path), "--out", str(out), "--jobs", "1",
           "--quiet", "--no-plots"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(out.glob("cells/*/result.json")):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    finished = list(out.glob("cells/*/result.json"))
    assert 1 <= len(finished) < 4, "the kill should land between cells"
    before = {p: (p.stat().st_mtime_ns, p.read_text()) for p in finished}
    for p in finished:
        assert json.loads(p.read_text())["status"] == "ok"  # never a half-written file
    summary = run_suite(path, out_dir=out, resume=True, jobs=1, progress=False)
    assert len(summary.skipped) == len(finished) and len(summary.ran) == 4 - len(finished)
    for p, (mtime, text) in before.items():
        assert p.stat().st_mtime_ns == mtime and p.read_text() == text
    assert len(pd.read_csv(out / "leaderboard.csv")) == 8


RAY_SUITE = textwrap.dedent("""\
    name: ray-recipe
    seeds: [0, 1]
    agents:
      - {name: dqn, params: {net: small, learning_starts: 16}}
      - {name: random}
    augmentations: [none]
    train_maps: [toy-horizontal]
    test_maps: [toy-horizontal, toy-vertical]
    train: {batches: 2, plans: 10, test_plans: 5}
    evaluate: {plans: 20}
    """)


@pytest.mark.skipif(os.environ.get("HARNESS_SKIP_RAY") == "1", reason="HARNESS_SKIP_RAY=1")
def test_a_local_ray_runs_cells_at_the_drivers_priority():
    """Ray starts its workers at niceness 15, so any other busy process took their CPU; the
    local Ray that `--executor ray` starts keeps them at the driver's."""
    ray = pytest.importorskip("ray")
    from harness.runner.engine import start_ray

    assert start_ray(1, None)
    try:
        assert ray.get(ray.remote(num_cpus=1)(lambda: os.nice(0)).remote()) == os.nice(0)
    finally:
        ray.shutdown()


@pytest.mark.skipif(os.environ.get("HARNESS_SKIP_RAY") == "1", reason="HARNESS_SKIP_RAY=1")
def test_ray_recipe_survives_a_killed_worker_and_a_killed_driver(tmp_path):
    """docs/benchmarks.md's Ray recipe on a local multi-process cluster: a Ray worker killed in
    the middle of a cell, then the driver and its cluster; ``--resume`` finishes, and the
    leaderboard is the local run's: also the test that Ray gives the local results."""
    pytest.importorskip("ray")
    import signal
    import subprocess
    import sys
    import time
    import uuid

    tag = f"HARNESS_RAY_TEST_TAG={uuid.uuid4().hex}"  # HARNESS_* variables reach the workers

    def tagged(pattern: str = "") -> list[int]:
        """Processes of this test's Ray run (driver, raylet, workers), by their environment."""
        pids = []
        for proc_dir in Path("/proc").glob("[0-9]*"):
            try:
                env = (proc_dir / "environ").read_bytes().split(b"\0")
                cmd = (proc_dir / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            if tag.encode() in env and pattern in cmd:
                pids.append(int(proc_dir.name))
        return pids

    if not Path("/proc/self/environ").exists():
        pytest.skip("needs /proc to find the Ray processes")
    path = _suite(tmp_path, RAY_SUITE)
    local, out = tmp_path / "local", tmp_path / "ray"
    run_suite(path, out_dir=local, jobs=1, progress=False)
    cmd = [sys.executable, "-m", "harness.cli", "run", str(path), "--out", str(out), "--jobs", "2",
           "--executor", "ray", "--quiet", "--no-plots"]
    env = {**os.environ, tag.split("=")[0]: tag.split("=")[1]}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                            start_new_session=True)
    killed_worker = False
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            workers = tagged("ray::_ray_cell")
            if workers and not killed_worker:
                os.kill(workers[0], signal.SIGKILL)  # a worker dies mid-cell: Ray retries it
                killed_worker = True
            if killed_worker and list(out.glob("cells/*/result.json")):
                break
            time.sleep(0.1)
        assert killed_worker, "no Ray worker was seen running a cell"
    finally:
        for pid in [proc.pid, *tagged()]:  # the driver dies, and its local cluster with it
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        proc.wait()
    deadline = time.monotonic() + 30
    while tagged() and time.monotonic() < deadline:
        time.sleep(0.1)
    summary = run_suite(path, out_dir=out, resume=True, jobs=2, executor="ray", progress=False)
    assert summary.failed == [] and len(summary.ran) + len(summary.skipped) == 4
    assert summary.skipped, "the cells finished before the driver died are kept"
    pd.testing.assert_frame_equal(_board(local), _board(out))


def test_a_failing_worker_never_overwrites_a_finished_cell(tmp_path, monkeypatch):
    """An orphaned worker of a killed run fails late (its temp files were cleaned up): the
    cell that the resumed run finished meanwhile keeps its result."""
    from harness.runner import cell as cell_mod
    from harness.runner.engine import prepare_suite

    _suite_obj, cells, _text = prepare_suite(_suite(tmp_path))
    cell = cells[0]
    good = cell_mod.run_cell(cell, tmp_path / "out")
    assert good["status"] == "ok"
    path = tmp_path / "out" / "cells" / cell.dirname / "result.json"
    text = path.read_text()

    def boom(*_a, **_k):
        raise FileNotFoundError("the temp file was removed")

    monkeypatch.setattr(cell_mod, "_train_and_evaluate", boom)
    assert cell_mod.run_cell(cell, tmp_path / "out")["status"] == "ok"
    assert path.read_text() == text


def test_train_env_is_the_env_of_training_only(tmp_path):
    """An agent's train_env shapes its training episodes (here: one step each) while its test
    plans and evaluation run the cell's env, on the same plans as an agent without it."""
    text = TOY.replace("  - {name: greedy}\n", "  - {name: greedy}\n"
                       "  - {name: greedy, label: short, train_env: {max_steps: 1}}\n")
    out = tmp_path / "out"
    run_suite(_suite(tmp_path, text), out_dir=out, jobs=1, progress=False)
    results = {}
    for p in (out / "cells").glob("*/result.json"):
        res = json.loads(p.read_text())
        results[(res["config"]["agent"]["display"], res["config"]["seed"])] = res
    for seed in (0, 1):
        short, plain = results[("short", seed)], results[("greedy", seed)]
        assert short["train_steps"] <= 2 * 5  # 2 batches x 5 plans, one step each
        assert plain["train_steps"] > short["train_steps"]
        assert short["evaluation"] == plain["evaluation"]  # same plans, the cell's max_steps
        assert [r["test_ratd"] for r in short["training_curve"]] == [
            r["test_ratd"] for r in plain["training_curve"]]


def test_a_train_env_that_changes_a_space_is_refused():
    from types import SimpleNamespace

    import gymnasium as gym

    from harness.errors import ConfigError
    from harness.runner.cell import _same_spaces

    box = gym.spaces.Box(0, 255, (2, 51, 51))
    a = SimpleNamespace(observation_space=box, action_space=gym.spaces.Discrete(9))
    b = SimpleNamespace(observation_space=gym.spaces.Box(0, 255, (4, 51, 51)), action_space=a.action_space)
    _same_spaces(a, a)
    with pytest.raises(ConfigError, match="train_env changes the observation space"):
        _same_spaces(b, a)


def test_tables_say_which_agent_trained_on_its_own_settings(tmp_path):
    text = TOY.replace("  - {name: greedy}\n", "  - {name: greedy}\n"
                       "  - {name: greedy, label: short, train_env: {max_steps: 1}}\n")
    out = tmp_path / "out"
    run_suite(_suite(tmp_path, text), out_dir=out, jobs=1, progress=False)
    for table in ("leaderboard.csv", "summary.csv"):
        df = pd.read_csv(out / table)
        shown = dict(zip(df["label"], df["train_env"].fillna("")))
        assert shown == {"short": "max_steps=1", "greedy": "", "random": ""}, table
    plain = tmp_path / "plain"  # a suite without train_env keeps its columns
    run_suite(_suite(tmp_path, TOY, "plain.yaml"), out_dir=plain, jobs=1, progress=False)
    assert "train_env" not in pd.read_csv(plain / "leaderboard.csv").columns
