"""``harness more-plans``: re-evaluate a run's kept cells on more plans, and compare two labels."""

from __future__ import annotations

import argparse
import json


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


def add_parser(sub: argparse._SubParsersAction) -> None:
    fmt = argparse.RawDescriptionHelpFormatter
    p = sub.add_parser("more-plans", help="evaluate a run's kept cells on more plans; compare two labels",
                       description="Evaluate finished cells on more plans than their suite's "
                                   "evaluate.plans (the cells' own evaluation seeds, so the first "
                                   "plans are theirs and are checked against the recorded RATD), "
                                   "and compare two labels plan for plan.",
                       formatter_class=fmt,
                       epilog="examples:\n  harness more-plans evaluate SUITE LABEL RUN_DIR MAP PLANS > A.jsonl\n"
                              "  harness more-plans compare A.jsonl B.jsonl    # B - A")
    actions = p.add_subparsers(dest="more_plans_command", metavar="ACTION", required=True)
    ev = actions.add_parser(
        "evaluate", help="evaluate a label's cells on PLANS plans of MAP (JSON lines on stdout)",
        description="Evaluate the cells of LABEL in SUITE, as kept in RUN_DIR (best.pt for a "
                    "learning agent), on PLANS plans of test map MAP; one JSON line per cell "
                    "(seed, plans, ratd, outcomes, the per-plan results).",
        formatter_class=fmt,
        epilog="example:\n  harness more-plans evaluate suites/long-halifax.yaml greedy "
               "results/long-halifax montreal 1000 > greedy-montreal.jsonl")
    ev.add_argument("suite", help="the suite YAML file of the run")
    ev.add_argument("label", help="the agent label (or name) whose cells to evaluate")
    ev.add_argument("run_dir", help="results directory of the run, with the cells' checkpoints")
    ev.add_argument("map", help="a test map of the suite (its label)")
    ev.add_argument("plans", type=positive_int, help="evaluation plans per cell")
    ev.add_argument("--seeds", type=seed_list,
                    help="comma-separated seeds (default: all of the suite's)")
    ev.add_argument("--augmentation", help="the cells with this augmentation (needed where the "
                    "label has cells with more than one)")
    ev.set_defaults(func=evaluate)
    cp = actions.add_parser(
        "compare", help="B - A from two files that `evaluate` wrote",
        description="B - A over the seeds both files have: IQM difference and P(B > A) with "
                    "95 % stratified-bootstrap intervals, and per seed the plans B wins and "
                    "loses against A.",
        formatter_class=fmt,
        epilog="example:\n  harness more-plans compare results/reference/long-halifax/more-plans/"
               "greedy-montreal.jsonl \\\n      results/reference/long-halifax/more-plans/"
               "residual-td3-montreal.jsonl")
    cp.add_argument("a", help="JSONL file of A")
    cp.add_argument("b", help="JSONL file of B")
    cp.set_defaults(func=compare)


def evaluate(args: argparse.Namespace) -> int:
    from harness.runner.more_plans import evaluate_cells

    for row in evaluate_cells(args.suite, args.label, args.run_dir, args.map, args.plans,
                              args.seeds, args.augmentation):
        print(json.dumps(row), flush=True)
    return 0


def compare(args: argparse.Namespace) -> int:
    from harness.runner.more_plans import compare as run_compare
    from harness.runner.more_plans import format_comparison, read_rows

    print(format_comparison(run_compare(read_rows(args.a), read_rows(args.b))))
    return 0
