"""harness/VesselNav-v0: API checks, determinism, collisions, outcomes, equivariance."""

from __future__ import annotations

import math
import warnings
from collections import Counter

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import harness  # noqa: F401  (registers the envs)
from harness.dynamics import ACTION_DIRECTIONS
from harness.envs import views
from harness.envs.nav.env import VesselNavEnv
from harness.envs.nav.settings import OUTCOMES
from harness.errors import ConfigError, HarnessError
from harness.maps import GeoMap
from harness.planning import PathPlanner, PlanResult, Simplifier
from harness.registry import get_registry

RES = 0.0002


# -- helpers ---------------------------------------------------------------------------------
class StraightPlanner(PathPlanner):
    """Test planner: the straight segment when it stays in water."""

    name = "test-straight"

    def prepare(self, geomap):
        self.geomap = geomap
        return self

    def plan(self, start, goal):
        t = np.linspace(0.0, 1.0, 40)[:, None]
        pts = np.asarray(start) + t * (np.asarray(goal) - np.asarray(start))
        if self.geomap.is_land(pts[:, 0], pts[:, 1]).any():
            return PlanResult.unreachable("land in the way")
        return PlanResult(pts[[0, -1]], True, length_deg=float(np.hypot(*(pts[-1] - pts[0]))))


class KeepAll(Simplifier):
    name = "test-keep"

    def keep_indices(self, path, geomap=None):
        return np.arange(len(path))


def make_map(h: int = 120, w: int = 160) -> GeoMap:
    """Water with a land border, an island, a 1-px vertical spit and a 1-px diagonal spit."""
    land = np.zeros((h, w), bool)
    land[:4], land[-4:], land[:, :4], land[:, -4:] = True, True, True, True
    land[70:90, 110:130] = True  # island
    land[10:50, 60] = True  # vertical spit, 1 px wide
    for i in range(30):  # diagonal spit: pixels touching only at corners
        land[60 + i, 10 + i] = True
    return GeoMap(land, (-63.6, -63.6 + w * RES, 44.6, 44.6 + h * RES), RES, "test-lake")


@pytest.fixture(scope="module")
def geomap() -> GeoMap:
    return make_map()


def centre(gm: GeoMap, r: float, c: float) -> tuple[float, float]:
    lon, lat = gm.index_to_lonlat(r, c)
    return float(lon), float(lat)


def make_env(gm: GeoMap, **kw) -> VesselNavEnv:
    kw.setdefault("planner", StraightPlanner())
    kw.setdefault("simplifier", KeepAll())
    kw.setdefault("obstacles", 5)
    kw.setdefault("d_max", 0.01)
    return VesselNavEnv(map=gm, **kw)


def start(env: VesselNavEnv, gm: GeoMap, origin_px, dest_px, path_px=None, obstacles_px=(),
          seed: int = 0):
    path = None if path_px is None else [centre(gm, *p) for p in path_px]
    env.set_plan(centre(gm, *origin_px), centre(gm, *dest_px),
                 obstacles=[centre(gm, *p) for p in obstacles_px], path=path)
    return env.reset(seed=seed)


N, NE, E, SE, S, SW, W, NW = range(8)


# -- registration, spaces, contract ------------------------------------------------------------
def test_registered_on_import_and_make(geomap):
    assert "harness/VesselNav-v0" in gymnasium.registry
    env = gymnasium.make("harness/VesselNav-v0", map=geomap, planner=StraightPlanner(),
                         simplifier=KeepAll(), obstacles=3, d_max=0.01)
    obs, info = env.reset(seed=1)
    assert env.observation_space == gymnasium.spaces.Box(0, 255, (1, 51, 51), np.uint8)
    assert env.action_space == gymnasium.spaces.Discrete(8)
    assert obs.shape == (1, 51, 51) and obs.dtype == np.uint8
    assert set(info) >= {"plan_id", "position", "goal"}
    u = env.unwrapped
    assert u.action_type == "discrete"
    assert u.action_directions.shape == (8, 2)
    cont = gymnasium.make("harness/VesselNav-v0", map=geomap, planner=StraightPlanner(),
                          simplifier=KeepAll(), action_type="continuous", d_max=0.01)
    assert cont.action_space == gymnasium.spaces.Box(-1, 1, (2,), np.float32)
    assert cont.unwrapped.action_directions is None


