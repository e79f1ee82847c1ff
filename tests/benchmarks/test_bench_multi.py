"""MultiVesselNav-v0 throughput (``pytest tests/benchmarks/test_bench_multi.py --benchmark-only``).

Target (issue "AIS traffic and the PettingZoo variant"): >= 50,000 agent-steps per second
with 50 vessels on Halifax, every view of a step from one batched cut. ``extra_info`` of
each benchmark carries the rates of its fastest round:

* ``agent_steps_per_s``: steps of controlled (learning) vessels, i.e. observations made;
* ``vessel_steps_per_s``: steps of every vessel, scripted AIS traffic included (every vessel
  is an agent of the environment; the scripted ones cost a track look-up and their pixels in
  the shared raster).

The *steady* benchmarks keep all 50 vessels sailing (a tiny ``velocity`` so that random
moves end no plan): the cost of ``step()`` itself. The *full loop* benchmarks use normal
speed and random actions: most plans end after a few steps and every episode needs new
plans (planner query + simplification per ego), which then dominates, as in
``test_bench_env.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from _bench import record_rate, sized

from harness.envs.multi.env import MultiVesselNavEnv
from harness.envs.nav.settings import MAX_STEPS

STEPS = 500  # timed; 20 when the body runs as a test


@pytest.fixture(scope="module")
def halifax(halifax_map):
    return halifax_map


def _loop(env: MultiVesselNavEnv, steps: int, seed: int = 0) -> dict[str, int]:
    rng = np.random.default_rng(seed)
    actions = rng.integers(0, 8, (steps, len(env.possible_agents))).tolist()
    idx = env.agent_name_mapping
    n_agent = n_vessel = 0
    step, reset = env.step, env.reset
    for row in actions:
        if not env.agents:
            reset()
        acts = {a: row[idx[a]] for a in env.agents}
        n_agent += len(acts)
        step(acts)
        n_vessel += len(env._records[-1][0])
    return {"agent_steps": n_agent, "vessel_steps": n_vessel}


def _bench(benchmark, env: MultiVesselNavEnv, steps: int = STEPS) -> None:
    counts: dict[str, int] = {}
    steps = sized(benchmark, steps, 20)

    def run():
        env.reset(seed=0)
        counts.update(_loop(env, steps))

    benchmark.pedantic(run, rounds=5, iterations=1, warmup_rounds=1)
    record_rate(benchmark, "agent_steps_per_s", counts["agent_steps"])
    record_rate(benchmark, "vessel_steps_per_s", counts["vessel_steps"])
    benchmark.extra_info["agents_per_step"] = round(counts["agent_steps"] / steps, 1)
    benchmark.extra_info["vessels_per_step"] = round(counts["vessel_steps"] / steps, 1)


def test_bench_steady_50_agents(benchmark, halifax):
    """50 learning vessels, no traffic: 50 views, 50 x 50 vessel pairs per step."""
    env = MultiVesselNavEnv(map=halifax, ego=50, traffic="none", velocity=1e-5,
                            max_steps=MAX_STEPS)
    _bench(benchmark, env)


def test_bench_steady_10_agents_40_traffic(benchmark, halifax):
    """10 learning vessels among 40 synthetic AIS vessels (50 vessels)."""
    env = MultiVesselNavEnv(map=halifax, ego=10, traffic="synthetic", traffic_vessels=40,
                            traffic_duration=6 * 3600.0, velocity=1e-5, max_steps=MAX_STEPS)
    _bench(benchmark, env)


def test_bench_steady_50_traffic_agents(benchmark, halifax):
    """50 synthetic AIS vessels, all of them learning agents (``traffic_agents=True``)."""
    env = MultiVesselNavEnv(map=halifax, ego=0, traffic="synthetic", traffic_vessels=50,
                            traffic_duration=6 * 3600.0, traffic_agents=True, velocity=1e-5,
                            max_steps=MAX_STEPS)
    _bench(benchmark, env)


def test_bench_full_loop_50_agents(benchmark, halifax):
    """50 learning vessels, random actions at normal speed, new plans at every episode."""
    env = MultiVesselNavEnv(map=halifax, ego=50, traffic="none")
    _bench(benchmark, env)


def test_bench_full_loop_4_agents_46_traffic(benchmark, halifax):
    """The suite setting: 4 learning vessels among 46 synthetic AIS vessels, random actions."""
    env = MultiVesselNavEnv(map=halifax, ego=4, traffic="synthetic", traffic_vessels=46,
                            traffic_duration=6 * 3600.0)
    _bench(benchmark, env, steps=2000)


# -- the MARL library wrappers (harness.integrations.marl; docs/multi-vessel.md) -----------------
#: the setting of docs/multi-vessel.md's throughput figures: 4 egos among 20 synthetic vessels
WRAPPED = {"map": "halifax", "ego": 4, "max_cycles": 100, "traffic": "synthetic",
           "traffic_vessels": 20}
WRAPPED_STEPS = 600  # timed; 10 when the body runs as a test


def test_bench_wrapped_parallel_env(benchmark):
    """The PettingZoo parallel env of the wrapper benchmarks below, bare (random actions)."""
    from harness.envs import multi_vessel_v0

    env = multi_vessel_v0.parallel_env(**WRAPPED)
    steps = sized(benchmark, WRAPPED_STEPS, 10)
    counts: dict[str, int] = {}

    def run():
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        n = 0
        for _ in range(steps):
            if not env.agents:
                env.reset()
            n += len(env.agents)
            env.step({a: int(rng.integers(8)) for a in env.agents})
        counts["agent_steps"] = n

    benchmark.pedantic(run, rounds=3, iterations=1)
    record_rate(benchmark, "agent_steps_per_s", counts["agent_steps"])


@pytest.mark.filterwarnings("ignore:PettingZoo in TorchRL is tested")
def test_bench_torchrl_wrapper(benchmark):
    """The same env under TorchRL's PettingZooWrapper (``torchrl_env``), a rollout of random
    actions: TorchRL's per-step tensordict work on top of the env."""
    pytest.importorskip("torchrl", reason="needs the [marl] extra")
    from harness.integrations.marl import torchrl_env

    env = torchrl_env(**WRAPPED)
    steps = sized(benchmark, WRAPPED_STEPS, 10)
    counts: dict[str, int] = {}

    def run():
        td = env.rollout(steps, break_when_any_done=False)
        counts["agent_steps"] = (int(td.get(("ego", "mask")).sum()) if ("ego", "mask") in td.keys(True)
                                 else steps * WRAPPED["ego"])

    benchmark.pedantic(run, rounds=3, iterations=1)
    assert counts["agent_steps"] > 0
    record_rate(benchmark, "agent_steps_per_s", counts["agent_steps"])


def test_bench_sb3_vec_env(benchmark):
    """The same env as SB3's ``VecEnv`` (``sb3_vec_env``, one policy for every ego): slot-steps
    per second, padded slots of finished egos included."""
    pytest.importorskip("stable_baselines3", reason="needs the [marl] extra")
    from harness.integrations.marl import sb3_vec_env

    venv = sb3_vec_env(1, seed=0, **WRAPPED)
    venv.reset()
    rng = np.random.default_rng(0)
    steps = sized(benchmark, WRAPPED_STEPS, 10)

    def run():
        for _ in range(steps):
            venv.step(rng.integers(8, size=venv.num_envs))

    benchmark.pedantic(run, rounds=3, iterations=1)
    benchmark.extra_info["slots"] = venv.num_envs
    record_rate(benchmark, "slot_steps_per_s", steps * venv.num_envs)
