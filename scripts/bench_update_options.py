"""DQN update speed under the CPU options of issue #19, on the paper CNN (Halifax view).

    .venv/bin/python scripts/bench_update_options.py --threads 2 [--json out.json]

Options, each alone: fp32 (the default), bf16 autocast (``precision: bf16``), channels-last
memory format (network and minibatch), ``torch.compile`` of the Q-network (inductor; the
first calls compile and are not timed), and larger batches less often (batch 128 at a
quarter of the updates: the samples/s column is what to compare); ``a+b`` combines options
(e.g. ``bf16+channels_last+compile``). Prints updates/s and
samples/s per option. Speed only: an option's effect on learning needs suite runs over seeds.
Run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

OPTIONS = ("fp32", "bf16", "channels_last", "compile", "batch128")


def _time_updates(agent, seconds: float) -> float:
    for _ in range(3):
        agent.update()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        agent.update()
        n += 1
    return n / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--options", nargs="+",
                    default=["fp32", "bf16", "channels_last", "compile", "batch128"])
    ap.add_argument("--json")
    args = ap.parse_args(argv)

    import gymnasium
    import torch

    import harness  # noqa: F401
    from harness.agents import make_agent
    from harness.training.loop import train

    if args.threads:
        torch.set_num_threads(args.threads)
    env = gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02)
    rows = []
    for option in args.options:
        parts = set(option.split("+"))
        unknown = parts - set(OPTIONS)
        if unknown:
            ap.error(f"unknown option(s) {', '.join(sorted(unknown))}; choose from {', '.join(OPTIONS)}")
        hp = {"precision": "bf16"} if "bf16" in parts else {}
        if "batch128" in parts:
            hp["batch_size"] = 128
        agent = make_agent("dqn", env, seed=0, **hp)
        train(agent, env, plans=10**6, seed=0, updates_per_step=0.0, max_steps=512)
        if "channels_last" in parts:
            for net in (agent.q, agent.q_target):
                net.to(memory_format=torch.channels_last)
        if "compile" in parts:
            t0 = time.perf_counter()
            agent.q = torch.compile(agent.q)
            agent.q_target = torch.compile(agent.q_target)
            for _ in range(3):
                agent.update()
            print(json.dumps({"option": option, "compile_s": round(time.perf_counter() - t0, 1)}),
                  flush=True)
        ups = _time_updates(agent, args.seconds)
        batch = agent.config.batch_size
        row = {"option": option, "batch": batch, "updates_per_s": round(ups, 1),
               "samples_per_s": round(ups * batch, 0)}
        rows.append(row)
        print(json.dumps(row), flush=True)
    meta = {"torch": torch.__version__, "threads": torch.get_num_threads(),
            "load": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}
    print(json.dumps(meta))
    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
