"""Evaluate finished cells on more plans than their suite's ``evaluate.plans``, and compare
(``harness more-plans evaluate`` / ``harness more-plans compare``).

A cell's RATD on 100 plans moves in steps of one point; where two agents are within a point
or two (``residual-td3`` and ``greedy`` on Montreal) the plans, not the seeds, set the noise.
:func:`evaluate_cells` re-evaluates a run's cells, as kept (``best.pt`` for a learning agent;
checkpoints are not committed with reference results, so rerun the cells first), on N plans
of a test map. The plans are drawn from the cell's own evaluation seed, so the first
``evaluate.plans`` of them are the cell's evaluation plans: it checks that they give the
cell's recorded RATD, and every agent with the same seed gets the same N plans (paired
comparisons). One row (a JSON line of the command) per cell: seed, plans, ratd, outcomes,
the per-plan results. :func:`compare` reads two such files as B - A: IQM difference,
P(B > A), plan wins.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import ConfigError, HarnessError

__all__ = ["compare", "evaluate_cells", "format_comparison", "read_rows"]


def evaluate_cells(suite: str, label: str, run_dir: str, map_name: str, plans: int,
                   seeds: list[int] | None = None,
                   augmentation: str | None = None) -> list[dict[str, Any]]:
    """One row per cell of ``label`` in ``suite`` (``seeds``, ``augmentation``: a subset),
    evaluated as kept in ``run_dir`` on ``plans`` plans of test map ``map_name``."""
    import torch

    from harness.runner.cell import eval_seed, kept_agent_env
    from harness.runner.results import read_result
    from harness.suite.cells import expand
    from harness.suite.load import load_suite
    from harness.training.loop import evaluate

    torch.set_num_threads(1)
    rows = []
    cells = [c for c in expand(load_suite(suite)[0])
             if c.agent.display == label and (seeds is None or c.seed in seeds)]
    augs = sorted({c.augmentation.name for c in cells})
    if augmentation is not None:
        cells = [c for c in cells if c.augmentation.name == augmentation]
    elif len(augs) > 1:
        raise ConfigError(f"{label!r} has cells with the augmentations {augs} in {suite}; "
                          "pick one with --augmentation")
    if not cells:
        raise ConfigError(f"no cell of {suite} has the label {label!r}"
                          + (f" and a seed in {seeds}" if seeds else "")
                          + (f" and the augmentation {augmentation!r}" if augmentation else ""))
    for cell in cells:
        t0 = time.perf_counter()
        tmaps = [m for m in cell.test_maps if m.display == map_name]
        if not tmaps:
            raise ConfigError(f"{map_name!r} is not a test map of {suite}")
        cell_dir = Path(run_dir) / "cells" / cell.dirname
        result, problem = read_result(cell_dir / "result.json")  # the readers' one schema
        recorded = (result or {}).get("evaluation", {}).get(map_name)
        if recorded is None:
            raise HarnessError(f"{cell_dir}: no readable evaluation on {map_name!r} in result.json "
                               f"({problem or 'no such test map'}); run the suite into RUN_DIR first")
        try:
            env, agent = kept_agent_env(cell, tmaps[0], cell_dir)
        except FileNotFoundError as exc:
            raise HarnessError(str(exc)) from None
        try:
            ev = evaluate(agent, env, plans=plans, seed=eval_seed(cell, tmaps[0], "evaluate"))
        finally:
            env.close()
        n = recorded["plans"]
        first = 100.0 * sum(ev.plan_results[:n]) / n
        if plans >= n and first != recorded["ratd"]:
            raise HarnessError(f"{cell.dirname}: its first {n} plans give {first:.1f} % where the "
                               f"cell recorded {recorded['ratd']} %: not the cell's agent or plans")
        rows.append({"label": label, "augmentation": cell.augmentation.name,
                     "seed": cell.seed, "map": map_name, "plans": ev.plans,
                     "ratd": ev.ratd, "outcomes": dict(ev.plan_outcomes),
                     "results": [int(x) for x in ev.plan_results],
                     "wall_s": round(time.perf_counter() - t0, 1)})
    return rows


def compare(a_rows: list[dict[str, Any]], b_rows: list[dict[str, Any]]) -> dict[str, Any]:
    """B - A over the seeds both have: IQM difference and P(B > A) with 95 % intervals (the
    independent stratified bootstrap of ``harness compare``), and per-seed plan wins/losses."""
    from harness.runner.stats import (
        independent_bootstrap_ci,
        iqm_difference,
        stratified_bootstrap_ci,
    )

    a = {r["seed"]: r for r in a_rows}
    b = {r["seed"]: r for r in b_rows}
    seeds = sorted(set(a) & set(b))
    if len(seeds) < 2:
        raise ConfigError(f"A and B share {len(seeds)} seed(s); a comparison needs at least 2")
    x = np.array([[a[s]["ratd"]] for s in seeds])
    y = np.array([[b[s]["ratd"]] for s in seeds])
    paired = [(b[s]["results"], a[s]["results"]) for s in seeds]
    return {
        "seeds": seeds,
        "a": {"ratd": [a[s]["ratd"] for s in seeds], "iqm": stratified_bootstrap_ci(x)},
        "b": {"ratd": [b[s]["ratd"] for s in seeds], "iqm": stratified_bootstrap_ci(y)},
        "iqm_difference": independent_bootstrap_ci(x, y, func=iqm_difference),
        # P(B > A): probability_of_improvement(X, Y) is P(X > Y), so B goes first
        "p_b_better": independent_bootstrap_ci(y, x),
        "b_wins": [sum(int(p and not q) for p, q in zip(rb, ra, strict=True)) for rb, ra in paired],
        "b_losses": [sum(int(q and not p) for p, q in zip(rb, ra, strict=True)) for rb, ra in paired],
    }


def format_comparison(out: dict[str, Any]) -> str:
    """The lines ``harness more-plans compare`` prints for a :func:`compare` result."""
    fmt = "{:.1f} [{:.1f}, {:.1f}]"
    return "\n".join([
        f"seeds {out['seeds']}",
        f"A: RATD per seed {out['a']['ratd']}, IQM {fmt.format(*out['a']['iqm'])}",
        f"B: RATD per seed {out['b']['ratd']}, IQM {fmt.format(*out['b']['iqm'])}",
        "IQM difference B - A: {:+.1f} [{:+.1f}, {:+.1f}]".format(*out["iqm_difference"]),
        "P(B > A) = {:.2f} [{:.2f}, {:.2f}]".format(*out["p_b_better"]),
        f"plans B wins / loses against A, per seed: {out['b_wins']} / {out['b_losses']}",
    ])


def read_rows(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a file that ``harness more-plans evaluate`` wrote; a one-line
    :class:`ConfigError` for a missing or bad one."""
    try:
        rows = [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]
        for row in rows:
            row["seed"], row["ratd"], row["results"]  # noqa: B018  (the fields compare reads)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"{path}: not a file of `harness more-plans evaluate` rows ({exc!r}); "
                          "write it with `harness more-plans evaluate ... > FILE`") from None
    return rows