def test_rotate_action_discrete_and_continuous(geomap):
    env = make_env(geomap)
    # one quarter turn counter-clockwise: N -> W, E -> N, NE -> NW, S -> E
    assert [env.rotate_action(a, 1) for a in (N, E, NE, S, SW)] == [W, N, NW, E, SE]
    for a in range(8):
        assert env.rotate_action(a, 4) == a
        assert env.rotate_action(env.rotate_action(a, 1), 3) == a
        e, n = ACTION_DIRECTIONS[a]
        assert np.allclose(ACTION_DIRECTIONS[env.rotate_action(a, 1)], (-n, e))
    assert np.array_equal(env.rotate_action(np.array([0, 2, 4]), 2), [4, 6, 0])
    cont = make_env(geomap, action_type="continuous")
    assert np.allclose(cont.rotate_action([0.3, -0.7], 1), [0.7, 0.3])
    assert np.allclose(cont.rotate_action([[0.3, -0.7]], 3), [[-0.7, -0.3]])


@pytest.mark.parametrize("action_type", ["discrete", "continuous"])
@pytest.mark.parametrize("episode", ["goal", "plan"])
@pytest.mark.parametrize("view_channels", ["single", "layers"])
def test_check_env(geomap, action_type, episode, view_channels):
    env = gymnasium.make("harness/VesselNav-v0", map=geomap, planner=StraightPlanner(),
                         simplifier=KeepAll(), d_max=0.01, action_type=action_type,
                         episode=episode, view_channels=view_channels, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures
        check_env(env.unwrapped)


@pytest.mark.parametrize("planner", get_registry().names("planner"))
def test_registry_planners_and_simplifiers(geomap, planner):
    for simplifier in get_registry().names("simplifier"):
        env = VesselNavEnv(map=geomap, planner=planner, planner_params={"nodes_x": 24},
                           simplifier=simplifier, d_max=0.01, obstacles=3)
        obs, info = env.reset(seed=4)
        plan = env.plan
        assert not geomap.is_land(*plan.origin) and not geomap.is_land(*plan.destination)
        assert math.dist(plan.origin, plan.destination) <= 0.01
        assert tuple(plan.waypoints[-1]) == plan.destination
        rng = np.random.default_rng(0)
        for _ in range(30):
            obs, r, term, trunc, info = env.step(int(rng.integers(8)))
            assert obs.shape == (1, 51, 51)
            if term or trunc:
                env.reset()


# -- determinism --------------------------------------------------------------------------------
def rollout(env, seed, n, policy_seed=0):
    rng = np.random.default_rng(policy_seed)
    obs, info = env.reset(seed=seed)
    out = [(obs.tobytes(), info["plan_id"], info["position"], info["goal"])]
    for _ in range(n):
        if env.action_type == "discrete":
            a = int(rng.integers(8))
        else:
            a = rng.uniform(-1, 1, 2).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        out.append((obs.tobytes(), r, term, trunc, info["outcome"], info["position"]))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs.tobytes(), info["plan_id"], info["goal"]))
    return out


@pytest.mark.parametrize("action_type", ["discrete", "continuous"])
def test_same_seed_same_trajectory(geomap, action_type):
    a = rollout(make_env(geomap, action_type=action_type), 11, 300)
    b = rollout(make_env(geomap, action_type=action_type), 11, 300)
    assert a == b
    c = rollout(make_env(geomap, action_type=action_type), 12, 300)
    assert a != c


def test_plans_do_not_depend_on_actions(geomap):
    """The k-th plan after reset(seed) is the same whatever the agent does."""
    plans = []
    for policy in (0, 1):
        env = make_env(geomap)
        seen = {}
        rng = np.random.default_rng(policy)
        env.reset(seed=5)
        seen[env.plan.plan_id] = env.plan
        while len(seen) < 8:
            a = int(rng.integers(8)) if policy else E  # random walk vs always east
            _, _, term, trunc, info = env.step(a)
            if term or trunc:
                env.reset()
                seen[env.plan.plan_id] = env.plan
        plans.append(seen)
    for pid in range(8):
        p, q = plans[0][pid], plans[1][pid]
        assert p.origin == q.origin and p.destination == q.destination
        assert np.array_equal(p.obstacles, q.obstacles)


