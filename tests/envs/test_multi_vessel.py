"""harness/MultiVesselNav-v0 (PettingZoo ParallelEnv), its training loops and the runner."""

from __future__ import annotations

import json
import textwrap
import warnings
from collections import Counter

import numpy as np
import pytest

from harness.ais.tracks import Tracks
from harness.envs import make_multi, multi_vessel_v0
from harness.envs.multi.agents import AgentEnv
from harness.envs.multi.env import MultiVesselNavEnv
from harness.envs.nav.env import VesselNavEnv
from harness.envs.views import GOAL, OBSTACLE, WATER
from harness.errors import ConfigError


@pytest.fixture(scope="module")
def halifax():
    return VesselNavEnv(map="halifax").geomap


@pytest.fixture(scope="module")
def traffic(halifax):
    """A small synthetic traffic set shared by the tests (generated once)."""
    return MultiVesselNavEnv(map=halifax, ego=1, traffic_vessels=12).traffic


def _env(halifax, traffic=None, **kw):
    kw.setdefault("ego", 3)
    if traffic is not None and "traffic" not in kw:
        kw.update(traffic="ais", ais=traffic)
    return MultiVesselNavEnv(map=halifax, **kw)


def _greedy(env):
    dirs = env.action_directions
    out = {}
    for a in env.agents:
        v = env.vessels[a]
        g = np.asarray(v.goal) - env._pos[v.index]
        out[a] = int(np.argmax(dirs @ g / np.linalg.norm(dirs, axis=1)))
    return out


# -- PettingZoo API -----------------------------------------------------------------


@pytest.mark.parametrize("kw", [
    {},
    {"action_type": "continuous"},
    {"traffic_agents": True, "ego": 1},
    {"view_channels": "layers", "obstacles": 5},
], ids=["discrete", "continuous", "traffic-agents", "layers-obstacles"])
def test_parallel_api(halifax, traffic, kw):
    from pettingzoo.test import parallel_api_test

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any "live agent was not given ..." warning fails
        parallel_api_test(_env(halifax, traffic, **kw), num_cycles=300)


def test_seed_test_and_aec_api(halifax, traffic):
    from pettingzoo.test import api_test, parallel_seed_test, seed_test

    parallel_seed_test(lambda: _env(halifax, traffic), num_cycles=200)
    seed_test(lambda: multi_vessel_v0.env(map=halifax, ego=2, traffic="ais", ais=traffic),
              num_cycles=100)
    api_test(multi_vessel_v0.env(map=halifax, ego=2, traffic="ais", ais=traffic), num_cycles=100)


def test_constructible_by_name_and_pettingzoo_style(halifax):
    env = make_multi("harness/MultiVesselNav-v0", map=halifax, ego=2, traffic="none")
    assert isinstance(env, MultiVesselNavEnv) and env.possible_agents == ["ego_0", "ego_1"]
    assert isinstance(multi_vessel_v0.parallel_env(map=halifax, ego=1, traffic="none"),
                      MultiVesselNavEnv)
    with pytest.raises(ConfigError, match="no multi-agent environment"):
        make_multi("harness/Nope-v0")


@pytest.mark.parametrize("kw,match", [
    ({"traffic": "ais"}, "needs ais="),
    ({"traffic": "boats"}, "traffic must be one of"),
    ({"ego": 0}, "ego must be >= 1"),
    ({"ego": 2, "wind": 3}, "no parameter 'wind'"),
    ({"traffic": "none", "traffic_agents": True}, "needs traffic"),
    ({"time_step": -1}, "time_step"),
])
def test_bad_parameters(halifax, kw, match):
    with pytest.raises(ConfigError, match=match):
        MultiVesselNavEnv(map=halifax, **kw)


def test_ais_traffic_outside_the_map_is_refused(halifax, tmp_path):
    p = tmp_path / "elsewhere.csv"
    p.write_text("mmsi,time,lon,lat\n1,0,-70.0,40.0\n1,60,-70.01,40.0\n")
    with pytest.raises(ConfigError, match="no usable position reports on map"):
        MultiVesselNavEnv(map=halifax, traffic="ais", ais=p)


# -- dynamics -----------------------------------------------------------------------


