"""Updates per second and a whole training loop on the device present (issue #19;
``make bench-device``).

For ``dqn`` and ``ddpg`` with the paper CNN on the 51 x 51 Halifax view: gradient updates/s
at minibatch 32 and 256 (the replay filled with real transitions first), then a training loop
(``harness.training.train``, the agent's defaults, one update per step) in environment
steps/s. ``HARNESS_BENCH_DEVICE`` picks the device (``auto``, the default: CUDA when torch
sees one; ``cpu``, ``cuda``, ``cuda:N``), ``HARNESS_BENCH_THREADS`` the torch threads (default:
torch's), ``HARNESS_BENCH_LOOP_STEPS`` the loop's environment steps (default 600). Each
benchmark's ``extra_info`` names the device (GPU name or CPU model), torch version and
threads, so that a figure can always be traced to where it was measured. Run it on a quiet
machine (no suite or test run beside it).
"""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

import pytest
import torch
from _bench import record_rate, sized

DEVICE = os.environ.get("HARNESS_BENCH_DEVICE", "auto")
THREADS = int(os.environ["HARNESS_BENCH_THREADS"]) if os.environ.get("HARNESS_BENCH_THREADS") else None
LOOP_STEPS = int(os.environ.get("HARNESS_BENCH_LOOP_STEPS", "600"))
AGENTS = ["dqn", "ddpg"]


@pytest.fixture(autouse=True)
def _threads():
    n = torch.get_num_threads()
    if THREADS:
        torch.set_num_threads(THREADS)
    yield
    torch.set_num_threads(n)


def device_name(device: torch.device) -> str:
    """The GPU's name, else the CPU model and its logical cores."""
    if device.type == "cuda":
        return torch.cuda.get_device_name(device)
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip() + f" ({os.cpu_count()} logical cores)"
    except OSError:
        pass
    return platform.processor() or "cpu"


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def _env(name: str):
    import gymnasium

    import harness  # noqa: F401  (registers the env ids)

    action_type = "discrete" if name == "dqn" else "continuous"
    return gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02, action_type=action_type)


def _where(benchmark: Any, agent: Any) -> None:
    benchmark.extra_info.update(device=str(agent.device), device_name=device_name(agent.device),
                                torch=torch.__version__, threads=torch.get_num_threads())


@pytest.mark.parametrize("batch", [32, 256])
@pytest.mark.parametrize("name", AGENTS)
def test_bench_device_updates(benchmark, name, batch):
    """``update()`` calls per second at minibatch ``batch`` (ddpg's nav row makes two gradient
    steps per call: ``update_ratio=2``)."""
    from harness.agents import make_agent
    from harness.training.loop import train

    env = _env(name)
    agent = make_agent(name, env, seed=0, device=DEVICE)
    agent.config.batch_size = batch = sized(benchmark, batch, min(batch, 32))
    fill = max(batch, sized(benchmark, 512, 64))
    train(agent, env, plans=10**6, seed=0, updates_per_step=0.0, max_steps=fill)
    for _ in range(3):
        assert agent.update(), f"{name}: no update after {len(agent.replay)} transitions"
    _sync(agent.device)

    def update() -> None:
        agent.update()
        _sync(agent.device)

    benchmark(update)
    env.close()
    _where(benchmark, agent)
    benchmark.extra_info["batch"] = batch
    record_rate(benchmark, "updates_per_s", 1, "median", digits=1)


@pytest.mark.parametrize("name", AGENTS)
def test_bench_device_training_loop(benchmark, name):
    """A training loop of ``HARNESS_BENCH_LOOP_STEPS`` environment steps at one update per step."""
    from harness.agents import make_agent
    from harness.training.loop import train

    env = _env(name)
    agent = make_agent(name, env, seed=1, device=DEVICE)
    steps = sized(benchmark, LOOP_STEPS, 40)
    ups = sized(benchmark, 1.0, 0.1)  # untimed: a few updates, since the last episode may run long
    results = []

    def loop() -> None:
        results.append(train(agent, env, plans=10**6, seed=1, updates_per_step=ups, max_steps=steps))
        _sync(agent.device)

    benchmark.pedantic(loop, rounds=1, iterations=1)
    env.close()
    tr = results[-1]
    assert tr.steps >= steps and tr.updates > 0
    _where(benchmark, agent)
    benchmark.extra_info.update(steps=tr.steps, update_share=round(tr.update_s / max(tr.wall_s, 1e-9), 3))
    record_rate(benchmark, "env_steps_per_s", tr.steps, "min", digits=1)
