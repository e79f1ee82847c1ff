"""Agent benchmarks: action latency, DQN/DDPG updates per second (with the achieved FLOP rate
beside this machine's dense matmul rate), steps per second of a whole training loop, and
the memory of a full 100,000-transition replay buffer.

Run: ``.venv/bin/pytest tests/benchmarks/test_bench_agents.py --benchmark-only -s``
(``-s`` shows the printed figures). ``HARNESS_BENCH_THREADS`` (default 2) sets torch's
intra-op threads. On a machine shared with other jobs the numbers are noisy: compare runs
made back to back.
"""

from __future__ import annotations

import functools
import os
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from _bench import seconds, sized
from gymnasium import spaces

from harness.agents.nets import count_flops
from harness.agents.replay import DEFAULT_CAPACITY, ReplayBuffer
from harness.agents.spec import EnvSpec
from harness.agents.torch_settings import cpu_has_fast_bf16
from harness.augment import Transition
from harness.registry import get_registry

THREADS = int(os.environ.get("HARNESS_BENCH_THREADS", "2"))
OBS = spaces.Box(0, 255, (1, 51, 51), np.uint8)
DISCRETE = spaces.Discrete(8)
CONTINUOUS = spaces.Box(-1.0, 1.0, (2,), np.float32)
DIRS8 = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)], float)
PRECISIONS = ["fp32"] + (["bf16"] if cpu_has_fast_bf16() else [])


@pytest.fixture(autouse=True)
def _threads():
    n = torch.get_num_threads()
    torch.set_num_threads(THREADS)
    yield
    torch.set_num_threads(n)


@functools.cache
def matmul_gflops(dtype: str = "fp32", threads: int = THREADS) -> float:
    """Best-of-5 rate of a 1024^3 matmul on this machine (GFLOP/s)."""
    torch.set_num_threads(threads)
    dt = torch.float32 if dtype == "fp32" else torch.bfloat16
    a, b = torch.randn(1024, 1024, dtype=dt), torch.randn(1024, 1024, dtype=dt)
    for _ in range(3):
        a @ b
    best = 0.0
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(5):
            a @ b
        best = max(best, 5 * 2 * 1024**3 / (time.perf_counter() - t) / 1e9)
    return best


def make(name: str, **hp):
    space = DISCRETE if name == "dqn" else CONTINUOUS
    spec = EnvSpec("discrete", DIRS8) if name == "dqn" else EnvSpec("continuous")
    return get_registry().create("agent", name, observation_space=OBS, action_space=space,
                                 seed=0, env_spec=spec, **hp)


def fill(agent, n: int = 2000) -> None:
    rng = np.random.default_rng(0)
    obs = rng.integers(0, 256, (n + 1, 1, 51, 51), dtype=np.uint8)
    ts = []
    for i in range(n):
        a = (int(rng.integers(8)) if agent.action_type == "discrete"
             else rng.uniform(-1, 1, 2).astype(np.float32))
        ts.append(Transition(obs[i], a, float(rng.normal()), obs[i + 1], bool(rng.random() < 0.05)))
    agent.observe(ts)


def report(benchmark, label: str, flops_per_call: float | None = None, dtype: str = "fp32") -> None:
    mean = seconds(benchmark, "mean")
    if mean is None:  # untimed (make test)
        return
    rate = 1.0 / mean
    line = f"\n{label}: {rate:.1f} /s ({mean * 1e3:.2f} ms), {THREADS} thread(s)"
    if flops_per_call:
        achieved = flops_per_call / mean / 1e9
        peak = matmul_gflops(dtype)
        line += (f"; {flops_per_call / 1e9:.2f} GFLOP per call -> {achieved:.0f} GFLOP/s "
                 f"({dtype} 1024^3 matmul here: {peak:.0f} GFLOP/s)")
        benchmark.extra_info["gflops"] = achieved
        benchmark.extra_info["matmul_gflops"] = peak
    benchmark.extra_info["per_s"] = rate
    print(line)


def paper_forward_flops() -> int:
    from harness.agents.nets import QNetwork

    return count_flops(QNetwork((1, 51, 51), 8, "paper"), torch.zeros(1, 1, 51, 51, dtype=torch.uint8))


# -- action selection --------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["dqn", "ddpg", "greedy"])
def test_bench_act_latency(benchmark, name):
    agent = make(name)
    obs = np.random.default_rng(0).integers(0, 256, (1, 51, 51), dtype=np.uint8)
    benchmark(agent.act, obs, False)
    report(benchmark, f"{name} act (one 51x51 view)")


# -- updates ----------------------------------------------------------------------------------
@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("double", [False, True], ids=["dqn", "double"])
def test_bench_dqn_update(benchmark, precision, double):
    agent = make("dqn", precision=precision, double_dqn=double)
    fill(agent)
    for _ in range(5):
        agent.update()
    benchmark(agent.update)
    # target forward + online forward + backward (~2 forwards), batch 32 (+1 forward for double)
    flops = (5 if double else 4) * 32 * paper_forward_flops()
    report(benchmark, f"DQN update batch 32 [{precision}{', double' if double else ''}]", flops,
           precision)


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("name", ["ddpg", "td3"])
def test_bench_actor_critic_update(benchmark, name, precision):
    agent = make(name, precision=precision)
    fill(agent)
    for _ in range(5):
        agent.update()
    benchmark(agent.update)
    f = paper_forward_flops()
    # ddpg: target actor + target critic + critic fwd/bwd (3) + critic trunk + actor fwd/bwd (3)
    flops = 32 * f * (9 if name == "ddpg" else 11)
    report(benchmark, f"{name} update batch 32 [{precision}]", flops, precision)


