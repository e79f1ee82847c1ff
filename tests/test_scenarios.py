"""Scenario-set plugins: conformance, the Imazu geometry, AIS encounter mining, the scenario
env, suites that test on scenario sets, and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import harness  # noqa: F401  (registers the envs)
from harness.colregs import cpa, to_local
from harness.dynamics import KNOT
from harness.envs.nav.scenarios import ScenarioEnv
from harness.errors import ConfigError, HarnessError
from harness.registry import get_registry
from harness.scenarios import Scenario, TargetShip, load_scenarios, target_tracks
from harness.testing.scenarios import check_scenario
from harness_plugins.scenarios.imazu import IMAZU_CASES

REG = get_registry()


@pytest.fixture(scope="module")
def synth_ais(tmp_path_factory):
    """Synthetic AIS traffic on Halifax (written by `harness ais synth`'s code)."""
    from harness.ais.readers import write_ais_csv
    from harness.ais.synth import synthetic_traffic
    from harness.maps import load_map

    path = tmp_path_factory.mktemp("ais") / "synth.csv"
    data = synthetic_traffic(load_map("halifax"), 30, 1800.0, seed=0, report_interval=10.0)
    write_ais_csv(data, path)
    return str(path)


def _params(name, synth_ais):
    return {"ais": synth_ais} if name == "ais-encounters" else {}


@pytest.mark.parametrize("name", REG.names("scenario"))
def test_every_scenario_set_conforms(name, synth_ais):
    try:
        check_scenario(name, **_params(name, synth_ais))
    except HarnessError as exc:
        pytest.skip(f"scenario set {name!r} needs parameters this test does not know: {exc}")


# -- imazu ---------------------------------------------------------------------------------------
def test_imazu_has_22_cases_with_one_to_three_targets():
    scenarios = load_scenarios("imazu")
    assert [s.name for s in scenarios] == [f"imazu-{i:02d}" for i in range(1, 23)]
    assert [len(s.targets) for s in scenarios] == [1] * 4 + [2] * 8 + [3] * 10
    assert scenarios[0].kind == "head-on" and scenarios[2].kind == "overtaking"
    assert scenarios[1].kind == "crossing (give-way)" and scenarios[3].kind == "crossing (stand-on)"


@pytest.mark.parametrize("case", [1, 2, 4, 9, 13, 19])
def test_imazu_targets_are_on_collision_course(case):
    """Every target meets the own ship at the CPA at the same time (DCPA 0, TCPA as set)."""
    (sc,) = load_scenarios("imazu", cases=[case])
    v_own = sc.own_speed_kn * KNOT
    centre = ((sc.origin[0] + sc.goal[0]) / 2, (sc.origin[1] + sc.goal[1]) / 2)
    own0 = to_local(np.array(sc.origin), centre)
    tcpa_expected = float(np.linalg.norm(own0)) / v_own
    for t in sc.targets:
        p0, p1 = t.positions(np.array([0.0, 1.0]))
        q0, q1 = to_local(p0, centre), to_local(p1, centre)
        dcpa, tcpa = cpa(own0, np.array([0.0, v_own]), q0, q1 - q0)
        assert float(dcpa) < 1.0 and float(tcpa) == pytest.approx(tcpa_expected, rel=1e-3)
        course = math.degrees(math.atan2(*(q1 - q0))) % 360
        assert course == pytest.approx(IMAZU_CASES[case][sc.targets.index(t)] % 360, abs=0.05)


def test_imazu_turns_with_the_own_course_and_follows_the_centre():
    (north,) = load_scenarios("imazu", cases=[2])
    (east,) = load_scenarios("imazu", cases=[2], course=90.0, center=[-63.49, 44.31])
    assert east.targets[0].course == pytest.approx(0.0)  # 270 relative to an own course of 090
    mid = ((east.origin[0] + east.goal[0]) / 2, (east.origin[1] + east.goal[1]) / 2)
    assert mid == pytest.approx((-63.49, 44.31), abs=1e-9)
    assert east.goal[0] > east.origin[0] and north.goal[1] > north.origin[1]


def test_imazu_on_a_harbour_must_stay_on_water():
    # Halifax's centre is on land (Dartmouth): refused naming the scenario and the fix
    with pytest.raises(ConfigError, match=r"imazu-01.*(crosses land|leaves the map).*center"):
        load_scenarios("imazu", cases=[1], map="halifax", center=[-63.56, 44.66])


@pytest.mark.parametrize("params, match", [
    ({"cases": [0]}, "cases must be numbers 1-22"),
    ({"cases": ["x"]}, "cases must be numbers 1-22"),
    ({"speed_kn": 0}, "speed_kn"),
    ({"center": "a,b"}, "center must be lon,lat"),
    ({"tcpa_steps": 1}, "tcpa_steps"),
    ({"nope": 1}, "nope"),
])
def test_imazu_bad_parameters_are_named(params, match):
    with pytest.raises(ConfigError, match=match):
        load_scenarios("imazu", **params)


# -- the scenario env ---------------------------------------------------------------------------
def test_scenario_env_runs_each_scenario_once_with_its_traffic():
    from harness.agents import make_agent
    from harness.training.loop import evaluate

    scenarios = load_scenarios("imazu", cases=[1, 2, 3])
    env = ScenarioEnv(scenarios, {"action_type": "discrete", "frames": 2})
    seen = []
    obs, info = env.reset(seed=0)
    seen.append(info["scenario"])
    assert env.unwrapped.traffic is not None and env.unwrapped.traffic.s0 == 0
    assert info["position"] == pytest.approx(scenarios[0].origin)
    # the greedy planner-follower sails into every target: the situations are collision courses
    ev = evaluate(make_agent("greedy", env), env, plans=3, seed=0)
    assert ev.plan_outcomes == {"hit_vessel": 3}
    assert [r.origin for r in ev.plan_records] == [pytest.approx(s.origin) for s in scenarios]
    assert all(r.risk["near_miss"] and r.risk["encounters"] >= 1 for r in ev.plan_records)
    # the look-ahead avoider gets past the single head-on target
    ev = evaluate(make_agent("avoid", env), env, plans=3, seed=0)
    assert ev.plan_records[0].outcome == "arrive_destination"
    assert ev.risk["plans"] == 3


def test_scenario_time_limit_ends_the_plan_as_a_timeout():
    tgt = TargetShip(start=(-63.52, 44.33), course=90.0, speed_kn=5.0)  # far away, no encounter
    sc = Scenario(name="short", origin=(-63.50, 44.29), goal=(-63.50, 44.31), targets=(tgt,),
                  time_limit_s=100.0, path=((-63.50, 44.29), (-63.50, 44.31)))
    env = ScenarioEnv([sc], {"action_type": "discrete"})
    env.reset(seed=0)
    limit = env.step_limit(0)
    assert limit == math.ceil(100.0 / env.unwrapped.time_step)
    for i in range(limit):
        _, _, term, trunc, info = env.step(4 * (i % 2))  # north, south, ...: going nowhere
        if term or trunc:
            break
    assert i == limit - 1 and trunc and info["outcome"] == "timeout" and info["plan_ended"]
    assert not info["plan_success"]


def test_target_behaviours():
    times = np.array([0.0, 100.0, 200.0])
    straight = TargetShip(start=(0.0, 0.0), course=90.0, speed_kn=10.0)
    turn = TargetShip(start=(0.0, 0.0), course=90.0, speed_kn=10.0, behaviour="turn",
                      turn_at_s=100.0, turn_to=0.0)
    track = TargetShip(start=(0.0, 0.0), behaviour="track", track=np.array([[0.0, 0.0], [0.0, 0.01]]),
                       track_times=np.array([0.0, 100.0]))
    s = to_local(straight.positions(times), (0.0, 0.0))
    t = to_local(turn.positions(times), (0.0, 0.0))
    r = track.positions(times)
    assert s[2] == pytest.approx([2 * 10 * KNOT * 100, 0.0], abs=1e-6)
    assert t[2] == pytest.approx([10 * KNOT * 100, 10 * KNOT * 100], abs=1e-6)
    assert r[2] == pytest.approx([0.0, 0.01])  # held at its last position
    sc = Scenario(name="x", origin=(0.0, -0.01), goal=(0.0, 0.01), targets=(straight, turn),
                  time_limit_s=200.0)
    tr = target_tracks(sc, 50.0)
    assert len(tr) == 2 and tr.time_step == 50.0 and tr.length.min() >= 5


@pytest.mark.parametrize("kw, match", [
    ({"targets": ()}, "no target vessel"),
    ({"own_speed_kn": 0.0}, "own_speed_kn"),
    ({"time_limit_s": -1.0}, "time_limit_s"),
    ({"path": ((0.0, 0.0), (1.0, 1.0))}, "path must be"),
    ({"targets": (TargetShip(start=(0.0, 0.0), behaviour="zigzag"),)}, "behaviour must be"),
    ({"targets": (TargetShip(start=(0.0, 0.0), behaviour="turn"),)}, "turn_at_s"),
])
def test_bad_scenarios_are_named(kw, match):
    base = {"name": "bad", "origin": (0.0, -0.01), "goal": (0.0, 0.01),
            "targets": (TargetShip(start=(0.01, 0.0), course=270.0),), "time_limit_s": 100.0}
    sc = Scenario(**{**base, **kw})
    with pytest.raises(ConfigError, match=match):
        sc.check()
        target_tracks(sc, 20.0)


# -- ais-encounters ------------------------------------------------------------------------------
def test_ais_encounters_mines_close_pairs_both_ways(synth_ais):
    cls = REG.get("scenario", "ais-encounters")
    inst = cls(ais=synth_ais, dcpa_m=150.0, max_scenarios=6)
    scenarios = inst.build()
    assert 1 <= len(scenarios) <= 6 and inst.report.encounters >= 1
    for sc in scenarios:
        sc.check()
        own, other = (int(v) for v in sc.name.split("-")[1:3])
        assert sc.targets[0].mmsi == other and own not in [t.mmsi for t in sc.targets]
        # the own ship's plan is the route it sailed; the other vessel came within dcpa_m of it
        assert sc.path[0] == sc.origin and sc.path[-1] == sc.goal
        assert float(sc.kind.rsplit("closest ", 1)[1].split()[0]) < 150.0
    names = [s.name for s in scenarios]
    pairs = {tuple(sorted(n.split("-")[1:3])) for n in names}
    assert len(pairs) < len(names)  # a pair gives a scenario with each vessel as own


def test_ais_encounters_without_close_pairs_says_why(synth_ais):
    with pytest.raises(ConfigError, match=r"no encounter in .*raise dcpa_m"):
        load_scenarios("ais-encounters", ais=synth_ais, dcpa_m=0.001)
    with pytest.raises(ConfigError, match="needs an AIS file"):
        load_scenarios("ais-encounters")
    with pytest.raises(ConfigError, match="ais must be the path of an AIS CSV"):
        load_scenarios("ais-encounters", ais=5)


# -- suites ---------------------------------------------------------------------------------------
def _write_suite(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


SUITE = """
name: scen
seeds: [0]
agents:
  - {name: greedy}
  - {name: avoid}
augmentations: [none]
train_maps: [halifax]
test_maps: [halifax, {name: imazu, params: {cases: [1, 2]}}, {name: imazu, label: imazu-3, params: {cases: [3]}}]
env: {d_max: 0.02, obstacles: 30, frames: 2, dynamics: [kinematic, nomoto]}
train: {batches: 1, plans: 2, test_plans: 2}
evaluate: {plans: 4}
"""


def test_a_suite_tests_on_a_scenario_set_and_writes_per_scenario_outcomes(tmp_path):
    import pandas as pd

    from harness.runner.engine import run_suite

    out = tmp_path / "out"
    run_suite(_write_suite(tmp_path, SUITE), out_dir=out, jobs=1, progress=False)
    board = pd.read_csv(out / "leaderboard.csv")
    imazu = board[board.test_map == "imazu"]
    assert set(imazu.plans) == {2} and set(imazu.traffic) == {"scenarios/f2"}
    assert imazu.obstacles.eq(0).all() and imazu.d_max.isna().all()
    assert board[board.test_map == "halifax"].plans.eq(4).all()
    greedy = imazu[imazu.label == "greedy"]
    assert greedy.ratd.iloc[0] == 0.0 and greedy.hit_vessel.iloc[0] == 100.0  # rates in %
    table = pd.read_csv(out / "scenarios.csv")
    assert len(table) == 4 * 3 and set(table.scenario) == {"imazu-01", "imazu-02", "imazu-03"}
    # the vessel model is a column, and summaries keep the two models apart
    assert set(board.dynamics) == {"kinematic", "nomoto"}
    summary = pd.read_csv(out / "summary.csv")
    assert len(summary) == 2 * 3 * 2 and summary.seeds.eq(1).all()
    assert {"outcome", "min_distance_m", "near_miss", "give_way", "compliant"} <= set(table.columns)
    cell = next(p for p in out.glob("cells/avoid*/result.json")
                if "dynamics" not in json.loads(p.read_text())["config"]["env"]
                or json.loads(p.read_text())["config"]["env"]["dynamics"] == "kinematic")
    res = json.loads(cell.read_text())
    assert res["evaluation"]["imazu"]["scenarios"][0]["name"] == "imazu-01"
    assert res["plugins"]["scenario:imazu"].startswith("vessel-harness")


@pytest.mark.parametrize("change, match", [
    (("train_maps: [halifax]\ntest_maps: [halifax, {name: imazu, params: {cases: [1, 2]}}, "
      "{name: imazu, label: imazu-3, params: {cases: [3]}}]",
      "train_maps: [imazu]\ntest_maps: [halifax, imazu]"), "is a scenario set: scenarios are for testing"),
    (("cases: [1, 2]", "cases: [99]"), "cases must be numbers 1-22"),
])
def test_bad_scenario_suites_are_refused_at_load(tmp_path, change, match):
    from harness.suite.load import load_suite

    with pytest.raises(HarnessError, match=match):
        load_suite(_write_suite(tmp_path, SUITE.replace(*change)))


def test_example_scenario_suite_loads():
    from pathlib import Path

    from harness.suite.cells import expand
    from harness.suite.load import load_suite

    root = Path(__file__).resolve().parents[1]
    for name in ("imazu.yaml", "imazu-small.yaml"):
        suite, _ = load_suite(root / "suites" / name)
        cells = expand(suite)
        assert cells and all(any(m.name == "imazu" for m in c.test_maps) for c in cells)


def test_a_view_too_small_for_the_targets_is_refused_at_load(tmp_path):
    from harness.suite.load import load_suite

    text = SUITE.replace("frames: 2, ", "frames: 2, view_size: 21, goal_box: 10, ")
    with pytest.raises(HarnessError, match=r"imazu-01.*a target moves up to 5\.0 px per step.*view_size >= 23"):
        load_suite(_write_suite(tmp_path, text))


def test_imazu_placed_in_bedford_basin_runs_on_the_halifax_map():
    scenarios = load_scenarios("imazu", map="halifax", center=[-63.64, 44.69])
    assert len(scenarios) == 22 and {s.map for s in scenarios} == {"halifax"}
    env = ScenarioEnv(scenarios[:2], {"action_type": "discrete", "frames": 2})
    from harness.agents import make_agent
    from harness.training.loop import evaluate

    ev = evaluate(make_agent("greedy", env), env, plans=2, seed=0)
    assert ev.plan_outcomes == {"hit_vessel": 2}  # land is no obstacle there; the targets are


def test_results_doc_imazu_table_matches_the_committed_results():
    import re
    from pathlib import Path

    import pandas as pd

    repo = Path(__file__).resolve().parents[1]
    folder = repo / "results" / "reference" / "imazu-small"
    summary = pd.read_csv(folder / "summary.csv")
    text = (repo / "docs" / "results.md").read_text()
    part = text[text.index("## Imazu encounters"):]
    rows = [ln for ln in part.splitlines() if re.match(r"\| `(kinematic|nomoto)` ", ln)]
    assert len(rows) == 6

    def nums(cell):
        return [float(x) for x in re.findall(r"[\d.]+", cell)]

    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        dyn, tmap = cells[0].strip("`"), cells[1]
        pick = summary[(summary["dynamics"] == dyn) & (summary["test_map"] == tmap)]
        for k, label in enumerate(("greedy", "avoid", "dqn", "ddpg")):
            r = pick[pick["label"] == label].iloc[0]
            assert r.seeds == 5
            assert nums(cells[2 + k]) == pytest.approx([r.ratd_iqm, r.ratd_iqm_low, r.ratd_iqm_high],
                                                       abs=0.051)
    table = pd.read_csv(folder / "scenarios.csv")
    assert len(table) == 4 * 2 * 2 * 5 * 22  # agents x dynamics x scenario sets x seeds x cases