def test_one_ego_without_traffic_is_vessel_nav_in_plan_mode(halifax):
    """Same plan, same actions: identical observations, rewards, outcomes and infos."""
    nav = VesselNavEnv(map=halifax, obstacles=30, episode="plan")
    multi = MultiVesselNavEnv(map=halifax, ego=1, traffic="none", obstacles=30)
    steps = Counter()
    for seed in range(12):
        nav.reset(seed=seed)
        p = nav.plan
        spec = {"origin": p.origin, "destination": p.destination, "obstacles": p.obstacles,
                "path": p.waypoints}
        o1, _ = nav.reset(options={"plan": spec})
        o2, _ = multi.reset(options={"plans": [spec]})
        assert np.array_equal(o1, o2["ego_0"])
        rng = np.random.default_rng(seed)
        while True:
            a = _greedy(multi)["ego_0"] if rng.random() < 0.8 else int(rng.integers(8))
            ob1, r1, te1, tr1, i1 = nav.step(a)
            ob2, r2, te2, tr2, i2 = multi.step({"ego_0": a})
            i2 = i2["ego_0"]
            steps[i1["outcome"]] += 1
            assert np.array_equal(ob1, ob2["ego_0"])
            assert r2["ego_0"] == pytest.approx(r1, rel=1e-12, abs=1e-12)
            assert (te1, tr1) == (te2["ego_0"], tr2["ego_0"])
            for k in ("outcome", "plan_ended", "plan_success", "position", "prev_position", "goal",
                      "episode_in_plan", "step_in_episode"):
                assert i1[k] == i2[k], k
            if te1 or tr1:
                assert multi.agents == []
                break
    assert steps["arrive_target"] > 5 and sum(steps.values()) > 50


@pytest.mark.parametrize("mode", ["goal", "plan"])
def test_episode_mode_flags(halifax, mode):
    """``episode_*`` infos say what a single-agent env in that episode mode would: in "goal"
    mode an intermediate goal ends a (terminal) episode, in "plan" mode only the plan end."""
    env = MultiVesselNavEnv(map=halifax, ego=2, traffic="none", episode=mode)
    env.reset(seed=4)
    flags = Counter()
    while env.agents:
        _, _, term, trunc, infos = env.step(_greedy(env))
        for a, i in infos.items():
            if i["outcome"] == "arrive_target" and not i["plan_ended"]:
                flags["target"] += 1
                assert i["episode_ended"] == i["episode_terminated"] == (mode == "goal")
                assert not term[a] and not trunc[a] and a in env.agents
            if i["plan_ended"]:
                flags["end"] += 1
                assert i["episode_ended"]
                assert i["episode_terminated"] == (i["outcome"] != "timeout")
            if not i["plan_ended"] and i["outcome"] == "normal":
                assert not i["episode_ended"]
    assert flags["target"] >= 1 and flags["end"] == 2
    nav_like = env.agent_env("ego_0")
    assert nav_like.episode_mode == mode


def _head_on(halifax):
    """Two egos 0.002 deg apart on a horizontal line of water, facing each other."""
    water = ~halifax.land
    for r in range(100, halifax.height - 100, 7):
        for c in range(100, halifax.width - 100, 7):
            if water[r - 30:r + 31, c - 30:c + 31].all():
                lon, lat = halifax.index_to_lonlat(r, c)
                return float(lon) + 0.00005, float(lat) + 0.00003
    pytest.skip("no open water")


def test_vessels_collide_with_each_other(halifax):
    lon, lat = _head_on(halifax)
    env = MultiVesselNavEnv(map=halifax, ego=2, traffic="none")
    a, b = (lon, lat), (lon + 0.002, lat)
    obs, _ = env.reset(options={"plans": [
        {"origin": a, "destination": (lon + 0.004, lat), "obstacles": (), "path": [a, (lon + 0.004, lat)]},
        {"origin": b, "destination": (lon - 0.002, lat), "obstacles": (), "path": [b, (lon - 0.002, lat)]},
    ]})
    h = env.half
    for name, side in (("ego_0", 1), ("ego_1", -1)):  # each sees the other 10 px away, not itself
        rows, cols = np.nonzero(obs[name][0] == OBSTACLE)
        assert rows.size and set(rows.tolist()) <= {h - 1, h, h + 1}
        assert set((side * (cols - h)).tolist()) <= {9, 10, 11}
    obs, rew, term, trunc, infos = env.step({"ego_0": 2, "ego_1": 6})  # E and W: they meet
    assert infos["ego_0"]["outcome"] == infos["ego_1"]["outcome"] == "hit_vessel"
    assert infos["ego_0"]["hit"] == "ego_1" and infos["ego_1"]["hit"] == "ego_0"
    assert rew == {"ego_0": -5.0, "ego_1": -5.0} and term == {"ego_0": True, "ego_1": True}
    assert env.agents == [] and env.plans_ended == 2 and env.plans_succeeded == 0
    # the same moves apart: no contact
    env.reset(options={"plans": [
        {"origin": a, "destination": (lon + 0.004, lat), "obstacles": (), "path": [a, (lon + 0.004, lat)]},
        {"origin": b, "destination": (lon - 0.002, lat), "obstacles": (), "path": [b, (lon - 0.002, lat)]},
    ]})
    _, _, _, _, infos = env.step({"ego_0": 6, "ego_1": 2})
    assert {i["outcome"] for i in infos.values()} == {"normal"}


