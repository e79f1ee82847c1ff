"""Environment throughput (run with ``pytest tests/benchmarks/test_bench_env.py --benchmark-only``).

Targets (issue "Environments"): VesselNav-v0 with random discrete actions on Halifax, 30
obstacles, plans re-planned as they end, >= 20,000 steps/s on one core (unwrapped; the
Gymnasium-wrapped figure is reported beside it); with 50 moving vessels >= 10,000 steps/s
(issue "traffic that moves"); the batched local-view cutter >= 200,000 views/s. ``extra_info`` of each benchmark carries the rate computed from the fastest round.
"""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import harness  # noqa: F401  (registers the envs)
from harness.envs import views
from harness.envs.grid_world import GridWorldEnv
from harness.envs.vessel_nav import VesselNavEnv
from harness.errors import HarnessError

STEPS = 20_000
N_VIEWS = 4096


@pytest.fixture(scope="module")
def halifax():
    try:
        env = VesselNavEnv(map="halifax", planner="floyd", simplifier="rdp", obstacles=30)
    except HarnessError as exc:  # pragma: no cover - map data missing
        pytest.skip(f"halifax unavailable: {exc}")
    return env.geomap


def _run(env, actions):
    step, reset = env.step, env.reset
    for a in actions:
        _, _, term, trunc, _ = step(a)
        if term or trunc:
            reset()


def _rate(benchmark, n, key):
    best = benchmark.stats.stats.min
    benchmark.extra_info[key] = round(n / best)


def _vessel_env(geomap, wrapped: bool, **kw):
    kw = {"map": geomap, "planner": "floyd", "simplifier": "rdp", "obstacles": 30, **kw}
    env = gymnasium.make("harness/VesselNav-v0", **kw) if wrapped else VesselNavEnv(**kw)
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("wrapped", [False, True], ids=["unwrapped", "gymnasium.make"])
def test_bench_vesselnav_random_discrete(benchmark, halifax, wrapped):
    env = _vessel_env(halifax, wrapped)
    actions = np.random.default_rng(0).integers(0, 8, STEPS).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=5, iterations=1, warmup_rounds=1)
    _rate(benchmark, STEPS, "steps_per_s")
    u = env.unwrapped
    benchmark.extra_info["plans_ended"] = u.plans_ended


def test_bench_vesselnav_random_continuous(benchmark, halifax):
    env = _vessel_env(halifax, False, action_type="continuous")
    rng = np.random.default_rng(0)
    actions = list(rng.uniform(-1, 1, (STEPS, 2)).astype(np.float32))
    benchmark.pedantic(_run, args=(env, actions), rounds=3, iterations=1, warmup_rounds=1)
    _rate(benchmark, STEPS, "steps_per_s")


def test_bench_vesselnav_steps_only(benchmark, halifax):
    """Steps inside one long-lived plan (no re-planning): the per-step cost alone."""
    env = _vessel_env(halifax, False, max_steps=10**9, goal_box=1, reward_vanish=0.0)
    rng = np.random.default_rng(0)

    def run():
        env.reset(options={"new_plan": True})
        u = env.unwrapped
        for a in rng.integers(0, 8, 2000).tolist():
            # evaluate a move and observe, staying put: the per-step work without the plan
            u._evaluate(u._pos, (u._pos[0] + u._deltas[a][0], u._pos[1] + u._deltas[a][1]),
                        u._goal)
            u._observe()

    benchmark.pedantic(run, rounds=5, iterations=1, warmup_rounds=1)
    _rate(benchmark, 2000, "steps_per_s")


@pytest.mark.parametrize("frames", [1, 2, 4])
def test_bench_vesselnav_moving_traffic(benchmark, halifax, frames):
    """50 moving synthetic vessels (issue "traffic that moves": >= 10,000 random-action
    steps/s on one core), with 1, 2 and 4 stacked frames (what seeing motion costs)."""
    env = _vessel_env(halifax, False, traffic="synthetic", traffic_vessels=50, frames=frames)
    actions = np.random.default_rng(0).integers(0, 8, STEPS).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=5, iterations=1, warmup_rounds=1)
    _rate(benchmark, STEPS, "steps_per_s")
    benchmark.extra_info["plans_ended"] = env.plans_ended


@pytest.mark.parametrize("dynamics", ["kinematic", "nomoto", "nomoto-rudder"])
def test_bench_vesselnav_dynamics(benchmark, halifax, dynamics):
    """Random actions under each built-in dynamics (issue "dynamics as plugins": nomoto at
    most 20 % more per step than kinematic)."""
    env = _vessel_env(halifax, False, dynamics=dynamics)
    n = env.action_space.n
    actions = np.random.default_rng(0).integers(0, n, STEPS).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=3, iterations=1, warmup_rounds=1)
    _rate(benchmark, STEPS, "steps_per_s")


def test_bench_plan_generation(benchmark, halifax):
    env = _vessel_env(halifax, False)

    def run():
        for _ in range(200):
            env.reset(options={"new_plan": True})

    benchmark.pedantic(run, rounds=5, iterations=1, warmup_rounds=1)
    _rate(benchmark, 200, "plans_per_s")


def test_bench_batched_views(benchmark, halifax):
    vm = views.ViewMaker(halifax, size=51, pad=30)
    rng = np.random.default_rng(0)
    water = np.argwhere(~halifax.land)
    pick = water[rng.integers(0, len(water), N_VIEWS)]
    lon, lat = halifax.index_to_lonlat(pick[:, 0], pick[:, 1])
    rows, cols = vm.pixel(lon, lat)
    out = np.empty((N_VIEWS, 51, 51), np.uint8)
    benchmark(views.local_views, vm.raster, rows, cols, 51, windows=vm.windows, out=out)
    _rate(benchmark, N_VIEWS, "views_per_s")
    assert np.array_equal(out, vm.views(lon, lat))


def test_bench_gridworld(benchmark):
    env = GridWorldEnv(map="toy-horizontal")
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 4, STEPS).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=3, iterations=1, warmup_rounds=1)
    _rate(benchmark, STEPS, "steps_per_s")
