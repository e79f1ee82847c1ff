"""The example's plugins pass the harness's conformance checks, and do what they claim."""

from __future__ import annotations

import importlib.metadata

import numpy as np
import pytest
from harness.agents import EnvSpec
from harness.augment import Transition
from harness.maps import GeoMap
from harness.planning import path_in_water
from harness.testing import (
    check_agent,
    check_augmentation,
    check_dynamics,
    check_map,
    check_planner,
    check_scenario,
    check_simplifier,
    make_check_env,
    synthetic_map,
)

import harness_plugin_example
from harness_plugin_example.agents import WallFollower
from harness_plugin_example.augmentations import Mirror
from harness_plugin_example.dynamics import TidalDrift
from harness_plugin_example.maps import SydneyHarbour
from harness_plugin_example.planners import ThetaStarPlanner
from harness_plugin_example.scenarios import NearHeadOn
from harness_plugin_example.simplifiers import VisvalingamWhyatt

DIST = "harness-plugin-example"


def _installed() -> bool:
    try:
        importlib.metadata.distribution(DIST)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


@pytest.mark.skipif(not _installed(), reason=f"{DIST} is not installed (pip install the folder)")
def test_registered_through_the_entry_point():
    from harness.registry import get_registry

    reg = get_registry(refresh=True)
    for kind, name in [("agent", "wall-follower"), ("map", "sydney-harbour"),
                       ("planner", "theta-star"), ("simplifier", "visvalingam"),
                       ("augmentation", "mirror"), ("dynamics", "tidal-drift"),
                       ("scenario", "near-head-on")]:
        assert reg.info(kind, name).distribution == DIST


def test_hooks_return_the_classes():
    assert harness_plugin_example.register_agents() == [WallFollower]
    assert harness_plugin_example.register_maps() == [SydneyHarbour]
    assert harness_plugin_example.register_planners() == [ThetaStarPlanner]
    assert harness_plugin_example.register_simplifiers() == [VisvalingamWhyatt]
    assert harness_plugin_example.register_augmentations() == [Mirror]
    assert harness_plugin_example.register_dynamics() == [TidalDrift]
    assert harness_plugin_example.register_scenarios() == [NearHeadOn]


def test_agent_conforms():
    check_agent(WallFollower)
    check_agent(WallFollower, lookahead=4.0, epsilon=0.1)


def test_wall_follower_goes_round_land():
    """In a view with land between vessel and goal, the greedy move is blocked; the
    wall-follower takes a free move instead, and steers straight when the way is clear."""
    env = make_check_env("discrete")
    agent = WallFollower(env.observation_space, env.action_space, env_spec=EnvSpec.from_env(env))
    view = np.zeros((1, 21, 21), dtype=np.uint8)
    view[0, 2, 10] = 255  # goal due north
    assert agent.act(view) == 0  # N
    view[0, 4:8, 5:16] = 128  # a land bar across the way north
    a = agent.act(view)
    assert a != 0
    free = agent.clearance(view[0] == 128, (10.0, 10.0)) >= agent.config.lookahead
    assert free[a]


def test_map_conforms():
    m = check_map(SydneyHarbour, resolution=0.0005,
                  expect_water=[(151.25, -33.85), (151.30, -33.84)],  # harbour, the Heads
                  expect_land=[(151.21, -33.81)])  # North Shore
    assert m.shape == (200, 320)
    assert 0.2 < m.water_fraction < 0.4


def test_planner_conforms():
    check_planner(ThetaStarPlanner, nodes_x=40)
    # and on the real harbour: from the inner harbour out to the Heads
    sydney = SydneyHarbour(resolution=0.0005).load()
    check_planner(ThetaStarPlanner, sydney, queries=[((151.25, -33.85), (151.30, -33.84))],
                  n_random=4, nodes_x=80)


