"""Environment throughput (run with ``pytest tests/benchmarks/test_bench_env.py --benchmark-only``).

Targets (issue "Environments"): VesselNav-v0 with random discrete actions on Halifax, 30
obstacles, plans re-planned as they end, >= 20,000 steps/s on one core (unwrapped; the
Gymnasium-wrapped figure is reported beside it); with 50 moving vessels >= 10,000 steps/s
(issue "traffic that moves"), and rule-following vessels at most 2x the replayed step (issue
"Traffic that keeps the rules"); the batched local-view cutter >= 200,000 views/s. ``extra_info`` of each benchmark carries the rate computed from the fastest round.
"""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from _bench import record_rate, sized, timed

import harness  # noqa: F401  (registers the envs)
from harness.envs import views
from harness.envs.grid_world import GridWorldEnv
from harness.envs.nav.env import VesselNavEnv
from harness.envs.nav.settings import MAX_STEPS

STEPS = 20_000  # timed; 300 when the body runs as a test (_bench.sized)
N_VIEWS = 4096


@pytest.fixture(scope="module")
def halifax(halifax_map):
    return halifax_map


def _run(env, actions):
    step, reset = env.step, env.reset
    for a in actions:
        _, _, term, trunc, _ = step(a)
        if term or trunc:
            reset()


def _steps(benchmark) -> int:
    return sized(benchmark, STEPS, 300)


def _vessel_env(geomap, wrapped: bool, **kw):
    kw = {"map": geomap, "planner": "floyd", "simplifier": "rdp", "obstacles": 30, **kw}
    env = gymnasium.make("harness/VesselNav-v0", **kw) if wrapped else VesselNavEnv(**kw)
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("wrapped", [False, True], ids=["unwrapped", "gymnasium.make"])
def test_bench_vesselnav_random_discrete(benchmark, halifax, wrapped):
    env = _vessel_env(halifax, wrapped)
    n = _steps(benchmark)
    actions = np.random.default_rng(0).integers(0, 8, n).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=5, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "steps_per_s", n)
    u = env.unwrapped
    benchmark.extra_info["plans_ended"] = u.plans_ended


def test_bench_vesselnav_random_continuous(benchmark, halifax):
    env = _vessel_env(halifax, False, action_type="continuous")
    rng = np.random.default_rng(0)
    n = _steps(benchmark)
    actions = list(rng.uniform(-1, 1, (n, 2)).astype(np.float32))
    benchmark.pedantic(_run, args=(env, actions), rounds=3, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "steps_per_s", n)


def test_bench_vesselnav_steps_only(benchmark, halifax):
    """Steps inside one long-lived plan (no re-planning): the per-step cost alone."""
    env = _vessel_env(halifax, False, max_steps=MAX_STEPS, goal_box=1, reward_vanish=0.0)
    rng = np.random.default_rng(0)
    n = sized(benchmark, 2000, 100)

    def run():
        env.reset(options={"new_plan": True})
        u = env.unwrapped
        deltas = u.core.deltas
        for a in rng.integers(0, 8, n).tolist():
            # evaluate a move and observe, staying put: the per-step work without the plan
            u._evaluate(u._pos, (u._pos[0] + deltas[a][0], u._pos[1] + deltas[a][1]),
                        u._goal)
            u._observe()

    benchmark.pedantic(run, rounds=5, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "steps_per_s", n)


@pytest.mark.parametrize("frames", [1, 2, 4])
def test_bench_vesselnav_moving_traffic(benchmark, halifax, frames):
    """50 moving synthetic vessels (issue "traffic that moves": >= 10,000 random-action
    steps/s on one core), with 1, 2 and 4 stacked frames (what seeing motion costs)."""
    env = _vessel_env(halifax, False, traffic="synthetic", traffic_vessels=50, frames=frames)
    n = _steps(benchmark)
    actions = np.random.default_rng(0).integers(0, 8, n).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=5, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "steps_per_s", n)
    benchmark.extra_info["plans_ended"] = env.plans_ended


