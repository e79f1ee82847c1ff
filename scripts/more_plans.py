#!/usr/bin/env python
"""Evaluate finished cells on more plans than their suite's ``evaluate.plans``, and compare.

A cell's RATD on 100 plans moves in steps of one point; where two agents are within a point
or two (``residual-td3`` and ``greedy`` on Montreal) the plans, not the seeds, set the noise.
This re-evaluates a run's cells, as kept (``best.pt`` for a learning agent; checkpoints are
not committed with reference results, so rerun the cells first), on N plans of a test map.
The plans are drawn from the cell's own evaluation seed, so the first ``evaluate.plans`` of
them are the cell's evaluation plans: the script checks that they give the cell's recorded
RATD, and every agent with the same seed gets the same N plans (paired comparisons).

    scripts/more_plans.py evaluate SUITE LABEL RUN_DIR MAP PLANS [--seeds 0,1,2,3,4]
        [--augmentation sar] > A.jsonl
    scripts/more_plans.py compare A.jsonl B.jsonl    # B - A: IQM difference, P(B > A), plan wins

One JSON line per cell: seed, plans, ratd, outcomes, the per-plan results.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def evaluate_cells(suite: str, label: str, run_dir: str, map_name: str, plans: int,
                   seeds: list[int] | None = None,
                   augmentation: str | None = None) -> list[dict[str, Any]]:
    import torch

    from harness.runner.cell import eval_seed, kept_agent_env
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
        raise SystemExit(f"{label!r} has cells with the augmentations {augs} in {suite}; "
                         "pick one with --augmentation")
    if not cells:
        raise SystemExit(f"no cell of {suite} has the label {label!r}"
                         + (f" and a seed in {seeds}" if seeds else "")
                         + (f" and the augmentation {augmentation!r}" if augmentation else ""))
    for cell in cells:
        t0 = time.perf_counter()
        tmaps = [m for m in cell.test_maps if m.display == map_name]
        if not tmaps:
            raise SystemExit(f"{map_name!r} is not a test map of {suite}")
        cell_dir = Path(run_dir) / "cells" / cell.dirname
        from harness.runner.results import read_result

        result, problem = read_result(cell_dir / "result.json")  # the readers' one schema
        recorded = (result or {}).get("evaluation", {}).get(map_name)
        if recorded is None:
            raise SystemExit(f"{cell_dir}: no readable evaluation on {map_name!r} in result.json "
                             f"({problem or 'no such test map'}); run the suite into RUN_DIR first")
        try:
            env, agent = kept_agent_env(cell, tmaps[0], cell_dir)
        except FileNotFoundError as exc:
            raise SystemExit(str(exc)) from None
        try:
            ev = evaluate(agent, env, plans=plans, seed=eval_seed(cell, tmaps[0], "evaluate"))
        finally:
            env.close()
        n = recorded["plans"]
        first = 100.0 * sum(ev.plan_results[:n]) / n
        if plans >= n and first != recorded["ratd"]:
            raise SystemExit(f"{cell.dirname}: its first {n} plans give {first:.1f} % where the "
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
        raise SystemExit(f"A and B share {len(seeds)} seed(s); a comparison needs at least 2")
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


def positive_int(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of plans above 0")
    return int(text)


def seed_list(text: str) -> list[int]:
    try:
        return [int(s) for s in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of seeds "
                                         "(e.g. 0,1,2)") from None


def read_rows(path: str) -> list[dict[str, Any]]:
    """The rows of a file that ``evaluate`` wrote; a one-line error for a missing or bad one."""
    try:
        rows = [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]
        for row in rows:
            row["seed"], row["ratd"], row["results"]  # noqa: B018  (the fields compare reads)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise SystemExit(f"{path}: not a file of `more_plans.py evaluate` rows ({exc!r}); "
                         "write it with `scripts/more_plans.py evaluate ... > FILE`") from None
    return rows


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(ROOT))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    ev = sub.add_parser("evaluate", help="evaluate a label's cells on PLANS plans of MAP")
    ev.add_argument("suite")
    ev.add_argument("label")
    ev.add_argument("run_dir")
    ev.add_argument("map")
    ev.add_argument("plans", type=positive_int)
    ev.add_argument("--seeds", type=seed_list,
                    help="comma-separated seeds (default: all of the suite's)")
    ev.add_argument("--augmentation", help="the cells with this augmentation (needed where the "
                    "label has cells with more than one)")
    cp = sub.add_parser("compare", help="B - A from two files that `evaluate` wrote")
    cp.add_argument("a")
    cp.add_argument("b")
    args = ap.parse_args(argv)
    if args.command == "evaluate":
        for row in evaluate_cells(args.suite, args.label, args.run_dir, args.map, args.plans,
                                  args.seeds, args.augmentation):
            print(json.dumps(row), flush=True)
        return 0

    out = compare(read_rows(args.a), read_rows(args.b))
    fmt = "{:.1f} [{:.1f}, {:.1f}]"
    print(f"seeds {out['seeds']}")
    print(f"A: RATD per seed {out['a']['ratd']}, IQM {fmt.format(*out['a']['iqm'])}")
    print(f"B: RATD per seed {out['b']['ratd']}, IQM {fmt.format(*out['b']['iqm'])}")
    print("IQM difference B - A: {:+.1f} [{:+.1f}, {:+.1f}]".format(*out["iqm_difference"]))
    print("P(B > A) = {:.2f} [{:.2f}, {:.2f}]".format(*out["p_b_better"]))
    print(f"plans B wins / loses against A, per seed: {out['b_wins']} / {out['b_losses']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
