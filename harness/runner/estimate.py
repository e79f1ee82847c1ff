"""``harness run SUITE --dry-run``: what a suite costs, estimated before anything runs.

For every cell: the plans it trains, tests and evaluates on; the environment steps and
gradient updates they imply; and a wall time on *this* machine from a short calibration:

* **steps per plan** — the planner-follower (``greedy``) sails a few plans of the cell's
  training map; an agent that learns sails a different number (it collides early, or
  wanders, loops and times out): the estimate uses ``LEARNER_STEPS[env kind]`` times
  greedy's steps per plan (low / central / high), capped at the environment's step limit
  per plan. The factors are the ratios learner / greedy in the committed 5-seed results
  (``results/reference/defaults-halifax``, ``paper-toy-sar-small``, ``paper-dmax-small``):
  0.4 - 2.8 on real maps (dqn ~1.7, ddpg and td3 ~0.7 on average), 3 - 8 on the grid world.
* **seconds per step** — the cell's own agent (its preset, params and augmentation) sails
  ``CALIBRATION_STEPS`` steps after a warm-up past ``learning_starts`` and ``random_steps`` on
  the real training loop without updates (acting, the environment, the augmentation), then
  makes up to ``CALIBRATION_STEPS`` ``update()`` calls on the replay the warm-up filled
  (``CALIBRATION_UPDATE_S`` seconds at most); a step costs the first plus the suite's
  ``updates_per_step`` times the second. Evaluation steps cost acting plus the
  environment. Calibrations are shared by cells that differ only in seed and test maps.
* **wall time** — the sum over cells for one worker, and the longest-processing-time-first
  makespan for ``jobs`` local workers or N Ray workers (each worker assumed as fast as this
  calibration, i.e. one per free core at the calibration's threads).

Nothing is written: no results folder, no cache of results (maps and planners use their
usual on-disk caches).
"""

from __future__ import annotations

import heapq
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.suite.cells import Cell
from harness.suite.checks import cell_action_type

#: learner steps per plan as a multiple of greedy's, per env kind: (low, central, high)
LEARNER_STEPS = {"nav": (0.4, 1.2, 3.0), "grid": (3.0, 5.0, 8.0)}
#: training steps (acting + environment) and most update calls measured per calibration
CALIBRATION_STEPS = 24
#: the update calls of one calibration stop after this many seconds (at least 2 calls)
CALIBRATION_UPDATE_S = 2.0
#: greedy plans sailed to measure steps per plan
GREEDY_PLANS = 8


@dataclass(frozen=True)
class Calibration:
    """Measured on this machine for one (agent, augmentation, training env) combination."""

    greedy_steps_per_plan: float
    step_limit: float  # the env's most steps per plan (inf when unlimited)
    train_step_s: float  # one training step with its share of updates
    eval_step_s: float  # one greedy-acting step (forward pass + env)
    updates_per_step: float  # gradient steps per environment step (suite x agent ratio)
    learns: bool
    setup_s: float  # building the environments of a cell
    env_kind: str = "nav"


@dataclass(frozen=True)
class CellEstimate:
    cell: Cell
    calibration: Calibration

    @property
    def train_plans(self) -> int:
        return self.cell.train.batches * self.cell.train.plans

    @property
    def other_plans(self) -> int:
        """Test plans after every batch plus evaluation plans on every test map."""
        return (self.cell.train.batches * self.cell.train.test_plans
                + self.cell.evaluate.plans * len(self.cell.test_maps))

    def steps_per_plan(self, which: int = 1) -> float:
        c = self.calibration
        factor = LEARNER_STEPS.get(c.env_kind, LEARNER_STEPS["nav"])[which] if c.learns else 1.0
        return min(c.step_limit, c.greedy_steps_per_plan * factor)

    def train_steps(self, which: int = 1) -> float:
        return self.train_plans * self.steps_per_plan(which)

    def updates(self, which: int = 1) -> float:
        return self.train_steps(which) * self.calibration.updates_per_step if self.calibration.learns else 0.0

    def wall_s(self, which: int = 1) -> float:
        c = self.calibration
        per_plan = self.steps_per_plan(which)
        return (c.setup_s * (1 + len(self.cell.test_maps)) + self.train_plans * per_plan * c.train_step_s
                + self.other_plans * per_plan * c.eval_step_s)


def makespan(durations: Sequence[float], workers: int) -> float:
    """Wall time of ``durations`` on ``workers`` by longest-processing-time-first scheduling."""
    if not durations:
        return 0.0
    loads = [0.0] * max(1, min(workers, len(durations)))
    heapq.heapify(loads)
    for d in sorted(durations, reverse=True):
        heapq.heappush(loads, heapq.heappop(loads) + d)
    return max(loads)