def test_bench_residual_update_over_avoid(benchmark):
    """residual-td3 over ``avoid`` on the views of the traffic study (Halifax, 200
    rule-following vessels, two frames): avoid's action for a replayed view comes from a memo
    after its first use, so the update costs about what td3's does."""
    import gymnasium

    from harness.agents import make_agent

    env = gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02, action_type="continuous",
                         traffic="synthetic", traffic_vessels=sized(benchmark, 200, 20),
                         traffic_behaviour="colreg", frames=2)
    agent = make_agent("residual-td3", env, seed=0, prior="avoid")
    obs, _ = env.reset(seed=0)
    ts = []
    for _ in range(sized(benchmark, 2000, 64)):
        a = agent.act(obs, True)
        nxt, r, term, trunc, _ = env.step(a)
        ts.append(Transition(obs, a, float(r), nxt, bool(term)))
        obs = env.reset()[0] if term or trunc else nxt
    agent.observe(ts)
    for _ in range(5):
        agent.update()
    benchmark(agent.update)
    report(benchmark, "residual-td3 (prior avoid, 200 vessels, 2 frames) update batch 32")


# -- a whole training loop ------------------------------------------------------------------
@pytest.fixture(scope="module")
def halifax_env():
    import gymnasium

    import harness  # noqa: F401

    return gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02)


def test_bench_training_loop(benchmark, halifax_env):
    from harness.agents import make_agent
    from harness.training.loop import train

    agent = make_agent("dqn", halifax_env, seed=0)
    plans = sized(benchmark, 5, 1)
    train(agent, halifax_env, plans, seed=0)  # past learning_starts
    results = []

    def run():
        results.append(train(agent, halifax_env, plans, seed=len(results) + 1))

    benchmark.pedantic(run, rounds=3, iterations=1)
    steps = sum(r.steps for r in results)
    wall = sum(r.wall_s for r in results)
    upd = sum(r.update_s for r in results)
    benchmark.extra_info.update(steps_per_s=steps / wall, non_update_fraction=1 - upd / wall)
    print(f"\ntraining loop dqn halifax: {steps / wall:.1f} env steps/s, "
          f"{sum(r.updates for r in results) / wall:.1f} updates/s, outside updates "
          f"{100 * (1 - upd / wall):.1f} % (act {sum(r.act_s for r in results) / wall:.1%}, "
          f"env {sum(r.env_s for r in results) / wall:.1%}, "
          f"store {sum(r.augment_s for r in results) / wall:.1%}), {THREADS} thread(s)")


def test_bench_env_steps_without_updates(benchmark, halifax_env):
    """The loop with updates_per_step=0: the ceiling the environment and acting set."""
    from harness.agents import make_agent
    from harness.training.loop import train

    agent = make_agent("dqn", halifax_env, seed=0)
    results = []
    plans = sized(benchmark, 20, 2)
    benchmark.pedantic(lambda: results.append(train(agent, halifax_env, plans, seed=len(results),
                                                    updates_per_step=0)), rounds=3, iterations=1)
    steps = sum(r.steps for r in results)
    wall = sum(r.wall_s for r in results)
    print(f"\ntraining loop without updates: {steps / wall:.0f} env steps/s "
          f"(act {sum(r.act_s for r in results) / steps * 1e3:.2f} ms/step, "
          f"env {sum(r.env_s for r in results) / steps * 1e3:.3f} ms/step)")


# -- replay memory -------------------------------------------------------------------------
def _rss_bytes() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    return 0


def test_bench_replay_buffer_memory(benchmark):
    before = _rss_bytes()
    capacity = sized(benchmark, DEFAULT_CAPACITY, 2000)
    buf = ReplayBuffer(capacity, (1, 51, 51), seed=0)
    rng = np.random.default_rng(0)
    chunk = [Transition(rng.integers(0, 256, (1, 51, 51), dtype=np.uint8), int(rng.integers(8)),
                        0.0, rng.integers(0, 256, (1, 51, 51), dtype=np.uint8), False)
             for _ in range(1000)]
    for _ in range(capacity // len(chunk)):
        buf.extend(chunk)
    grown = _rss_bytes() - before
    assert len(buf) == capacity
    benchmark(buf.sample, 32)
    report(benchmark, "replay sample(32) from 100k")
    print(f"replay buffer of {capacity:,} 51x51 transitions: arrays {buf.nbytes / 1e6:.1f} MB, "
          f"resident growth when full {grown / 1e6:.1f} MB")
    benchmark.extra_info.update(nbytes=buf.nbytes, rss_growth=grown)
    assert buf.nbytes <= 550e6 * capacity / DEFAULT_CAPACITY