def test_reset_seed_restarts_plan_sequence(geomap):
    env = make_env(geomap)
    env.reset(seed=3)
    first = env.plan
    for _ in range(5):
        env.reset(options={"new_plan": True})
    assert env.plan.plan_id == 5
    env.reset(seed=3)
    assert env.plan.plan_id == 0 and env.plan.origin == first.origin


# -- observation -----------------------------------------------------------------------------------
def test_view_values_and_layout(geomap):
    env = make_env(geomap)
    # vessel 10 px east of the vertical spit's column, goal 8 px south
    obs, info = start(env, geomap, (30, 70), (38, 70), obstacles_px=[(30, 80)])
    v = obs[0]
    assert set(np.unique(v)) <= {views.WATER, views.LAND, views.OBSTACLE, views.GOAL}
    c = 25
    assert v[c, c] == views.WATER
    # row 0 = north: the spit (column 60) is 10 px west of the centre, rows 10..49
    assert (v[c - 5:c + 5, c - 10] == views.LAND).all() and v[c, c - 9] == views.WATER
    # the obstacle (0.95 px radius) 10 px east: a 3 x 3 block
    assert (v[c - 1:c + 2, c + 9:c + 12] == views.OBSTACLE).all()
    assert v[c, c + 13] == views.WATER
    # the goal 8 px south, drawn with radius goal_radius / 2 = 2.5 px: a 5 x 5 block
    assert (v[c + 6:c + 11, c - 2:c + 3] == views.GOAL).all()
    assert v[c + 8, c + 3] == views.WATER
    # beyond the map's west edge everything is land
    obs, _ = start(env, geomap, (30, 8), (30, 14))
    assert (obs[0][:, :17] == views.LAND).all()
    # local_view reproduces the observation; layers agree with the single channel
    assert np.array_equal(env.local_view(env.position, env.goal), obs)
    lay = make_env(geomap, view_channels="layers")
    o2, _ = start(lay, geomap, (30, 70), (38, 70), obstacles_px=[(30, 80)])
    o1, _ = start(env, geomap, (30, 70), (38, 70), obstacles_px=[(30, 80)])
    assert o2.shape == (3, 51, 51)
    assert np.array_equal(o2[0] == 255, o1[0] == views.LAND)
    assert np.array_equal(o2[1] == 255, o1[0] == views.OBSTACLE)
    assert np.array_equal(o2[2] == 255, o1[0] == views.GOAL)


def test_local_view_relabels_goal(geomap):
    env = make_env(geomap)
    obs, info = start(env, geomap, (30, 90), (40, 90))
    g2 = centre(geomap, 30, 100)
    v = env.local_view(info["position"], g2)[0]
    assert (v[23:28, 33:38] == views.GOAL).all() and (v == views.GOAL).sum() == 25
    assert env.goal_in_view(info["position"], g2)
    assert not env.goal_in_view(info["position"], centre(geomap, 30, 116))


# -- collisions and outcomes --------------------------------------------------------------------
def test_swept_collision_thin_vertical_spit(geomap):
    env = make_env(geomap)
    # 2 px west of the 1-px spit at column 60: one 5 px step east would end in water beyond it
    start(env, geomap, (30, 58), (30, 66), path_px=[(30, 58), (30, 66)])
    assert not geomap.is_land(*centre(geomap, 30, 63))
    _, r, term, _, info = env.step(E)
    assert info["outcome"] == "hit_land" and term and r == -5.0 and info["plan_ended"]


def test_swept_collision_diagonal_spit(geomap):
    env = make_env(geomap)
    # the diagonal spit land[60 + i, 10 + i]: a NE move from (72, 19) passes between the
    # corner-touching land pixels (71, 21) and (70, 20)... and must hit them
    o = (72, 20)
    assert not geomap.land[o] and not geomap.land[67, 25]
    start(env, geomap, o, (64, 26), path_px=[o, (64, 26)])
    _, _, term, _, info = env.step(NE)
    assert info["outcome"] == "hit_land" and term


