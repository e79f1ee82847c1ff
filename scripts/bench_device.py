"""Updates per second and a whole training loop on whatever device is present (issue #19).

    .venv/bin/python scripts/bench_device.py                 # device: auto (CUDA if present)
    .venv/bin/python scripts/bench_device.py --device cpu --threads 2 --json out.json
    make bench-device

For ``dqn`` and ``ddpg`` with the paper CNN on the 51 x 51 Halifax view: gradient updates/s at
minibatch 32 and 256 (replay filled with real transitions first), then a training loop
(``harness.training.train``, the agent's defaults, one update per step) in environment
steps/s. Prints the device (GPU name or CPU model), torch version and threads, so that a figure
can always be traced to where it was measured. Nothing here is a test: run it on a quiet
machine (no suite or test run beside it).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path


def device_name(device) -> str:
    import torch

    if device.type == "cuda":
        return torch.cuda.get_device_name(device)
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip() + f" ({os.cpu_count()} logical cores)"
    except OSError:
        pass
    return platform.processor() or "cpu"


def _sync(device) -> None:
    import torch

    if device.type == "cuda":
        torch.cuda.synchronize(device)


def updates_per_s(agent, env, batch: int, seconds: float) -> float:
    """Fill the replay with real transitions, then time ``update()`` calls at ``batch``."""
    from harness.training.loop import train

    agent.config.batch_size = batch
    if len(agent.replay) < max(batch, 512):
        train(agent, env, plans=10**6, seed=0, updates_per_step=0.0, max_steps=max(batch, 512))
    for _ in range(3):
        agent.update()
    _sync(agent.device)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        agent.update()
        n += 1
    _sync(agent.device)
    return n / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--device", default="auto", help="auto (default), cpu, cuda or cuda:N")
    ap.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's)")
    ap.add_argument("--seconds", type=float, default=8.0, help="seconds per update measurement")
    ap.add_argument("--loop-steps", type=int, default=600, help="environment steps of the loop")
    ap.add_argument("--agents", nargs="+", default=["dqn", "ddpg"])
    ap.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args(argv)

    import gymnasium
    import torch

    import harness  # noqa: F401  (registers the env ids)
    from harness.agents import make_agent
    from harness.training.loop import train

    if args.threads:
        torch.set_num_threads(args.threads)
    rows = []
    for name in args.agents:
        action_type = "discrete" if name == "dqn" else "continuous"
        env = gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02, action_type=action_type)
        agent = make_agent(name, env, seed=0, device=args.device)
        row = {"agent": name, "device": str(agent.device), "device_name": device_name(agent.device)}
        for batch in (32, 256):
            row[f"updates_per_s_b{batch}"] = round(updates_per_s(agent, env, batch, args.seconds), 1)
        loop_agent = make_agent(name, env, seed=1, device=args.device)
        t0 = time.perf_counter()
        tr = train(loop_agent, env, plans=10**6, seed=1, updates_per_step=1.0,
                   max_steps=args.loop_steps)
        _sync(loop_agent.device)
        row["loop_env_steps_per_s"] = round(tr.steps / (time.perf_counter() - t0), 1)
        row["loop_update_share"] = round(tr.update_s / max(tr.wall_s, 1e-9), 3)
        rows.append(row)
        print(json.dumps(row), flush=True)
        env.close()
    meta = {"torch": torch.__version__, "threads": torch.get_num_threads(),
            "python": platform.python_version(),
            "load_before": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}
    print(json.dumps(meta))
    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