def _env_key(cell: Cell, action_type: str) -> str:
    return json.dumps([cell.train_map.model_dump(), cell.env_params(), cell.planners.model_dump(),
                       action_type], sort_keys=True, default=str)


def _calibration_key(cell: Cell, action_type: str) -> str:
    return json.dumps([_env_key(cell, action_type), cell.agent.name, cell.agent.params,
                       cell.augmentation.model_dump(), cell.train.updates_per_step],
                      sort_keys=True, default=str)


def _step_limit(env: Any) -> float:
    core = getattr(env, "unwrapped", env)
    settings = getattr(core, "settings", None)
    steps = getattr(settings, "max_steps", None) or getattr(core, "max_steps", None)
    episodes = getattr(settings, "max_episodes", None) or 1
    return float(steps * episodes) if steps else float("inf")


def _time_updates(agent: Any, most: int, seconds: float = CALIBRATION_UPDATE_S) -> float:
    """Seconds per ``agent.update()`` call: the first call untimed (allocations), then up to
    ``most`` calls or ``seconds``, whichever ends first (at least 2 calls)."""
    if not agent.update():
        return 0.0  # not enough stored to update (learning_starts beyond the warm-up)
    n, t0 = 0, time.perf_counter()
    while n < most and (n < 2 or time.perf_counter() - t0 < seconds):
        agent.update()
        n += 1
    return (time.perf_counter() - t0) / n


def calibrate(cells: Sequence[Cell], progress: Callable[[str], None] | None = None,
              steps: int = CALIBRATION_STEPS) -> list[CellEstimate]:
    """Measure every distinct cell configuration once (see the module docstring)."""
    from harness.agents import make_agent
    from harness.augment import make_augmentation
    from harness.registry import get_registry
    from harness.runner.cell import is_multi, make_env, make_multi_env
    from harness.training.loop import evaluate, learns_from_experience, train
    from harness.training.multi import evaluate_multi, train_multi

    reg = get_registry()
    envs: dict[str, tuple[Any, float, float, float]] = {}
    calibrations: dict[str, Calibration] = {}
    out = []
    for est_cell in cells:
        # timed in the env the cell trains in (its train_env, if any): training is most of a cell
        cell = est_cell.for_training()
        agent_types = set(reg.info("agent", cell.agent.name).capabilities["action_types"])
        action_type = cell_action_type(cell, agent_types)
        multi = is_multi(cell)
        build = make_multi_env if multi else make_env
        ekey = _env_key(cell, action_type) + str(multi)
        if ekey not in envs:
            t0 = time.perf_counter()
            env = build(cell, cell.train_map, action_type)
            setup_s = time.perf_counter() - t0
            greedy = make_agent("greedy", env.agent_env() if multi else env, seed=0)
            ev = (evaluate_multi if multi else evaluate)(greedy, env, GREEDY_PLANS, seed=0)
            envs[ekey] = (env, setup_s, ev.steps / max(1, ev.plans), _step_limit(env))
        env, setup_s, greedy_steps, limit = envs[ekey]
        ckey = _calibration_key(cell, action_type) + str(multi)
        if ckey not in calibrations:
            if progress is not None:
                progress(f"calibrating {cell.agent.display} / {cell.augmentation.name} on "
                         f"{cell.train_map.display}")
            agent = make_agent(cell.agent.name, env.agent_env() if multi else env, seed=0,
                               **cell.agent.params)
            learns = learns_from_experience(agent)
            aug = make_augmentation(cell.augmentation.name, **cell.augmentation.params)
            run = train_multi if multi else train
            cfg = getattr(agent, "config", None)
            warm = max(int(getattr(cfg, "learning_starts", 0) or 0),
                       int(getattr(cfg, "random_steps", 0) or 0)) + 1
            ups = cell.train.updates_per_step
            # acting, the environment and the augmentation per step, without updates: whole
            # episodes (a run stops at the end of the episode that reaches max_steps), cheap
            run(agent, env, plans=10**6, augmentation=aug, seed=1, updates_per_step=0.0,
                max_steps=warm)
            # half-way through a run (plan_offset), past epsilon's decay: the network acts,
            # as it does for most of a training run and in every evaluation
            tr = run(agent, env, plans=10**6, augmentation=aug, seed=2, updates_per_step=0.0,
                     max_steps=steps, plan_offset=10**6, total_plans=2 * 10**6)
            done = max(1, tr.steps)
            # the updates timed on their own, on the replay the warm-up filled: an episode's
            # worth of updates at the paper CNN's cost took most of a calibration before
            update_s = _time_updates(agent, steps) if learns and ups > 0 else 0.0
            ratio = float(getattr(cfg, "update_ratio", 1.0) or 1.0)
            calibrations[ckey] = Calibration(
                greedy_steps_per_plan=greedy_steps, step_limit=limit,
                train_step_s=tr.wall_s / done + ups * update_s,
                eval_step_s=(tr.act_s + tr.env_s) / done,
                updates_per_step=ups * ratio, learns=learns, setup_s=setup_s,
                env_kind="grid" if cell.env_kind == "grid" else "nav")
        out.append(CellEstimate(est_cell, calibrations[ckey]))
    for env, *_ in envs.values():
        env.close()
    return out


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 90 * 60:
        return f"{seconds / 60:.0f} min"
    if seconds < 48 * 3600:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def format_estimate(estimates: Sequence[CellEstimate], jobs: int, threads: int,
                    ray_workers: Sequence[int] = (8, 32), load: float | None = None) -> str:
    """The table of cells and the totals that ``--dry-run`` prints."""
    import os

    cores = os.cpu_count() or 1
    busy = (f" (the machine was busy, load {load:.1f} on {cores} cores: the times are "
            "pessimistic; rerun on a quiet machine)") if load is not None and load > cores / 2 else ""
    lines = [f"{'cell':<58} {'train plans':>11} {'env steps':>10} {'updates':>9} {'est. wall':>10}"]
    for e in estimates:
        steps = e.train_steps() + e.other_plans * e.steps_per_plan()
        lines.append(f"{e.cell.dirname[:58]:<58} {e.train_plans:>11,} {steps:>10,.0f} "
                     f"{e.updates():>9,.0f} {_duration(e.wall_s()):>10}")
    lo, mid, hi = ([e.wall_s(k) for e in estimates] for k in range(3))
    total_steps = sum(e.train_steps() + e.other_plans * e.steps_per_plan() for e in estimates)
    lines += ["", f"{len(estimates)} cell(s): {total_steps:,.0f} environment steps and "
                  f"{sum(e.updates() for e in estimates):,.0f} gradient updates (central estimate)",
              f"calibrated on this machine at {threads} torch thread(s) per worker{busy}; a learner "
              "is assumed to sail " + "; ".join(
                  f"{f[1]:g}x greedy's steps per plan on {kind} maps (range {f[0]:g}x - {f[2]:g}x)"
                  for kind, f in LEARNER_STEPS.items()),
              "wall time (central estimate, range):"]
    for label, workers in [("1 worker", 1), (f"{jobs} local job(s)", jobs),
                           *((f"Ray, {n} workers", n) for n in ray_workers)]:
        lines.append(f"  {label:<18} {_duration(makespan(mid, workers)):>10}   "
                     f"(range {_duration(makespan(lo, workers))} - {_duration(makespan(hi, workers))})")
    return "\n".join(lines)