def _one_track(lonlat: np.ndarray, start: int = 0, mmsi: int = 316000001) -> Tracks:
    lonlat = np.asarray(lonlat, float)
    return Tracks(time_step=20.0, t0=0.0, mmsi=np.array([mmsi]), start=np.array([start]),
                  length=np.array([len(lonlat)]), offset=np.array([0]), lonlat=lonlat,
                  source="<test>")


def test_ego_hits_a_scripted_ais_vessel_and_sees_it(halifax):
    lon, lat = _head_on(halifax)
    # a traffic vessel coming from the east towards the ego, 0.0015 deg per step
    track = _one_track([(lon + 0.006 - 0.0015 * k, lat) for k in range(10)])
    env = MultiVesselNavEnv(map=halifax, ego=1, traffic="ais", ais=track)
    o = (lon, lat)
    plan = {"origin": o, "destination": (lon - 0.004, lat), "obstacles": (),
            "path": [o, (lon - 0.004, lat)]}
    obs, _ = env.reset(options={"plans": [plan], "traffic_start": 0})
    view = obs["ego_0"][0]
    h = env.half
    # 0.006 deg east = 30 px: outside the view at first, the vessel itself is not drawn
    assert view[h, h] != OBSTACLE and not (view == OBSTACLE).any()
    assert env.vessel_positions()["mmsi_316000001"] == pytest.approx((lon + 0.006, lat))
    seen_at = None
    for step in range(4):
        obs, rew, term, _, infos = env.step({"ego_0": 0 if step % 2 == 0 else 4})  # N, S
        view = obs["ego_0"][0]
        cols = np.flatnonzero((view == OBSTACLE).any(axis=0))
        if cols.size and seen_at is None:
            seen_at = step
            assert cols.min() > h  # east of the ego
        if infos["ego_0"]["outcome"] != "normal":
            break
    assert seen_at is not None
    assert infos["ego_0"]["outcome"] == "hit_vessel" and infos["ego_0"]["hit"] == "mmsi_316000001"
    assert rew["ego_0"] == -5.0 and term["ego_0"] and env.agents == []


def test_traffic_follows_its_tracks_and_leaves(halifax, traffic):
    env = _env(halifax, traffic, ego=1)
    env.reset(seed=1, options={"traffic_start": 0})
    for t in range(1, 6):
        if not env.agents:
            break
        env.step({a: 0 for a in env.agents})
        pos = env.vessel_positions()
        for i in env._scripted:
            assert pos[f"mmsi_{int(traffic.mmsi[i])}"] == pytest.approx(
                tuple(traffic.positions(t, np.array([i]))[0]))
    short = _one_track([(-63.57, 44.655), (-63.5701, 44.655)], start=0)
    env = MultiVesselNavEnv(map=halifax, ego=1, traffic="ais", ais=short)
    env.reset(seed=0, options={"traffic_start": 0})
    assert "mmsi_316000001" in env.vessel_positions()
    env.step({"ego_0": 0})
    assert "mmsi_316000001" in env.vessel_positions()
    if env.agents:
        env.step({"ego_0": 4})
        assert "mmsi_316000001" not in env.vessel_positions()  # its track ended


