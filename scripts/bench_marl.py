"""Agent-steps per second of MultiVesselNav-v0 on its own, under TorchRL's PettingZooWrapper and
as the SB3 VecEnv of harness.integrations.marl (random actions; docs/multi-vessel.md).

    .venv/bin/python scripts/bench_marl.py [--steps 600] [--ego 4]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=600)
    p.add_argument("--ego", type=int, default=4)
    args = p.parse_args()
    warnings.filterwarnings("ignore")
    kw = {"map": "halifax", "ego": args.ego, "max_cycles": 100, "traffic": "synthetic",
          "traffic_vessels": 20}
    from harness.envs import multi_vessel_v0

    env = multi_vessel_v0.parallel_env(**kw)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    n = 0
    t0 = time.perf_counter()
    for _ in range(args.steps):
        if not env.agents:
            env.reset()
        n += len(env.agents)
        env.step({a: int(rng.integers(8)) for a in env.agents})
    print(f"PettingZoo parallel env: {n / (time.perf_counter() - t0):,.0f} agent-steps/s")
    try:
        from harness.integrations.marl import torchrl_env

        tenv = torchrl_env(**kw)
        t0 = time.perf_counter()
        td = tenv.rollout(args.steps, break_when_any_done=False)
        agents = int(td.get(("ego", "mask")).sum()) if ("ego", "mask") in td.keys(True) else args.steps * args.ego
        print(f"TorchRL PettingZooWrapper: {agents / (time.perf_counter() - t0):,.0f} agent-steps/s")
    except Exception as exc:  # optional extra missing
        print(f"TorchRL: not measured ({exc})")
    try:
        from harness.integrations.marl import sb3_vec_env

        venv = sb3_vec_env(1, seed=0, **kw)
        venv.reset()
        t0 = time.perf_counter()
        for _ in range(args.steps):
            venv.step(rng.integers(8, size=venv.num_envs))
        print(f"SB3 VecEnv (harness.integrations.marl): {args.steps * venv.num_envs / (time.perf_counter() - t0):,.0f} "
              "slot-steps/s (padded slots included)")
    except Exception as exc:
        print(f"SB3: not measured ({exc})")


if __name__ == "__main__":
    main()