def seg_point_distance(a, b, p) -> float:
    a, b, p = np.asarray(a), np.asarray(b), np.asarray(p)
    d = b - a
    t = 0.0 if not d.any() else float(np.clip(np.dot(p - a, d) / np.dot(d, d), 0, 1))
    return float(np.linalg.norm(a + t * d - p))


def test_obstacle_contact_never_missed(geomap):
    """The per-step fast path (a hazard-raster slice) never skips a grazing contact."""
    env = make_env(geomap, action_type="continuous")
    rng = np.random.default_rng(0)
    radius = (env.agent_radius + env.obstacle_radius) / RES  # pixels
    hits = misses = 0
    for trial in range(60):
        o = np.array([30.5, 90.5]) + rng.uniform(-0.5, 0.5, 2)
        obs_px = o + rng.uniform(-6, 6, (6, 2))
        origin = tuple(geomap.pixel_to_lonlat(o[0], o[1]))
        env.set_plan(origin, centre(geomap, 30, 110),
                     obstacles=[tuple(geomap.pixel_to_lonlat(*p)) for p in obs_px],
                     path=[origin, centre(geomap, 30, 110)])
        env.reset(seed=trial)
        for _ in range(10):
            a = rng.uniform(-1, 1, 2)
            y0, x0 = (float(v) for v in geomap.lonlat_to_pixel(*env.position))
            pos = (env.position[0] + a[0] * env.velocity, env.position[1] + a[1] * env.velocity)
            y1, x1 = (float(v) for v in geomap.lonlat_to_pixel(*pos))
            d = min(seg_point_distance((y0, x0), (y1, x1), p) for p in obs_px)
            _, _, outcome = env.evaluate_transition(env.position, pos, env.goal)
            if abs(d - radius) < 1e-6:
                continue  # numerically ambiguous
            assert (outcome == "hit_obstacle") == (d < radius), (d, outcome)
            hits += d < radius
            misses += d >= radius
    assert hits > 20 and misses > 20


def test_segment_traversal_matches_dense_sampling():
    from harness.envs import geometry

    rng = np.random.default_rng(4)
    for _ in range(300):
        grid = rng.random((30, 30)) < 0.15
        y0, x0 = rng.uniform(8, 22, 2)
        y1, x1 = np.array([y0, x0]) + rng.uniform(-7, 7, 2)
        t = np.linspace(0, 1, 20001)
        ys, xs = y0 + t * (y1 - y0), x0 + t * (x1 - x0)
        hit = grid[np.floor(ys).astype(int), np.floor(xs).astype(int)]
        t_exact = geometry.first_cell_hit(grid, y0, x0, y1, x1)
        if hit.any():
            assert t_exact is not None and t_exact <= t[np.argmax(hit)] + 1e-9
            assert t_exact >= t[np.argmax(hit)] - 2e-4
        else:
            assert t_exact is None
    # exactly through a corner between two diagonal land pixels: touched
    grid = np.zeros((10, 10), bool)
    grid[4, 5] = grid[5, 4] = True
    assert geometry.first_cell_hit(grid, 4.5, 4.5, 5.5, 5.5) is not None
    assert geometry.first_cell_hit(grid, 4.5, 4.5, 4.5, 4.9) is None


def test_leaving_the_map_is_hit_land(geomap):
    gm = GeoMap(np.zeros((60, 60), bool), (-63.6, -63.6 + 60 * RES, 44.6, 44.6 + 60 * RES), RES, "open")
    env = make_env(gm, obstacles=0)
    start(env, gm, (30, 2), (30, 10))
    _, r, term, _, info = env.step(W)
    assert info["outcome"] == "hit_land" and term


