"""Stable-Baselines3 side by side with the built-in agents, same machine, same budget
(``make compare-sb3``; needs the ``[sb3]`` extra).

For each task, every implementation trains for the same number of environment steps on
the same plan stream (the training env is reset with each of ``--seeds``; the built-in
loop ends with the episode that reaches ``--steps``, and SB3 then gets the steps
its built-in partner took, rounded up to whole ``train_freq`` chunks where the built-in
makes less than one update per step), is timed, and is then evaluated greedily with
:func:`harness.training.evaluate` on the same evaluation plans (``--eval-seed``); SB3
models are evaluated through :class:`harness.integrations.sb3.SB3Agent`.

    tasks                  SB3      built-in
    vesselnav-discrete     dqn      dqn              harness/VesselNav-v0, Halifax, 30 obstacles
    vesselnav-continuous   td3      td3, ddpg        harness/VesselNav-v0, continuous actions
    gridworld              dqn      dqn              harness/GridWorld-v0 (toy-horizontal)

SB3 gets the hyper-parameters the built-in agent gets on the task's env (its ``default``
preset's row for the map family, and any ``--hp`` overrides: harness.integrations.sb3.builtin_config)
and the built-in networks (``--sb3-net nature`` keeps SB3's NatureCNN); what SB3 cannot
match is listed in ``comparison.md``. The built-in agents run with their defaults, their
exploration schedule following steps as SB3's does (``StepScheduled``). ``greedy`` and
``random`` are evaluated on the same plans for reference.

Writes ``runs.csv`` (one row per run), ``ratios.csv`` (built-in / SB3 per pair),
``comparison.md`` (the tables and the set-up) and ``environment.json`` under ``--out``.

    make compare-sb3                              # the default budget, 5 seeds
    .venv/bin/python -m harness.runner.sb3_compare --seeds 0 1 2 3 4   # the issue #12 comparison
    .venv/bin/python -m harness.runner.sb3_compare --steps 20000 --grid-steps 20000 --seeds 0 1 2

SB3 trains with its own ``learn()`` loop (as a user gets it), so this is not a suite: a suite
trains every agent through the harness loop and budgets plans, not environment steps.
"""

from __future__ import annotations

import argparse
import csv
import gc
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import torch

from harness.agents import make_agent
from harness.agents.torch_settings import configure_torch
from harness.envs import register_envs
from harness.runner.stats import bootstrap_iqm_ci
from harness.training.loop import evaluate, train

PROG = "python -m harness.runner.sb3_compare"


def _sb3() -> Any:
    """:mod:`harness.integrations.sb3`, or exit with one line when SB3 is not installed."""
    try:
        from harness.integrations import sb3
    except ImportError:  # pragma: no cover - exercised by hand
        sys.exit("sb3_compare: stable-baselines3 is not installed; "
                 "run `.venv/bin/pip install -c constraints.txt -e '.[sb3]'` (or `make compare-sb3`)")
    return sb3


@dataclass(frozen=True)
class Task:
    name: str
    env_id: str
    env_kwargs: dict[str, Any]
    pairs: tuple[tuple[str, str], ...]  # (sb3 algo, built-in agent)
    grid: bool = False


TASKS: dict[str, Task] = {
    "vesselnav-discrete": Task("vesselnav-discrete", "harness/VesselNav-v0",
                               {"map": "halifax", "action_type": "discrete", "obstacles": 30},
                               (("dqn", "dqn"),)),
    "vesselnav-continuous": Task("vesselnav-continuous", "harness/VesselNav-v0",
                                 {"map": "halifax", "action_type": "continuous", "obstacles": 30},
                                 (("td3", "td3"), ("td3", "ddpg"))),
    "gridworld": Task("gridworld", "harness/GridWorld-v0", {"map": "toy-horizontal"},
                      (("dqn", "dqn"),), grid=True),
}

FIELDS = ["task", "env_id", "impl", "algo", "seed", "net", "steps", "train_wall_s",
          "steps_per_s", "updates", "updates_per_s", "eval_plans", "eval_seed", "ratd",
          "eval_steps", "eval_wall_s", "eval_steps_per_s", "threads", "load_before",
          "load_after"]


def loadavg() -> float:
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:
        return float("nan")


def make_env(task: Task):
    register_envs()
    return gymnasium.make(task.env_id, **task.env_kwargs)