@pytest.mark.parametrize("behaviour", ["replay", "colreg"])
def test_bench_vesselnav_reactive_traffic(benchmark, halifax, behaviour):
    """50 synthetic vessels replayed or rule-following (issue "Traffic that keeps the rules":
    reactive traffic costs at most 2x the replayed step), random actions, ``frames=1``."""
    env = _vessel_env(halifax, False, traffic="synthetic", traffic_vessels=50,
                      traffic_behaviour=behaviour)
    n = _steps(benchmark)
    actions = np.random.default_rng(0).integers(0, 8, n).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=5, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "steps_per_s", n)
    benchmark.extra_info["plans_ended"] = env.plans_ended


def test_bench_reactive_traffic_against_replay(benchmark, halifax):
    """The 2x target as a ratio: the two envs step in alternating rounds, so that a drift of
    the machine between two benchmarks does not enter it; ``extra_info``: the fastest round
    of each and ``ratio`` (rule-following / replayed step time)."""
    import time

    envs = {b: _vessel_env(halifax, False, traffic="synthetic", traffic_vessels=50,
                           traffic_behaviour=b) for b in ("replay", "colreg")}
    n = sized(benchmark, 2_000, 50)
    actions = np.random.default_rng(0).integers(0, 8, n).tolist()
    best = dict.fromkeys(envs, float("inf"))

    def both():
        for b, env in envs.items():
            t = time.perf_counter()
            _run(env, actions)
            best[b] = min(best[b], time.perf_counter() - t)

    benchmark.pedantic(both, rounds=8, iterations=1, warmup_rounds=1)
    assert all(np.isfinite(v) for v in best.values())
    if timed(benchmark):
        benchmark.extra_info.update({f"{b}_steps_per_s": round(n / v) for b, v in best.items()})
        benchmark.extra_info["ratio"] = round(best["colreg"] / best["replay"], 2)


@pytest.mark.parametrize("dynamics", ["kinematic", "nomoto", "nomoto-rudder"])
def test_bench_vesselnav_dynamics(benchmark, halifax, dynamics):
    """Random actions under each built-in dynamics (issue "dynamics as plugins": nomoto at
    most 20 % more per step than kinematic)."""
    env = _vessel_env(halifax, False, dynamics=dynamics)
    n = _steps(benchmark)
    actions = np.random.default_rng(0).integers(0, env.action_space.n, n).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=3, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "steps_per_s", n)


def test_bench_plan_generation(benchmark, halifax):
    env = _vessel_env(halifax, False)

    n = sized(benchmark, 200, 5)

    def run():
        for _ in range(n):
            env.reset(options={"new_plan": True})

    benchmark.pedantic(run, rounds=5, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "plans_per_s", n)


def test_bench_batched_views(benchmark, halifax):
    vm = views.ViewMaker(halifax, size=51, pad=30)
    rng = np.random.default_rng(0)
    water = np.argwhere(~halifax.land)
    n = sized(benchmark, N_VIEWS, 64)
    pick = water[rng.integers(0, len(water), n)]
    lon, lat = halifax.index_to_lonlat(pick[:, 0], pick[:, 1])
    rows, cols = vm.pixel(lon, lat)
    out = np.empty((n, 51, 51), np.uint8)
    benchmark(views.local_views, vm.raster, rows, cols, 51, windows=vm.windows, out=out)
    record_rate(benchmark, "views_per_s", n)
    assert np.array_equal(out, vm.views(lon, lat))


def test_bench_gridworld(benchmark):
    env = GridWorldEnv(map="toy-horizontal")
    env.reset(seed=0)
    n = _steps(benchmark)
    actions = np.random.default_rng(0).integers(0, 4, n).tolist()
    benchmark.pedantic(_run, args=(env, actions), rounds=3, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "steps_per_s", n)