def test_every_outcome_reachable(geomap):
    seen = Counter()
    env = make_env(geomap)
    # arrive_target, then arrive_destination, along a path with an intermediate point
    far = [(30, 90), (30, 110), (30, 120)]
    obs, info = start(env, geomap, (30, 90), (30, 120), path_px=far)
    assert info["goal"] == centre(geomap, 30, 110)  # the last path point inside the box
    for episode in range(2):
        while True:
            _, r, term, trunc, info = env.step(E)
            seen[info["outcome"]] += 1
            if term or trunc:
                break
        if episode == 0:
            assert info["outcome"] == "arrive_target" and r == 5.0 and not info["plan_ended"]
            _, info = env.reset()
            assert info["goal"] == centre(geomap, 30, 120) and info["plan_id"] == 0
    assert info["outcome"] == "arrive_destination" and term and info["plan_success"]
    # hit_land: into the vertical spit
    start(env, geomap, (30, 63), (30, 70), path_px=[(30, 63), (30, 70)])
    _, r, term, _, info = env.step(W)
    assert info["outcome"] == "hit_land" and term and r == -5.0 and info["plan_ended"]
    seen[info["outcome"]] += 1
    # hit_obstacle: an obstacle 4 px east
    start(env, geomap, (30, 90), (40, 90), obstacles_px=[(30, 94)])
    _, r, term, _, info = env.step(E)
    assert info["outcome"] == "hit_obstacle" and term and r == -5.0 and not info["plan_success"]
    seen[info["outcome"]] += 1
    # vanish_target: the goal 24 px east; one step west puts it out of the view
    start(env, geomap, (30, 90), (30, 114))
    _, r, term, _, info = env.step(W)
    assert info["outcome"] == "vanish_target" and term and r == -5.0 and info["plan_ended"]
    seen[info["outcome"]] += 1
    # timeout: max_steps moves without arriving
    short = make_env(geomap, max_steps=4)
    start(short, geomap, (30, 90), (30, 110))
    for a in (E, W, E, W):
        _, r, term, trunc, info = short.step(a)
        seen[info["outcome"]] += 1
    assert info["outcome"] == "timeout" and trunc and not term and info["plan_ended"]
    assert not info["plan_success"]
    assert set(seen) == set(OUTCOMES) - {"hit_vessel"}  # hit_vessel: tests/envs/test_nav_traffic.py


def test_max_episodes_ends_plan(geomap):
    env = make_env(geomap, max_episodes=2, goal_box=4)
    start(env, geomap, (30, 80), (30, 100), path_px=[(30, 80), (30, 84), (30, 88), (30, 100)])
    _, _, term, _, info = env.step(E)
    assert info["outcome"] == "arrive_target" and term and not info["plan_ended"]
    env.reset()
    _, _, term, _, info = env.step(E)
    assert info["outcome"] == "arrive_target" and info["plan_ended"] and not info["plan_success"]
    _, info = env.reset()
    assert info["plan_id"] == 1  # a new plan


def test_plan_mode_spans_the_plan(geomap):
    env = make_env(geomap, episode="plan")
    start(env, geomap, (30, 90), (30, 120), path_px=[(30, 90), (30, 110), (30, 120)])
    outcomes = []
    while True:
        _, _, term, trunc, info = env.step(E)
        outcomes.append(info["outcome"])
        if term or trunc:
            break
        assert not info["plan_ended"]
    assert "arrive_target" in outcomes and outcomes[-1] == "arrive_destination"
    assert info["plan_success"]


def test_reward_formula(geomap):
    import cv2

    env = make_env(geomap, reward_goal_coef=1000.0, reward_land_coef=20.0, reward_step=-0.01)
    _, info = start(env, geomap, (30, 66), (30, 80))
    _, r, _, _, info = env.step(W)  # towards the spit: closer to land, further from the goal
    assert info["outcome"] == "normal"
    padded = np.pad(~geomap.land, 1, constant_values=False).astype(np.uint8)
    dist = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1] * RES
    p0, p1, g = info["prev_position"], info["position"], info["goal"]
    dg = math.dist(p0, g) - math.dist(p1, g)
    dl = dist[30, 66] - dist[30, 61]
    assert r == pytest.approx(1000 * dg - 20 * dl - 0.01, rel=1e-6)
    assert r < 0


def test_evaluate_transition_matches_step(geomap):
    env = make_env(geomap, obstacles=20)
    env.reset(seed=2)
    rng = np.random.default_rng(3)
    n_checked = Counter()
    for _ in range(400):
        _, r, term, trunc, info = env.step(int(rng.integers(8)))
        if info["outcome"] != "timeout":
            r2, term2, out2 = env.evaluate_transition(info["prev_position"], info["position"],
                                                      info["goal"])
            assert (r2, term2, out2) == (r, term, info["outcome"])
            n_checked[out2] += 1
        if term or trunc:
            env.reset()
    assert len(n_checked) >= 3