def test_views_draw_the_others_but_not_oneself(halifax, traffic):
    env = _env(halifax, traffic, ego=4)
    obs, _ = env.reset(seed=5)
    t = 0
    checked = 0
    while env.agents and t < 40:
        for a in env.agents:
            v = env.vessels[a]
            ae = env.agent_env(a)
            assert isinstance(ae, AgentEnv) and ae.unwrapped is ae and ae.agent == a
            view = obs[a]
            # the view is exactly what the agent's own local_view draws for this moment
            assert np.array_equal(view, ae.local_view(tuple(env._pos[v.index]), v.goal))
            assert (view == GOAL).any() or not ae.goal_in_view(tuple(env._pos[v.index]), v.goal)
            checked += 1
        actions = _greedy(env)
        obs, rew, _, _, infos = env.step(actions)
        t += 1
        for a, info in infos.items():
            ae = env.agent_env(a)
            r, term, outcome = ae.evaluate_transition(info["prev_position"], info["position"],
                                                      info["goal"])
            if info["outcome"] != "timeout":
                assert outcome == info["outcome"] and r == pytest.approx(rew[a])
        obs = {a: obs[a] for a in env.agents}
    assert checked > 10
    # own vessel: not drawn at the centre even though the others are drawn
    env.reset(seed=5)
    keys, _, q = env._records[-1]
    assert len(q) > 4  # egos and traffic
    for a in env.agents:
        v = env.vessels[a]
        assert env.agent_env(a).local_view(tuple(env._pos[v.index]), v.goal)[0][env.half, env.half] in (WATER, GOAL)


def test_plans_depend_on_the_seed_only(halifax, traffic):
    def origins(policy, seed):
        env = _env(halifax, traffic, ego=3)
        rng = np.random.default_rng(0)
        out = []
        env.reset(seed=seed)
        for _ in range(3):
            out.append([env.vessels[a].plan.origin for a in env.possible_agents])
            out.append(env._s0)
            while env.agents:
                acts = _greedy(env) if policy == "greedy" else {a: int(rng.integers(8)) for a in env.agents}
                env.step(acts)
            env.reset()
        return out

    assert origins("greedy", 7) == origins("random", 7)
    assert origins("random", 7) != origins("random", 8)


def test_agents_leave_and_never_come_back(halifax, traffic):
    env = _env(halifax, traffic, ego=4, max_cycles=60)
    env.reset(seed=2)
    gone: set[str] = set()
    rng = np.random.default_rng(1)
    for _ in range(60):
        if not env.agents:
            break
        _, _, term, trunc, infos = env.step({a: int(rng.integers(8)) for a in env.agents})
        assert not gone & set(env.agents)
        for a, i in infos.items():
            assert i["plan_ended"] == (term[a] or trunc[a])
            if i["plan_ended"]:
                gone.add(a)
                assert a not in env.agents
    assert env.agents == [] and gone == set(env.possible_agents)


def test_traffic_agents_follow_their_track_as_plan(halifax, traffic):
    env = _env(halifax, traffic, ego=1, traffic_agents=True, traffic_vessels=3)
    assert env.possible_agents == ["ego_0", "ais_0", "ais_1", "ais_2"]
    _, infos = env.reset(seed=0)
    assert set(env.agents) == set(env.possible_agents)
    v = env.vessels["ais_1"]
    i = v.plan.meta["track"]
    np.testing.assert_allclose(v.plan.path[0], traffic.positions(env._s0, np.array([i]))[0])
    np.testing.assert_allclose(v.plan.destination, traffic.track(i)[-1])
    assert infos["ais_1"]["role"] == "ais" and infos["ais_1"]["mmsi"] == int(traffic.mmsi[i])
    assert len(env._scripted) == 0  # traffic_vessels=3: three AIS vessels, all learning


@pytest.mark.reference
def test_real_ais_traffic_from_the_reference_ferry(reference_data, halifax):
    env = MultiVesselNavEnv(map=halifax, ego=2, traffic="ais",
                            ais=reference_data / "ais" / "ais_ferry_simple.csv")
    assert env.traffic_report.rows == 50 and env.traffic_report.dropped_total > 0
    env.reset(seed=0)
    assert "mmsi_316038739" in env.vessel_positions()
    while env.agents:
        env.step(_greedy(env))