def test_theta_star_is_any_angle_and_not_longer_than_astar():
    from harness_plugins.planners.astar import AStarPlanner

    m = synthetic_map()
    theta = ThetaStarPlanner(nodes_x=40).prepare(m)
    astar = AStarPlanner(nodes_x=40).prepare(m)
    start, goal = m.index_to_lonlat(140, 20), m.index_to_lonlat(70, 130)
    start, goal = tuple(map(float, start)), tuple(map(float, goal))
    t, a = theta.plan(start, goal), astar.plan(start, goal)
    assert t.reachable and a.reachable
    assert path_in_water(m, t.path)
    assert t.length_deg <= a.length_deg + 1e-12
    assert len(t.path) < len(a.path)
    # headings not restricted to multiples of 45 degrees
    d = np.diff(t.path, axis=0)
    ang = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 45
    assert np.any((ang > 1) & (ang < 44))


def test_simplifier_conforms():
    check_simplifier(VisvalingamWhyatt)
    check_simplifier(VisvalingamWhyatt, tolerance=0.0)
    check_simplifier(VisvalingamWhyatt, tolerance=0.01, land_aware=False)


def test_visvalingam_removes_small_wiggles_and_respects_land():
    x = np.linspace(0, 1, 101)
    path = np.column_stack([x, 1e-5 * np.sin(40 * x)])
    keep = VisvalingamWhyatt(tolerance=0.01).keep_indices(path)
    assert keep.tolist() == [0, 100]
    # a U-shaped path round a land block: without the map the chord crosses land
    land = np.zeros((40, 40), dtype=bool)
    land[5:30, 15:25] = True
    m = GeoMap(land, (0.0, 0.04, 0.0, 0.04), 0.001, "u")
    pts = [m.index_to_lonlat(r, c) for r, c in [(10, 10), (35, 10), (35, 30), (10, 30)]]
    u = np.array([[float(a), float(b)] for a, b in pts])
    dense = np.vstack([np.linspace(u[i], u[i + 1], 20, endpoint=False) for i in range(3)] + [u[-1:]])
    assert path_in_water(m, dense)
    vw = VisvalingamWhyatt(tolerance=1.0)
    assert not path_in_water(m, vw.simplify(dense))
    assert path_in_water(m, vw.simplify(dense, m))


def test_augmentation_conforms():
    check_augmentation(Mirror)
    check_augmentation(Mirror, axes="east-west")
    check_augmentation(Mirror, axes="north-south", mode="sample")


def test_mirror_flips_view_and_action():
    env = make_check_env("discrete")
    aug = Mirror(axes="east-west")
    aug.bind(env)
    obs, _ = env.reset(seed=0)
    nxt, r, term, trunc, info = env.step(1)  # NE
    out = aug.augment([Transition(obs, 1, r, nxt, term, trunc, info)], env)
    assert len(out) == 2
    assert np.array_equal(out[1].obs, obs[..., ::-1]) and out[1].action == 7  # NW
    with pytest.raises(Exception, match="axes must be one of"):
        Mirror(axes="diagonal")


def test_dynamics_conforms():
    check_dynamics(TidalDrift)
    check_dynamics(TidalDrift, amplitude=0.0)


def test_tidal_drift_reverses_with_the_tide():
    d = TidalDrift(amplitude=1.0, direction=90.0, period=400.0)
    d.bind(action_type="continuous", velocity=0.001, time_step=100.0, latitude=44.6)
    d.reset(0.0)
    still = np.zeros(2)
    east = [d.step(still)[0] * d.metres_per_deg_lon / 100.0 for _ in range(4)]
    assert east == pytest.approx([1.0, 0.0, -1.0, 0.0], abs=1e-9)  # flood, slack, ebb, slack


def test_scenario_set_conforms():
    scenarios = check_scenario(NearHeadOn)
    assert [s.name for s in scenarios] == ["near-head-on-150m", "near-head-on-50m",
                                           "near-head-on+0m", "near-head-on+50m",
                                           "near-head-on+150m"]
    check_scenario(NearHeadOn, offsets=[0.0], speed_kn=6.0)