def test_ratd_from_info(geomap):
    env = make_env(geomap)
    env.reset(seed=8)
    rng = np.random.default_rng(1)
    ended = succeeded = 0
    for _ in range(500):
        _, _, term, trunc, info = env.step(int(rng.integers(8)))
        ended += info["plan_ended"]
        succeeded += info["plan_success"]
        assert info["plan_success"] <= info["plan_ended"]
        if term or trunc:
            env.reset()
    assert ended == env.plans_ended > 10 and succeeded == env.plans_succeeded


# -- bad input -----------------------------------------------------------------------------------
@pytest.mark.parametrize("action_type,bad", [
    ("discrete", 8), ("discrete", -1), ("discrete", 2.5), ("discrete", np.nan), ("discrete", "N"),
    ("discrete", True), ("discrete", [1, 2]),
    ("continuous", [np.nan, 0.0]), ("continuous", [1.5, 0.0]), ("continuous", [0.1]),
    ("continuous", "x"), ("continuous", [[0.1, 0.2]]), ("continuous", [np.inf, 0.0]),
])
def test_bad_action_raises_and_changes_nothing(geomap, action_type, bad):
    def run(inject: bool):
        env = make_env(geomap, action_type=action_type)
        env.reset(seed=21)
        rng = np.random.default_rng(0)
        trace = []
        for i in range(40):
            if inject and i == 5:
                with pytest.raises(ValueError):
                    env.step(bad)
            a = int(rng.integers(8)) if action_type == "discrete" else rng.uniform(-1, 1, 2)
            obs, r, term, trunc, info = env.step(a)
            trace.append((obs.tobytes(), r, info["outcome"], info["position"]))
            if term or trunc:
                env.reset()
        return trace

    assert run(True) == run(False)


@pytest.mark.parametrize("kwargs", [
    {"map": "no-such-map"}, {"planner": "no-such-planner"}, {"simplifier": "nope"},
    {"velocity": 0}, {"velocity": float("nan")}, {"d_max": -1}, {"obstacles": -2},
    {"obstacles": 2.5}, {"action_type": "hybrid"}, {"episode": "forever"},
    {"view_size": 50}, {"goal_box": 40}, {"view_channels": "rgb"}, {"render_mode": "human"},
    {"planner_params": {"bogus": 1}, "planner": "floyd"}, {"map": "toy-horizontal"},
])
def test_config_errors(geomap, kwargs):
    kw = {"map": geomap, "planner": StraightPlanner(), "simplifier": KeepAll(), **kwargs}
    with pytest.raises(ConfigError):
        VesselNavEnv(**kw)


def test_set_plan_rejects_land(geomap):
    env = make_env(geomap)
    with pytest.raises(HarnessError):
        env.set_plan(centre(geomap, 80, 120), centre(geomap, 30, 30))


# -- equivariance (what SAR relies on) -------------------------------------------------------------
def rotate_point(gm: GeoMap, gm_rot: GeoMap, p, k: int = 1):
    y, x = (float(v) for v in gm.lonlat_to_pixel(*p))
    h, w = gm.shape
    for _ in range(k % 4):  # np.rot90: (y, x) -> (w - x, y), the shape swaps
        y, x, h, w = w - x, y, w, h
    lon, lat = gm_rot.pixel_to_lonlat(y, x)
    return float(lon), float(lat)