def test_render_frame(halifax, traffic):
    env = _env(halifax, traffic, ego=2, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(_greedy(env))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[1] > frame.shape[0]


# -- training with parameter sharing --------------------------------------------------


def test_train_and_evaluate_multi(halifax, traffic):
    from harness.training.loop import EvalResult, TrainResult
    from harness.training.multi import evaluate_multi, make_agent_multi, train_multi

    env = _env(halifax, traffic, ego=3)
    greedy = make_agent_multi("greedy", env)
    tr = train_multi(greedy, env, plans=7, seed=3)
    assert isinstance(tr, TrainResult) and tr.plans >= 7 and tr.steps > 0 and tr.stored == 0
    ev = evaluate_multi(greedy, env, plans=8, seed=11)
    assert isinstance(ev, EvalResult) and ev.plans == 8 and len(ev.plan_results) == 8
    assert ev.ratd > 50.0 and sum(ev.plan_outcomes.values()) == 8
    assert evaluate_multi(greedy, env, plans=8, seed=11).plan_results == ev.plan_results
    rand = make_agent_multi("random", env, seed=0)
    ev_r = evaluate_multi(rand, env, plans=8, seed=11)
    assert ev_r.ratd < ev.ratd

    # a learning agent: transitions go through the augmentation per vessel episode
    dqn = make_agent_multi("dqn", env, seed=0, learning_starts=16, batch_size=8, net="small")
    tr = train_multi(dqn, env, plans=6, augmentation="her+sar", seed=1, updates_per_step=0.5)
    assert tr.stored > 4 * tr.steps  # SAR x4 plus HER copies
    assert tr.updates > 0


def test_runner_runs_a_multi_suite(tmp_path):
    import pandas as pd

    from harness.runner.engine import run_suite

    suite = tmp_path / "multi.yaml"
    suite.write_text(textwrap.dedent("""\
        name: multi-test
        agents:
          - {name: greedy}
          - {name: random}
        train_maps: [halifax]
        test_maps: [halifax]
        env: {kind: multi, ego: 2, traffic: synthetic, traffic_vessels: 6, traffic_duration: 1800}
        train: {batches: 1, plans: 4, test_plans: 4}
        evaluate: {plans: 6}
        """))
    summary = run_suite(suite, out_dir=tmp_path / "out", jobs=1, progress=False)
    assert summary.ok and len(summary.ran) == 2
    board = pd.read_csv(tmp_path / "out" / "leaderboard.csv")
    assert set(board["env"]) == {"multi"} and set(board["traffic"]) == {"synthetic"}
    assert set(board["ego"]) == {2} and (board["plans"] == 6).all()
    assert "hit_vessel" in board.columns
    greedy = board[board.agent == "greedy"].iloc[0]
    rand = board[board.agent == "random"].iloc[0]
    assert greedy.ratd > rand.ratd
    res = json.loads(next((tmp_path / "out" / "cells").glob("greedy*/result.json")).read_text())
    assert res["status"] == "ok" and res["config"]["env"]["kind"] == "multi"
    assert res["evaluation"]["halifax"]["plans"] == 6


def test_suite_refuses_bad_multi_settings():
    from harness.suite.load import parse_suite

    base = textwrap.dedent("""\
        name: t
        agents: [{name: greedy}]
        train_maps: [{map}]
        test_maps: [{map}]
        env: {env}
        """)
    for env, where, match in [
        ("{kind: multi, traffic: ais}", "halifax", "traffic: ais needs ais"),
        ("{kind: multi, traffic: trains}", "halifax", "traffic must be"),
        ("{kind: swarm}", "halifax", "env kind must be"),
        ("{kind: multi}", "toy-horizontal", "needs a real map"),
        ("{ego: 3}", "halifax", "need kind: multi"),
    ]:
        with pytest.raises(ConfigError, match=match):
            parse_suite(base.replace("{map}", where).replace("{env}", env))
    assert parse_suite(base.replace("{map}", "halifax").replace("{env}", "{kind: multi, ego: 2}"))


def test_multi_vessel_traffic_patterns(halifax):
    env = MultiVesselNavEnv(map=halifax, ego=2, traffic="synthetic", traffic_vessels=6,
                            traffic_pattern="crossing")
    env.reset(seed=0)
    assert "crossing" in env.traffic.source and len(env.traffic) == 6
    with pytest.raises(ConfigError, match="needs traffic='synthetic'"):
        MultiVesselNavEnv(map=halifax, ego=1, traffic="none", traffic_pattern="lanes")
