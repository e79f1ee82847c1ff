"""harness/GridWorld-v0: the paper's 10 x 10 grid world."""

from __future__ import annotations

import warnings
from collections import Counter

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import harness  # noqa: F401  (registers the envs)
from harness.envs import grid_world as gw
from harness.envs.grid_world import GridWorldEnv
from harness.errors import ConfigError
from harness.registry import get_registry

UP, DOWN, LEFT, RIGHT = range(4)
GRID_MAPS = [n for n in get_registry().names("map")
             if get_registry().info("map", n).capabilities.get("env_kind") == "grid"]


def open_layout() -> np.ndarray:
    walls = np.zeros((10, 10), bool)
    walls[5, 2:8] = True
    return walls


def test_grid_maps_exist():
    assert {"toy-horizontal", "toy-vertical", "toy-diagonal"} <= set(GRID_MAPS)


@pytest.mark.parametrize("name", GRID_MAPS)
def test_check_env_and_spaces(name):
    env = gymnasium.make("harness/GridWorld-v0", map=name, render_mode="rgb_array")
    assert env.observation_space == gymnasium.spaces.Box(0, 255, (1, 10, 10), np.uint8)
    assert env.action_space == gymnasium.spaces.Discrete(4)
    assert env.unwrapped.action_type == "discrete"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    fixed = gymnasium.make("harness/GridWorld-v0", map=name, resample_layout=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(fixed.unwrapped)


@pytest.mark.parametrize("name", GRID_MAPS)
def test_observation_values_and_positions(name):
    env = GridWorldEnv(map=name)
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        v = obs[0]
        assert set(np.unique(v)) <= {gw.FREE, gw.WALL, gw.AGENT, gw.TARGET}
        assert (v == gw.AGENT).sum() == 1 and (v == gw.TARGET).sum() == 1
        assert v[info["position"]] == gw.AGENT and v[info["goal"]] == gw.TARGET
        assert np.array_equal(v == gw.WALL, env.layout)
        assert info["position"] != info["goal"]


def test_new_layout_per_episode_or_fixed():
    env = GridWorldEnv(map="toy-horizontal")
    env.reset(seed=0)
    layouts = {env.layout.tobytes()}
    for _ in range(10):
        env.reset()
        layouts.add(env.layout.tobytes())
    assert len(layouts) > 3
    fixed = GridWorldEnv(map="toy-horizontal", resample_layout=False)
    fixed.reset(seed=0)
    first = fixed.layout.copy()
    for _ in range(5):
        fixed.reset()
        assert np.array_equal(fixed.layout, first)
    given = GridWorldEnv(layout=open_layout())
    given.reset(seed=0)
    assert np.array_equal(given.layout, open_layout())


def test_same_seed_same_episodes():
    def run(seed):
        env = GridWorldEnv(map="toy-diagonal")
        obs, info = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        trace = [obs.tobytes()]
        for _ in range(200):
            obs, r, term, trunc, info = env.step(int(rng.integers(4)))
            trace.append((obs.tobytes(), r, info["outcome"]))
            if term or trunc:
                obs, info = env.reset()
                trace.append(obs.tobytes())
        return trace

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_outcomes_and_rewards():
    env = GridWorldEnv(layout=open_layout(), max_steps=50, shaping=0.1)
    env.set_plan((2, 2), (2, 5))
    env.reset(seed=0)
    _, r, term, trunc, info = env.step(RIGHT)
    assert info["outcome"] == "normal" and r == pytest.approx(0.1) and not (term or trunc)
    _, r, *_ , info = env.step(LEFT)
    assert r == pytest.approx(-0.1)
    env.step(RIGHT)
    env.step(RIGHT)
    _, r, term, _, info = env.step(RIGHT)
    assert info["outcome"] == "arrive_destination" and r == 1.0 and term
    assert info["plan_ended"] and info["plan_success"]
    # a wall
    env.set_plan((4, 4), (0, 0))
    env.reset()
    _, r, term, _, info = env.step(DOWN)
    assert info["outcome"] == "hit_land" and r == -1.0 and term and not info["plan_success"]
    assert info["position"] == (5, 4)
    # leaving the field
    env.set_plan((0, 3), (9, 9))
    env.reset()
    _, r, term, _, info = env.step(UP)
    assert info["outcome"] == "hit_land" and r == -1.0 and info["position"] == (-1, 3)
    # timeout after max_steps
    short = GridWorldEnv(layout=open_layout(), max_steps=4)
    short.set_plan((0, 0), (9, 9))
    short.reset(seed=0)
    for a in (RIGHT, LEFT, RIGHT, LEFT):
        _, r, term, trunc, info = short.step(a)
    assert info["outcome"] == "timeout" and trunc and not term and info["plan_ended"]
    with pytest.raises(RuntimeError):
        short.step(RIGHT)


def test_plan_ids_and_ratd_from_info():
    env = GridWorldEnv(map="toy-horizontal")
    obs, info = env.reset(seed=1)
    assert info["plan_id"] == 0
    rng = np.random.default_rng(2)
    ended = Counter()
    for _ in range(500):
        _, _, term, trunc, info = env.step(int(rng.integers(4)))
        assert info["plan_ended"] == (term or trunc)
        if term or trunc:
            ended[info["plan_success"]] += 1
            _, info = env.reset()
    assert info["plan_id"] == sum(ended.values())
    assert ended[True] > 0 and ended[False] > 0


def test_agent_and_target_connected():
    from scipy import ndimage

    walls = np.zeros((10, 10), bool)
    walls[:, 5] = True  # two separate halves
    env = GridWorldEnv(layout=walls)
    env.reset(seed=0)
    for _ in range(50):
        _, info = env.reset()
        labels, _ = ndimage.label(~walls)
        assert labels[info["position"]] == labels[info["goal"]]


def test_evaluate_transition_and_local_view_for_relabelling():
    env = GridWorldEnv(map="toy-horizontal")
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(200):
        obs, r, term, trunc, info = env.step(int(rng.integers(4)))
        if info["outcome"] != "timeout":
            assert env.evaluate_transition(info["prev_position"], info["position"],
                                           info["goal"]) == (r, term, info["outcome"])
        assert np.array_equal(env.local_view(info["position"], info["goal"]), obs)
        if term or trunc:
            env.reset()
    free = [tuple(map(int, p)) for p in np.argwhere(~env.layout)]
    p = next(p for p in free if p[1] + 1 < 10 and not env.layout[p[0], p[1] + 1])
    q = (p[0], p[1] + 1)
    assert env.evaluate_transition(p, q, q) == (1.0, True, "arrive_destination")
    assert env.evaluate_transition(p, q, p)[2] == "normal"
    assert env.evaluate_transition(p, (p[0], -1), q) == (-1.0, True, "hit_land")
    assert env.goal_in_view((0, 0), (9, 9)) and not env.goal_in_view((0, 0), (10, 0))


def test_rotate_action():
    env = GridWorldEnv()
    assert [env.rotate_action(a, 1) for a in (UP, LEFT, DOWN, RIGHT)] == [LEFT, DOWN, RIGHT, UP]
    for a in range(4):
        assert env.rotate_action(a, 4) == a
        e, n = env.action_directions[a]
        assert np.allclose(env.action_directions[env.rotate_action(a, 1)], (-n, e))


@pytest.mark.parametrize("k", [1, 2, 3])
def test_rotation_equivariance(k):
    gen = get_registry().get("map", "toy-diagonal")
    rng = np.random.default_rng(k)
    steps = 0
    for trial in range(20):
        walls = gen.generate(rng)
        a_env, b_env = GridWorldEnv(layout=walls), GridWorldEnv(layout=np.rot90(walls, k))
        oa, ia = a_env.reset(seed=trial)
        agent, target = ia["position"], ia["goal"]

        def rot(p, k=k, shape=walls.shape):
            r, c = p
            h, w = shape
            for _ in range(k):
                r, c, h, w = w - 1 - c, r, w, h
            return r, c

        b_env.set_plan(rot(agent), rot(target))
        ob, ib = b_env.reset(seed=trial)
        assert np.array_equal(np.rot90(oa, k, axes=(-2, -1)), ob)
        for _ in range(50):
            a = int(rng.integers(4))
            oa, ra, ta, tra, ia = a_env.step(a)
            ob, rb, tb, trb, ib = b_env.step(b_env.rotate_action(a, k))
            steps += 1
            assert np.array_equal(np.rot90(oa, k, axes=(-2, -1)), ob)
            assert ra == pytest.approx(rb)
            assert (ta, tra, ia["outcome"]) == (tb, trb, ib["outcome"])
            if ta or tra:
                break
    assert steps > 40


@pytest.mark.parametrize("bad", [4, -1, 1.5, np.nan, "up", True, [0]])
def test_bad_action(bad):
    def run(inject):
        env = GridWorldEnv(map="toy-vertical")
        env.reset(seed=2)
        rng = np.random.default_rng(0)
        trace = []
        for i in range(30):
            if inject and i == 3:
                with pytest.raises(ValueError):
                    env.step(bad)
            obs, r, term, trunc, info = env.step(int(rng.integers(4)))
            trace.append((obs.tobytes(), r, info["outcome"]))
            if term or trunc:
                env.reset()
        return trace

    assert run(True) == run(False)


@pytest.mark.parametrize("kwargs", [
    {"map": "halifax"}, {"map": "no-such-map"}, {"max_steps": 0}, {"shaping": float("nan")},
    {"layout": np.ones((10, 10), bool)}, {"render_mode": "human"}, {"map_params": {"nope": 1}},
])
def test_config_errors(kwargs):
    with pytest.raises(ConfigError):
        GridWorldEnv(**kwargs)


def test_render():
    env = GridWorldEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (200, 200, 3) and frame.dtype == np.uint8