def dry_run(path: str, jobs: int | None = None, threads: int | None = None,
            scale: float | None = None, seeds: list[int] | None = None,
            progress: Callable[[str], None] | None = None,
            resume_out: str | Path | None = None, resume: bool = False) -> str:
    """The ``--dry-run`` report of a suite file (nothing is run or written). With ``resume``,
    only the cells ``harness run --resume`` would run into ``resume_out`` (default
    ``results/<suite name>``) are estimated: what is left of a stopped run."""
    import os

    import torch

    from harness.runner.engine import prepare_suite, resolve_threads
    from harness.runner.folder import resume_plan, verify_fingerprint
    from harness.suite.cells import run_order

    suite, cells, text = prepare_suite(path, scale=scale, seeds=seeds)
    head = ""
    if resume:
        out = Path(resume_out) if resume_out else Path("results") / suite.name
        if (out / "cells").is_dir():
            verify_fingerprint(out, text, resume=True)
            todo, kept, changed = resume_plan(out, cells)
            head = (f"--resume into {out}: {len(kept)} of {len(cells)} cell(s) finished and kept"
                    + (f", {len(changed)} finished with other hyper-parameters (rerun)" if changed else "")
                    + f"; {len(todo)} left\n")
            if not todo:
                return f"suite {suite.name}: dry run\n{head}nothing left to run"
            cells = todo
    cells = run_order(cells, suite.seeds)  # listed in the order a run takes them
    jobs = jobs or min(len(cells), os.cpu_count() or 1)
    threads = resolve_threads(jobs, threads)
    before = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
        t0 = time.perf_counter()
        estimates = calibrate(cells, progress)
        took = time.perf_counter() - t0
    finally:
        torch.set_num_threads(before)
    return (f"suite {suite.name}: dry run (nothing is trained or written; calibration took "
            f"{took:.0f} s)\n" + head + format_estimate(estimates, jobs, threads, load=load))
