"""Moving traffic in harness/VesselNav-v0: contacts, drawing, frames, risk metrics, errors."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from test_env_vessel_nav import E, centre, make_env, make_map

import harness  # noqa: F401  (registers the envs)
from harness.ais.tracks import Tracks
from harness.colregs import to_local
from harness.envs.views import GOAL, OBSTACLE
from harness.errors import ConfigError


@pytest.fixture(scope="module")
def lake():
    return make_map()


def tracks(gm, paths_px, starts=None, time_step=20.0) -> Tracks:
    """Hand-made traffic: one track per list of (row, col) pixel centres, one per step."""
    lonlat = [np.array([centre(gm, r, c) for r, c in p]) for p in paths_px]
    starts = starts or [0] * len(lonlat)
    length = np.array([len(p) for p in lonlat])
    return Tracks(time_step=time_step, t0=0.0, mmsi=np.arange(len(lonlat)) + 316000001,
                  start=np.asarray(starts), length=length,
                  offset=np.concatenate([[0], np.cumsum(length)[:-1]]),
                  lonlat=np.vstack(lonlat), source="<test>")


def line(r0, c0, dr, dc, n):
    return [(r0 + k * dr, c0 + k * dc) for k in range(n)]


def traffic_env(gm, paths_px, **kw):
    kw.setdefault("obstacles", 0)
    return make_env(gm, traffic="ais", traffic_ais=tracks(gm, paths_px), **kw)


def start_at(env, gm, origin, dest, s0=0):
    env.set_plan(centre(gm, *origin), centre(gm, *dest), obstacles=[],
                 path=[centre(gm, *origin), centre(gm, *dest)])
    return env.reset(seed=0, options={"traffic_start": s0})


# -- defaults: nothing moves, nothing changes ----------------------------------------------------
def test_default_has_no_traffic_and_the_same_observations(lake):
    a, b = make_env(lake), make_env(lake, traffic="none", frames=1)
    assert a.traffic is None and a.observation_space.shape == (1, 51, 51)
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(40):
        act = int(rng.integers(8))
        ra, rb = a.step(act), b.step(act)
        assert np.array_equal(ra[0], rb[0]) and ra[1:4] == rb[1:4]
        if ra[2] or ra[3]:
            a.reset(), b.reset()
    assert a.plan_risk() is None and a.traffic_positions().shape == (0, 2)


# -- collisions ------------------------------------------------------------------------------------
def test_head_on_vessel_is_hit(lake):
    # own sails east 5 px per step from col 40; the vessel comes west from col 60
    env = traffic_env(lake, [line(55, 60, 0, -5, 20)])
    start_at(env, lake, (55, 40), (55, 95))
    _, _, term, _, info = env.step(E)
    assert info["outcome"] == "normal" and not term
    _, r, term, _, info = env.step(E)
    assert info["outcome"] == "hit_vessel" and term and r == -5.0
    assert info["plan_ended"] and not info["plan_success"]


def test_swept_contact_between_the_ends_of_a_step(lake):
    # the vessel crosses the own track from north to south while both move: neither end of
    # the step is in contact (5.6 px apart, contact radius 1.4 px), the middle is
    env = traffic_env(lake, [line(55, 42.5, 10, 0, 8)])
    start_at(env, lake, (60, 40), (60, 90))
    _, _, _, _, info = env.step(E)
    assert info["outcome"] == "hit_vessel"
    # the same vessel one step later (the plan starts at record step 1) misses
    env2 = traffic_env(lake, [line(55, 42.5, 10, 0, 8)])
    start_at(env2, lake, (60, 40), (60, 90), s0=1)
    _, _, _, _, info = env2.step(E)
    assert info["outcome"] == "normal"


def test_a_vessel_that_appears_stands_still_in_its_first_step(lake):
    # the track starts at record step 1 right ahead of the own vessel's move
    env = make_env(lake, obstacles=0, traffic="ais",
                   traffic_ais=tracks(lake, [line(55, 47, 0, 0, 10), line(100, 20, 0, 1, 10)],
                                      starts=[1, 0]))
    start_at(env, lake, (55, 40), (55, 95))
    _, _, _, _, info = env.step(E)  # 40 -> 45: 2 px short of the vessel (contact 1.4 px)
    assert info["outcome"] == "normal"
    _, _, _, _, info = env.step(E)
    assert info["outcome"] == "hit_vessel"


# -- what the agent sees -----------------------------------------------------------------------------
def test_traffic_is_drawn_and_frames_show_its_motion(lake):
    env = traffic_env(lake, [line(55, 56, 0, -4, 20)], frames=3)
    assert env.observation_space.shape == (3, 51, 51)
    obs, _ = start_at(env, lake, (55, 40), (55, 95), s0=2)
    assert env.observation_space.contains(obs)
    # frame j: the vessel at record step 2 - j, cols 48, 52, 56 (view col = col - 40 + 25)
    cols = [48 - 15, 52 - 15, 56 - 15]
    for j, col in enumerate(cols):
        assert obs[j, 25, col] == OBSTACLE
        assert all(obs[j, 25, c] != OBSTACLE for c in cols if c != col)
    # the goal is the same in every frame
    assert np.array_equal(obs[0] == GOAL, obs[2] == GOAL) and (obs[0] == GOAL).any()
    layered = traffic_env(lake, [line(55, 56, 0, -4, 20)], frames=2, view_channels="layers")
    obs, _ = start_at(layered, lake, (55, 40), (55, 95), s0=2)
    assert obs.shape == (6, 51, 51) and obs[1, 25, cols[0]] == 255 and obs[4, 25, cols[1]] == 255
    assert obs[1, 25, cols[1]] == 0


def test_local_view_replays_the_traffic_of_its_step(lake):
    env = traffic_env(lake, [line(55, 51, 0, -1, 40)], frames=2)
    obs0, _ = start_at(env, lake, (55, 40), (55, 95))
    pos0, goal = env.position, env.goal
    obs1, *_ = env.step(E)
    assert not np.array_equal(obs0, obs1)
    assert np.array_equal(env.local_view(pos0, goal), obs0)
    assert np.array_equal(env.local_view(env.position, goal), obs1)
    # a relabelled move into the vessel's position of that step is a hit
    # relabelled moves meet the traffic of their own step: the vessel goes 51 -> 50 in step
    # 0 and 50 -> 49 in step 1
    _, term, outcome = env.evaluate_transition(pos0, centre(lake, 55, 44), goal)
    assert outcome == "normal" and not term
    _, term, outcome = env.evaluate_transition(env.position, centre(lake, 55, 49), goal)
    assert outcome == "hit_vessel" and term


def test_check_env_with_moving_traffic(lake):
    for action_type in ("discrete", "continuous"):
        env = traffic_env(lake, [line(30, 60, 0, -1, 200), line(100, 20, 0, 1, 200)], frames=2,
                          action_type=action_type)
        check_env(env, skip_render_check=True)


def test_synthetic_traffic_same_plans_same_traffic():
    a = gymnasium.make("harness/VesselNav-v0", traffic="synthetic", traffic_vessels=10).unwrapped
    b = gymnasium.make("harness/VesselNav-v0", traffic="synthetic", traffic_vessels=10).unwrapped
    oa, _ = a.reset(seed=5)
    ob, _ = b.reset(seed=5)
    assert a.traffic.s0 == b.traffic.s0 and np.array_equal(oa, ob)
    assert np.array_equal(a.traffic_positions(), b.traffic_positions())
    assert len(a.traffic_positions()) >= 5  # at least half the busiest moment's vessels
    a.reset(seed=6)
    assert a.traffic.s0 != b.traffic.s0 or not np.array_equal(a.plan.origin, b.plan.origin)


# -- collision-risk metrics ------------------------------------------------------------------------------
def test_plan_risk_of_a_crossing_from_starboard(lake):
    # own sails east along row 60; the vessel comes up from the south along col 62 and
    # crosses ahead: it is on the own vessel's starboard bow, so the own vessel gives way
    target = line(100, 62, -3, 0, 30)
    env = traffic_env(lake, [target], near_miss=150.0, episode="plan")
    start_at(env, lake, (60, 20), (60, 100))
    for _ in range(6):
        env.step(E)
    risk = env.plan_risk()
    assert risk["encounters"] == 1 and risk["give_way"] == 1
    assert risk["kinds"] == {"crossing": 1}
    (d,) = risk["details"]
    assert d["kind"] == "crossing" and d["role"] == "give-way" and d["compliant"] is False
    assert 0 <= d["dcpa_m"] < 500 and 0 <= d["tcpa_s"] <= 600
    # the closest distance, recomputed from the two tracks
    own = np.array(env._track)
    tgt = np.array([centre(lake, r, c) for r, c in target[:len(own)]])
    o = tuple(own[0])
    d = np.linalg.norm(to_local(own, o) - to_local(tgt, o), axis=1).min()
    assert math.isclose(risk["min_distance_m"], d, rel_tol=1e-9)
    assert risk["near_miss"] == (d < 150.0)
    # sailing on without turning is not compliant (no alteration to starboard)
    assert risk["compliant"] == 0


def test_far_traffic_is_no_encounter(lake):
    env = traffic_env(lake, [line(110, 20, 0, 1, 60)])
    start_at(env, lake, (20, 20), (20, 55))
    for _ in range(4):
        env.step(E)
    risk = env.plan_risk()
    assert risk["encounters"] == 0 and not risk["near_miss"] and risk["min_distance_m"] > 1500


def test_evaluate_reports_risk_and_the_leaderboard_reads_it(lake):
    from harness.agents import make_agent
    from harness.runner.leaderboard import _risk
    from harness.training.loop import evaluate

    paths = [line(20 + 12 * k, 10, 0, 1, 140) for k in range(8)]
    env = make_env(lake, obstacles=0, traffic="ais", traffic_ais=tracks(lake, paths))
    agent = make_agent("greedy", env)
    ev = evaluate(agent, env, plans=6, seed=1)
    assert ev.risk is not None and ev.risk["plans"] == 6
    assert all(r.risk is not None for r in ev.plan_records)
    row = _risk(ev.risk)
    assert 0.0 <= row["near_miss"] <= 1.0 and row["min_distance_m"] >= 0
    assert "risk" in ev.as_dict()


# -- bad input ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw, match", [
    ({"traffic": "ais"}, "needs traffic_ais"),
    ({"traffic": "synthetic", "traffic_ais": "x.csv"}, "only used with traffic='ais'"),
    ({"traffic": "busy"}, "traffic must be one of"),
    ({"traffic": "synthetic", "traffic_speed": [10, 5]}, "traffic_speed"),
    ({"frames": 0}, "frames"),
    ({"traffic": "synthetic", "traffic_pattern": "zigzag"}, "traffic_pattern must be one of"),
    ({"traffic_pattern": "lanes"}, "needs traffic='synthetic'"),
    ({"time_step": -1}, "time_step"),
])
def test_bad_traffic_settings_are_named(kw, match):
    from harness.envs.nav.env import VesselNavEnv

    with pytest.raises(ConfigError, match=match):
        VesselNavEnv.check_settings(**kw)


def test_time_step_that_makes_traffic_jump(lake):
    with pytest.raises(ConfigError, match=r"jump up to 20\.0 px per step.*time_step <="):
        traffic_env(lake, [line(30, 20, 0, 20, 6)])


def test_traffic_too_dense_for_the_origin(lake):
    env = traffic_env(lake, [line(30, 40, 0, 0, 50)])
    env.set_plan(centre(lake, 30, 40), centre(lake, 30, 90), obstacles=[])
    with pytest.raises(ConfigError, match="too dense to start a plan"):
        env.reset(seed=0)


def test_ais_file_off_the_map(lake, tmp_path):
    p = tmp_path / "far.csv"
    p.write_text("mmsi,time,lon,lat,sog,cog\n"
                 "1,2020-01-01T00:00:00Z,10.0,50.0,5,90\n"
                 "1,2020-01-01T00:01:00Z,10.01,50.0,5,90\n")
    with pytest.raises(ConfigError, match="far.csv"):
        make_env(lake, traffic="ais", traffic_ais=str(p))


# -- the committed results and what docs/results.md says about them ------------------------------------
def test_results_doc_traffic_table_matches_the_committed_results():
    import re
    from pathlib import Path

    import pandas as pd

    repo = Path(__file__).resolve().parents[2]
    folder = repo / "results" / "reference" / "halifax-traffic-small"
    summary = pd.read_csv(folder / "summary.csv")
    board = pd.read_csv(folder / "leaderboard.csv")
    text = (repo / "docs" / "results.md").read_text()
    part = text[text.index("## Moving traffic on Halifax"):]
    found = [ln for ln in part[:part.index("## Imazu")].splitlines() if re.match(r"\| \d+ ", ln)]
    assert len(found) == 6  # the classical agents' table, then the learned agents'
    rows, learned = found[:3], found[3:]

    def nums(cell):
        return [float(x) for x in re.findall(r"[\d.]+", cell)]

    checked = 0
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        traffic = f"synthetic:{int(nums(cells[0])[0])}/f2"
        for k, label in ((1, "greedy"), (2, "avoid")):
            r = summary[(summary["label"] == label) & (summary["traffic"] == traffic)].iloc[0]
            assert nums(cells[k]) == pytest.approx([r.ratd_iqm, r.ratd_iqm_low, r.ratd_iqm_high], abs=0.051)
            hits = board[(board["label"] == label) & (board["traffic"] == traffic)]["hit_vessel"].mean()
            assert nums(cells[k + 2])[0] == pytest.approx(hits, abs=0.051)  # in % (leaderboard.csv)
            if cells[k + 4] != "—":
                assert nums(cells[k + 4]) == pytest.approx(
                    [r.near_miss_iqm, r.near_miss_iqm_low, r.near_miss_iqm_high], abs=0.051)
            checked += 1
    assert checked == 6
    for ln in learned:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        traffic = f"synthetic:{int(nums(cells[0])[0])}/f2"
        for k, (label, aug) in enumerate((("dqn", "none"), ("dqn", "sar"), ("ddpg", "none"),
                                          ("ddpg", "sar"))):
            r = summary[(summary["label"] == label) & (summary["augmentation"] == aug)
                        & (summary["traffic"] == traffic)].iloc[0]
            assert r.seeds == 5
            assert nums(cells[1 + k]) == pytest.approx([r.ratd_iqm, r.ratd_iqm_low, r.ratd_iqm_high], abs=0.051)
            hits = board[(board["label"] == label) & (board["augmentation"] == aug)
                         & (board["traffic"] == traffic)]["hit_vessel"].mean()
            assert nums(cells[5 + k])[0] == pytest.approx(hits, abs=0.051)  # in %
            checked += 1
    assert checked == 18


@pytest.mark.reference
def test_the_authors_ferry_track_is_replayed(reference_data):
    """The real AIS track of ../shared/reference-data (a Halifax ferry) as moving traffic: each
    plan starts at a drawn time of the track, the ferry moves, plan_risk measures the pass."""
    env = gymnasium.make("harness/VesselNav-v0", map="halifax", traffic="ais", obstacles=0,
                         traffic_ais=str(reference_data / "ais" / "ais_ferry_simple.csv")).unwrapped
    assert env.traffic.tracks.report.rows == 50
    env.reset(seed=0)
    q0 = env.traffic_positions()
    assert len(q0) == 1
    for _ in range(3):
        _, _, term, trunc, _ = env.step(0)
        if term or trunc:
            break
    assert not np.array_equal(env.traffic_positions(), q0)  # the ferry moved
    risk = env.plan_risk()
    assert risk["min_distance_m"] > 0 and math.isfinite(risk["min_distance_m"])


def test_render_draws_the_moving_traffic(lake):
    env = traffic_env(lake, [line(55, 60, 0, -1, 40)], frames=2, render_mode="rgb_array")
    start_at(env, lake, (55, 40), (55, 95))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3
    from harness.envs.render import C_MOVING

    assert (frame == np.array(C_MOVING, np.uint8)).all(-1).any()


def test_report_shows_the_risk_metrics_of_a_traffic_suite():
    from pathlib import Path

    from harness.runner.report import build_report

    folder = Path(__file__).resolve().parents[2] / "results" / "reference" / "halifax-traffic-small"
    html, _ = build_report(folder, episodes=0)
    assert "near_miss_iqm" in html and "min_distance_m" in html and "synthetic:200/f2" in html