def run_sb3(task: Task, algo: str, steps: int, seed: int, net: str,
            hyperparams: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
    hsb3 = _sb3()
    env = make_env(task)
    model = (hsb3.sb3_dqn if algo == "dqn" else hsb3.sb3_td3)(env, seed=seed, net=net,
                                                              hyperparams=hyperparams)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - t0
    return hsb3.SB3Agent(model), {"steps": int(model.num_timesteps), "train_wall_s": wall,
                                  "updates": int(getattr(model, "_n_updates", 0))}


def run_builtin(task: Task, algo: str, steps: int, seed: int,
                hyperparams: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
    env = make_env(task)
    agent = make_agent(algo, env, seed=seed, **(hyperparams or {}))
    wrapped = _sb3().StepScheduled(agent, steps)
    t0 = time.perf_counter()
    res = train(wrapped, env, plans=10**9, seed=seed, max_steps=steps)
    wall = time.perf_counter() - t0
    return agent, {"steps": res.steps, "train_wall_s": wall, "updates": res.updates}


def run_reference(task: Task, name: str, seed: int):
    return make_agent(name, make_env(task), seed=seed)


def do_eval(task: Task, agent: Any, plans: int, eval_seed: int) -> dict[str, Any]:
    res = evaluate(agent, make_env(task), plans, seed=eval_seed)
    return {"eval_plans": res.plans, "eval_seed": eval_seed, "ratd": res.ratd,
            "eval_steps": res.steps, "eval_wall_s": res.wall_s,
            "eval_steps_per_s": res.steps / res.wall_s if res.wall_s > 0 else float("nan")}


def runs_for(task: Task, agents: Sequence[str] | None = None) -> list[tuple[str, str]]:
    """Built-in agents first, then SB3 (trained for the steps its first partner used);
    ``agents`` keeps only those built-in agents and their SB3 partners."""
    pairs = [(s, b) for s, b in task.pairs if not agents or b in agents]
    builtins = [("harness", b) for _, b in pairs]
    sb3s = [("sb3", s) for s, _ in pairs]
    return list(dict.fromkeys(builtins + sb3s))


def fmt(v: Any, nd: int = 1) -> str:
    if isinstance(v, float):
        return "nan" if v != v else f"{v:,.{nd}f}"
    return str(v)


def mean(rows: Sequence[dict[str, Any]], key: str) -> float:
    vals = [float(r[key]) for r in rows if r.get(key) not in (None, "")]
    return statistics.fmean(vals) if vals else float("nan")


def summarise(rows: list[dict[str, Any]], tasks: Sequence[Task]) -> list[dict[str, Any]]:
    ratios = []
    for task in tasks:
        for sb3_algo, builtin in task.pairs:
            s = [r for r in rows if r["task"] == task.name and r["impl"] == "sb3" and r["algo"] == sb3_algo]
            h = [r for r in rows if r["task"] == task.name and r["impl"] == "harness" and r["algo"] == builtin]
            if not s or not h:
                continue
            sps_s, sps_h = mean(s, "steps_per_s"), mean(h, "steps_per_s")
            iqm_s = bootstrap_iqm_ci([float(r["ratd"]) for r in s])
            iqm_h = bootstrap_iqm_ci([float(r["ratd"]) for r in h])
            ratios.append({
                "task": task.name, "sb3": sb3_algo, "harness": builtin, "seeds": len(h),
                "steps": round(mean(h, "steps")),
                "sb3_steps_per_s": sps_s, "harness_steps_per_s": sps_h,
                "speed_ratio": sps_h / sps_s if sps_s > 0 else float("nan"),
                "sb3_ratd": mean(s, "ratd"), "harness_ratd": mean(h, "ratd"),
                "ratd_diff": mean(h, "ratd") - mean(s, "ratd"),
                "sb3_iqm": iqm_s[0], "sb3_iqm_low": iqm_s[1], "sb3_iqm_high": iqm_s[2],
                "harness_iqm": iqm_h[0], "harness_iqm_low": iqm_h[1], "harness_iqm_high": iqm_h[2],
                "sb3_eval_steps_per_s": mean(s, "eval_steps_per_s"),
                "harness_eval_steps_per_s": mean(h, "eval_steps_per_s"),
            })
    return ratios


def interval(q: dict[str, Any], impl: str) -> str:
    return (f"{fmt(q[impl + '_iqm'])} [{fmt(q[impl + '_iqm_low'])}, "
            f"{fmt(q[impl + '_iqm_high'])}]")


def markdown(rows: list[dict[str, Any]], ratios: list[dict[str, Any]], meta: dict[str, Any]) -> str:
    lines = [f"Command: `{meta['command']}`  ",
             f"Machine: {meta['cpu']}, {meta['cores']} cores, torch threads {meta['threads']}"
             f"{', flush-denormal on' if meta['flush_denormal'] else ''}"
             f"{''.join(f', built-in {a} with {d}' for a, d in meta['builtin_hyperparameters'].items())}; "
             f"load average {meta['load_before']} before, {meta['load_after']} after "
             f"(shared machine: other jobs ran at the same time).  ",
             f"Versions: stable-baselines3 {meta['sb3']}, torch {meta['torch']}, gymnasium "
             f"{meta['gymnasium']}, Python {meta['python']}. SB3 network: {meta['sb3_net']}. "
             f"Wall time {meta['wall_s']:.0f} s.", "",
             "RATD: interquartile mean over the seeds with its 95 % bootstrap interval "
             "(harness.runner.stats.bootstrap_iqm_ci); the per-seed figures are below.", "",
             "| task | built-in | SB3 | seeds | env steps | steps/s built-in | steps/s SB3 | speed ratio | "
             "RATD IQM built-in | RATD IQM SB3 | eval plans |",
             "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    plans = {r["task"]: r["eval_plans"] for r in rows}
    for q in ratios:
        lines.append(f"| {q['task']} | {q['harness']} | {q['sb3']} | {q['seeds']} | {q['steps']:,} | "
                     f"{fmt(q['harness_steps_per_s'])} | {fmt(q['sb3_steps_per_s'])} | "
                     f"{q['speed_ratio']:.2f}x | {interval(q, 'harness')} | {interval(q, 'sb3')} | "
                     f"{plans.get(q['task'], '')} |")
    lines += ["", "What SB3 cannot match of the built-in settings:", ""]
    lines += [f"* {k}: {d}" for k, ds in meta["differences"].items() for d in ds]
    lines += ["", "Every run (evaluation: greedy actions on the plans of the evaluation seed):", "",
              "| task | impl | agent | seed | steps | train s | steps/s | updates | RATD | eval steps/s |",
              "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in rows:
        lines.append(f"| {r['task']} | {r['impl']} | {r['algo']} | {r['seed']} | {r['steps']} | "
                     f"{fmt(r['train_wall_s'])} | {fmt(r['steps_per_s'])} | {r['updates']} | "
                     f"{fmt(r['ratd'])} | {fmt(r['eval_steps_per_s'], 0)} |")
    return "\n".join(lines) + "\n"


def write_csv(path: Path, rows: list[dict[str, Any]], fields: Sequence[str]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(fields))
        w.writeheader()
        for r in rows:
            w.writerow({k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()
                        if k in fields})


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=f"example: {PROG} --tasks gridworld --seeds 0 1 2 "
                                       "--out results/sb3-comparison")
    p.add_argument("--steps", type=int, default=1500,
                   help="environment steps of training per VesselNav run (default 1500)")
    p.add_argument("--grid-steps", type=int, default=5000,
                   help="environment steps of training per GridWorld run (default 5000)")
    p.add_argument("--eval-plans", type=int, default=50, help="VesselNav evaluation plans")
    p.add_argument("--grid-eval-plans", type=int, default=200, help="GridWorld evaluation plans")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4],
                   help="training seeds (default 0-4: one seed is never a result)")
    p.add_argument("--eval-seed", type=int, default=10_000, help="seed of the evaluation plans")
    p.add_argument("--tasks", nargs="+", choices=sorted(TASKS), default=list(TASKS))
    p.add_argument("--agents", nargs="+", choices=["dqn", "ddpg", "td3"], default=None,
                   help="only these built-in agents and their SB3 partners (default: all)")
    p.add_argument("--sb3-net", choices=["harness", "nature"], default="harness",
                   help="SB3 features extractor: the built-in conv trunk (default) or NatureCNN")
    p.add_argument("--threads", type=int, default=None,
                   help="torch intra-op threads (default: torch's, one per core)")
    p.add_argument("--hp", action="append", default=[], metavar="AGENT.NAME=VALUE",
                   help="a hyper-parameter of a built-in agent, e.g. --hp dqn.loss=huber "
                        "(YAML value; repeatable)")
    p.add_argument("--flush-denormal", action="store_true",
                   help="torch.set_flush_denormal(True) for the whole run (both implementations)")
    p.add_argument("--no-reference", action="store_true", help="skip the greedy/random rows")
    p.add_argument("--out", type=Path, default=Path("results/sb3-comparison"))
    args = p.parse_args(argv)
    from harness.runner.reference import refuse_reference

    try:
        args.hps = parse_hp(args.hp)
        refuse_reference(args.out, "--out")  # committed reference results are only read
    except ValueError as exc:  # ConfigError included
        p.error(str(exc))  # one line, exit 2
    return args


def parse_hp(items: Sequence[str]) -> dict[str, dict[str, Any]]:
    """``--hp AGENT.NAME=VALUE`` items as ``{agent: {name: value}}`` (YAML values)."""
    import yaml

    out: dict[str, dict[str, Any]] = {}
    for item in items:
        key, sep, value = item.partition("=")
        agent, dot, name = key.partition(".")
        if not sep or not dot or not agent or not name:
            raise ValueError(f"--hp wants AGENT.NAME=VALUE, got {item!r}")
        try:
            out.setdefault(agent, {})[name] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ValueError(f"--hp {item!r}: the value is not YAML") from None
    return out


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    hsb3 = _sb3()
    import stable_baselines3

    hps = args.hps
    configure_torch(num_threads=args.threads or None, flush_denormal=args.flush_denormal)
    tasks = [TASKS[t] for t in args.tasks]
    if args.sb3_net == "nature" and any(t.grid for t in tasks):
        print("note: NatureCNN cannot run on 10 x 10 grids; the GridWorld SB3 run uses the "
              "built-in small trunk", file=sys.stderr)
    args.out.mkdir(parents=True, exist_ok=True)
    meta: dict[str, Any] = {
        "command": " ".join([PROG, *(sys.argv[1:] if argv is None else argv)]),
        "cpu": cpu_model(), "cores": os.cpu_count(), "threads": torch.get_num_threads(),
        "sb3": stable_baselines3.__version__, "torch": torch.__version__,
        "gymnasium": gymnasium.__version__, "numpy": np.__version__,
        "python": platform.python_version(), "sb3_net": (
            "the built-in agent's own network for the env (harness.agents.nets.ConvTrunk, re-centred "
            "on GridWorld as the built-in dqn does, + the built-in dense layers)"
            if args.sb3_net == "harness" else "SB3 NatureCNN + the built-in dense layers"),
        "flush_denormal": bool(args.flush_denormal), "builtin_hyperparameters": hps,
        "load_before": loadavg(), "started": time.strftime("%Y-%m-%d %H:%M:%S"),
        "differences": {f"{t.name}/{s_}": hsb3.differences(
            s_, hsb3.builtin_config(s_, make_env(t), **hps.get(b, {})))
            for t in tasks for s_, b in t.pairs}, "args": {k: str(v) for k, v in vars(args).items() if k != "hps"},
    }
    t_all = time.perf_counter()
    rows: list[dict[str, Any]] = []
    for task in tasks:
        steps = args.grid_steps if task.grid else args.steps
        plans = args.grid_eval_plans if task.grid else args.eval_plans
        net = "builtin" if (task.grid or args.sb3_net == "harness") else "nature"
        for seed in args.seeds:
            used: dict[str, int] = {}
            for impl, algo in runs_for(task, args.agents):
                load0 = loadavg()
                if impl == "sb3":
                    # the same number of environment steps as its built-in partner took (the
                    # built-in loop stops at the end of the episode that reaches --steps)
                    partner = next(b for s_, b in task.pairs if s_ == algo)
                    budget = used.get(partner, steps)
                    agent, info = run_sb3(task, algo, budget, seed, net, hps.get(partner))
                else:
                    agent, info = run_builtin(task, algo, steps, seed, hps.get(algo))
                    used[algo] = info["steps"]
                ev = do_eval(task, agent, plans, args.eval_seed)
                row = {"task": task.name, "env_id": task.env_id, "impl": impl, "algo": algo,
                       "seed": seed, "net": net if impl == "sb3" else "builtin", **info, **ev,
                       "threads": torch.get_num_threads(), "load_before": load0,
                       "load_after": loadavg()}
                row["steps_per_s"] = row["steps"] / row["train_wall_s"]
                row["updates_per_s"] = row["updates"] / row["train_wall_s"]
                rows.append(row)
                print(f"{task.name:22s} {impl:8s} {algo:5s} seed {seed}: {row['steps']} steps "
                      f"{row['steps_per_s']:8.1f} steps/s, {row['updates']} updates, "
                      f"RATD {row['ratd']:5.1f} on {row['eval_plans']} plans "
                      f"(load {load0} -> {row['load_after']})", flush=True)
                del agent
                gc.collect()
        if not args.no_reference:
            for name in ("greedy", "random"):
                ev = do_eval(task, run_reference(task, name, 0), plans, args.eval_seed)
                rows.append({"task": task.name, "env_id": task.env_id, "impl": "reference",
                             "algo": name, "seed": 0, "net": "", "steps": 0, "train_wall_s": 0.0,
                             "steps_per_s": float("nan"), "updates": 0, "updates_per_s": float("nan"),
                             **ev, "threads": torch.get_num_threads(), "load_before": loadavg(),
                             "load_after": loadavg()})
                print(f"{task.name:22s} reference {name}: RATD {ev['ratd']:.1f}", flush=True)
    meta["wall_s"] = time.perf_counter() - t_all
    meta["load_after"] = loadavg()
    ratios = summarise(rows, tasks)
    write_csv(args.out / "runs.csv", rows, FIELDS)
    write_csv(args.out / "ratios.csv", ratios, list(ratios[0]) if ratios else ["task"])
    md = markdown(rows, ratios, meta)
    (args.out / "comparison.md").write_text(md)
    (args.out / "environment.json").write_text(json.dumps(meta, indent=2) + "\n")
    print()
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
