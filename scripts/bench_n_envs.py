"""Environment steps/s of the training loop for n_envs x updates per step (issue #19).

    .venv/bin/python scripts/bench_n_envs.py --threads 2 [--json out.json]

``dqn`` with its defaults on Halifax (51 x 51 view, paper CNN): for each n_envs in {1, 8} and
updates per step in {1, 0.25, 0.1}, a warm-up past ``learning_starts``, then ``--steps``
environment steps timed through ``harness.training.vec.train_vectorised`` (n_envs 1 is the
one-env loop exactly), half-way through a run, where epsilon has decayed to its end value.
Prints steps/s and the acting cost per environment step, so that one sees where the update
dominates and where acting does; then the bare forward pass at batch 1, 8 and 64 (ms per
sample), the network's own floor under the acting cost (``--forward`` with no sizes skips it).
Run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path


def forward_floor(batches: list[int], seconds: float = 3.0) -> list[dict]:
    """ms per sample of ``agent.q(obs).argmax(1)`` alone at each batch size (inference mode, a
    fixed batch of real Halifax observations): what acting costs without the loop around it."""
    import gymnasium
    import numpy as np
    import torch

    from harness.agents import make_agent
    from harness.agents.torch_settings import to_device

    env = gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02)
    agent = make_agent("dqn", env, seed=0)
    obs, _ = env.reset(seed=0)
    out = []
    for b in batches:
        x = to_device(np.repeat(np.asarray(obs)[None], b, axis=0), agent.device)
        with torch.inference_mode():
            agent.q(x).argmax(1)  # warm-up
            n, t0 = 0, time.perf_counter()
            while time.perf_counter() - t0 < seconds:
                agent.q(x).argmax(1).cpu().numpy()
                n += 1
            wall = time.perf_counter() - t0
        row = {"forward_batch": b, "ms_per_sample": round(1000 * wall / (n * b), 3),
               "ms_per_call": round(1000 * wall / n, 3)}
        out.append(row)
        print(json.dumps(row), flush=True)
    env.close()
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--n-envs", type=int, nargs="+", default=[1, 8])
    ap.add_argument("--ups", type=float, nargs="+", default=[1.0, 0.25, 0.1])
    ap.add_argument("--forward", type=int, nargs="*", default=[1, 8, 64],
                    help="also time the bare greedy forward pass at these batch sizes (ms per "
                         "sample): the network's own floor under the acting cost")
    ap.add_argument("--json")
    args = ap.parse_args(argv)

    import gymnasium
    import torch

    import harness  # noqa: F401
    from harness.agents import make_agent
    from harness.training.vec import train_vectorised

    if args.threads:
        torch.set_num_threads(args.threads)
    rows = []
    for n in args.n_envs:
        envs = [gymnasium.make("harness/VesselNav-v0", map="halifax", d_max=0.02) for _ in range(n)]
        for ups in args.ups:
            agent = make_agent("dqn", envs[0], seed=0)
            train_vectorised(agent, envs, plans=10**6, seed=0, updates_per_step=ups, max_steps=64)
            t0 = time.perf_counter()
            # timed past the epsilon decay (progress 0.5: epsilon at eps_end), where nearly
            # every action comes from the network: early on most actions are random and
            # need no forward pass at all, which would hide the cost being measured
            tr = train_vectorised(agent, envs, plans=10**6, seed=1, updates_per_step=ups,
                                  max_steps=args.steps, plan_offset=10**6, total_plans=2 * 10**6)
            wall = time.perf_counter() - t0
            row = {"n_envs": n, "updates_per_step": ups, "env_steps_per_s": round(tr.steps / wall, 1),
                   "act_ms_per_env_step": round(1000 * tr.act_s / tr.steps, 3),
                   "env_ms_per_step": round(1000 * tr.env_s / tr.steps, 3),
                   "update_share": round(tr.update_s / wall, 3), "steps": tr.steps}
            rows.append(row)
            print(json.dumps(row), flush=True)
        for e in envs:
            e.close()
    if args.forward:
        rows += forward_floor(args.forward)
    meta = {"torch": torch.__version__, "threads": torch.get_num_threads(),
            "load": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}
    print(json.dumps(meta))
    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
