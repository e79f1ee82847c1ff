"""Where the time of DQN training goes on the CPU (issue #19; docs/benchmarks.md,
"Vectorised acting" and "CPU update options").

* ``vectorised_loop[n_envs-ups]``: ``dqn`` with its defaults on Halifax (51 x 51 view, paper
  CNN), environment steps/s of ``harness.training.vec.train_vectorised`` for n_envs 1 and 8
  (1 is the one-env loop exactly) x updates per step 1, 0.25 and 0.1, after a 64-step warm-up
  past ``learning_starts`` and timed half-way through a run, where epsilon has decayed to its
  end value (early on most actions are random and need no forward pass, which would hide the
  cost measured); ``extra_info`` has the acting and environment ms per env step and the
  update share.
* ``greedy_forward[batch]``: the bare greedy forward pass ``agent.q(obs).argmax(1)`` at batch
  1, 8 and 64 on real Halifax views (inference mode): the network's own floor under the acting
  cost (``ms_per_sample``).
* ``dqn_update_option[option]``: one DQN update (batch 32, a replay of 512 real Halifax
  transitions) under the CPU options, each alone: fp32 (the default), bf16 autocast
  (``precision: bf16``, also where the CPU has no bf16 hardware and autocast emulates it:
  ``harness.agents.torch_settings.cpu_has_fast_bf16``),
  channels-last memory format (network and minibatch), ``torch.compile`` of both Q-networks
  (inductor; compiled before timing, ``compile_s``; untimed runs use the ``eager`` backend,
  which traces without compiling), batch 128 (``samples_per_s`` is the column to compare), and
  ``a+b`` combinations. Speed only: an option's effect on learning needs suite runs over seeds.

``HARNESS_BENCH_THREADS`` (default 2) sets torch's intra-op threads, as in
``test_bench_agents.py``. Run on a quiet machine:
``make bench BENCH_ARGS='tests/benchmarks/test_bench_training.py'``.
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
import torch
from _bench import record_rate, seconds, sized

THREADS = int(os.environ.get("HARNESS_BENCH_THREADS", "2"))
OPTIONS = ["fp32", "bf16", "channels_last", "compile", "batch128", "channels_last+compile",
           "bf16+channels_last", "bf16+channels_last+compile"]


@pytest.fixture(autouse=True)
def _threads():
    n = torch.get_num_threads()
    torch.set_num_threads(THREADS)
    yield
    torch.set_num_threads(n)


def _halifax():
    import gymnasium

    import harness  # noqa: F401  (registers the env ids)

    return gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02)


@pytest.fixture(scope="module", params=[1, 8], ids=lambda n: f"{n}envs")
def envs(request):
    out = [_halifax() for _ in range(request.param)]
    yield out
    for e in out:
        e.close()


@pytest.mark.parametrize("ups", [1.0, 0.25, 0.1])
def test_bench_vectorised_loop(benchmark, envs, ups):
    from harness.agents import make_agent
    from harness.training.vec import train_vectorised

    agent = make_agent("dqn", envs[0], seed=0)
    ups = sized(benchmark, ups, min(ups, 0.1))  # untimed: a few updates (episodes may run long)
    train_vectorised(agent, envs, plans=10**6, seed=0, updates_per_step=ups,
                     max_steps=sized(benchmark, 64, 40))
    steps = sized(benchmark, 400, 16)
    results = []

    def run() -> None:
        results.append(train_vectorised(agent, envs, plans=10**6, seed=1, updates_per_step=ups,
                                        max_steps=steps, plan_offset=10**6, total_plans=2 * 10**6))

    benchmark.pedantic(run, rounds=1, iterations=1)
    tr = results[-1]
    assert tr.steps >= steps
    wall = seconds(benchmark, "min")
    benchmark.extra_info.update(
        n_envs=len(envs), updates_per_step=ups, steps=tr.steps,
        act_ms_per_env_step=round(1000 * tr.act_s / tr.steps, 3),
        env_ms_per_step=round(1000 * tr.env_s / tr.steps, 3))
    if wall:
        benchmark.extra_info["update_share"] = round(tr.update_s / wall, 3)
    record_rate(benchmark, "env_steps_per_s", tr.steps, "min", digits=1)


@pytest.fixture(scope="module")
def halifax_dqn():
    from harness.agents import make_agent

    env = _halifax()
    agent = make_agent("dqn", env, seed=0)
    obs, _ = env.reset(seed=0)
    yield agent, np.asarray(obs)
    env.close()


@pytest.mark.parametrize("batch", [1, 8, 64])
def test_bench_greedy_forward(benchmark, halifax_dqn, batch):
    from harness.agents.torch_settings import to_device

    agent, obs = halifax_dqn
    x = to_device(np.repeat(obs[None], batch, axis=0), agent.device)

    def forward() -> np.ndarray:
        with torch.inference_mode():
            return agent.q(x).argmax(1).cpu().numpy()

    forward()  # warm-up
    assert benchmark(forward).shape == (batch,)
    median = seconds(benchmark, "median")
    if median:
        benchmark.extra_info.update(ms_per_sample=round(1000 * median / batch, 3),
                                    ms_per_call=round(1000 * median, 3))
    record_rate(benchmark, "samples_per_s", batch, "median")


@pytest.fixture(scope="module")
def halifax_env():
    env = _halifax()
    yield env
    env.close()


@pytest.mark.filterwarnings("ignore:precision 'bf16' on a CPU without")
@pytest.mark.parametrize("option", OPTIONS)
def test_bench_dqn_update_option(benchmark, halifax_env, option):
    from harness.agents import make_agent
    from harness.training.loop import train

    parts = set(option.split("+"))
    hp: dict = {"precision": "bf16"} if "bf16" in parts else {}
    if "batch128" in parts:
        hp["batch_size"] = 128
    agent = make_agent("dqn", halifax_env, seed=0, **hp)
    train(agent, halifax_env, plans=10**6, seed=0, updates_per_step=0.0,
          max_steps=max(agent.config.batch_size, sized(benchmark, 512, 64)))
    if "channels_last" in parts:
        for net in (agent.q, agent.q_target):
            net.to(memory_format=torch.channels_last)
    if "compile" in parts:
        backend = sized(benchmark, "inductor", "eager")
        t0 = time.perf_counter()
        agent.q = torch.compile(agent.q, backend=backend)
        agent.q_target = torch.compile(agent.q_target, backend=backend)
        for _ in range(3):  # the first calls compile
            agent.update()
        benchmark.extra_info["compile_s"] = round(time.perf_counter() - t0, 1)
    for _ in range(3):
        assert agent.update()
    benchmark(agent.update)
    batch = agent.config.batch_size
    benchmark.extra_info["batch"] = batch
    record_rate(benchmark, "updates_per_s", 1, "median", digits=1)
    record_rate(benchmark, "samples_per_s", batch, "median")