@pytest.mark.parametrize("action_type", ["discrete", "continuous"])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_rotation_equivariance(geomap, action_type, k):
    gm_rot = geomap.rot90(k)
    origin, dest = centre(geomap, 30, 75), centre(geomap, 44, 97)
    path = [origin, centre(geomap, 40, 85), centre(geomap, 44, 97)]
    obstacles = [centre(geomap, 33, 80), centre(geomap, 24, 70), centre(geomap, 45, 88)]
    rot = [rotate_point(geomap, gm_rot, p, k) for p in [origin, dest, *path, *obstacles]]
    r_origin, r_dest, r_path, r_obst = rot[0], rot[1], rot[2:5], rot[5:]
    steps = 0
    outcomes = Counter()
    a_env = make_env(geomap, action_type=action_type)
    b_env = make_env(gm_rot, action_type=action_type)
    for trial in range(25):
        a_env.set_plan(origin, dest, obstacles=obstacles, path=path)
        b_env.set_plan(r_origin, r_dest, obstacles=r_obst, path=r_path)
        oa, ia = a_env.reset(seed=trial)
        ob, ib = b_env.reset(seed=trial)
        rng = np.random.default_rng(trial)
        for _ in range(60):
            assert np.array_equal(np.rot90(oa, k, axes=(-2, -1)), ob)
            if action_type == "discrete":
                a = int(rng.integers(8))
            else:  # multiples of 1 px keep the vessel on pixel centres (exact comparison)
                a = (rng.integers(-5, 6, 2) * 0.2).astype(np.float32)
            oa, ra, ta, tra, ia = a_env.step(a)
            ob, rb, tb, trb, ib = b_env.step(b_env.rotate_action(a, k))
            steps += 1
            outcomes[ia["outcome"]] += 1
            assert ia["outcome"] == ib["outcome"]
            assert ra == pytest.approx(rb, abs=1e-9)
            assert (ta, tra, ia["plan_ended"]) == (tb, trb, ib["plan_ended"])
            if ta or tra:
                assert np.array_equal(np.rot90(oa, k, axes=(-2, -1)), ob)
                if ia["plan_ended"]:
                    break
                oa, ia = a_env.reset()
                ob, ib = b_env.reset()
    assert steps > 60 and len(outcomes) >= 3


# -- obstacles from AIS, rendering, the real map ----------------------------------------------------
def test_ais_obstacles_from_array(geomap):
    pts = [centre(geomap, 20 + 3 * i, 90) for i in range(12)]
    env = make_env(geomap, ais=np.array(pts), obstacles=5)
    env.reset(seed=0)
    obs = env.plan.obstacles
    assert len(obs) == 5
    assert all(tuple(p) in set(pts) for p in obs.tolist())


def test_ais_outside_map_is_config_error(geomap):
    with pytest.raises(ConfigError):
        make_env(geomap, ais=np.array([[0.0, 0.0]]))


def test_render_rgb_array(geomap):
    env = make_env(geomap, render_mode="rgb_array")
    env.reset(seed=1)
    env.step(E)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[1] > frame.shape[0]  # map and local view side by side
    assert make_env(geomap).render() is None


@pytest.fixture(scope="module")
def halifax_env():
    return VesselNavEnv(map="halifax", planner="floyd", simplifier="rdp")


def test_halifax_defaults(halifax_env):
    env = halifax_env
    assert env.velocity == 0.001 and env.d_max == 0.02 and env.n_obstacles == 30
    assert (env.agent_radius, env.goal_radius, env.obstacle_radius) == (0.00009, 0.001, 0.00019)
    assert env.max_steps == 100 and env.max_episodes == 100 and env.episode_mode == "goal"
    obs, info = env.reset(seed=0)
    assert len(env.plan.obstacles) == 30
    made = gymnasium.make("harness/VesselNav-v0", map=env.geomap, planner="floyd",
                          render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(made.unwrapped)
    outcomes = Counter()
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        _, _, term, trunc, info = env.step(int(rng.integers(8)))
        outcomes[info["outcome"]] += 1
        if term or trunc:
            env.reset()
    assert {"normal", "hit_land", "vanish_target", "arrive_target"} <= set(outcomes)


@pytest.mark.reference
def test_ais_reference_ferry(reference_data, halifax_env):
    from harness.ais.readers import read_ais_csv

    path = reference_data / "ais" / "ais_ferry_simple.csv"
    ais = read_ais_csv(path)
    env = VesselNavEnv(map=halifax_env.geomap, planner=halifax_env.planner, simplifier="rdp",
                       ais=path)
    env.reset(seed=0)
    obs = env.plan.obstacles
    assert 0 < len(obs) <= 30
    known = {tuple(p) for p in ais.positions.tolist()}
    assert all(tuple(p) in known for p in obs.tolist())
    assert not env.geomap.is_land(obs[:, 0], obs[:, 1]).any()
