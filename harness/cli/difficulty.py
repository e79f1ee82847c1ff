"""``harness difficulty``: plan geometry per harbour, joined with a harbours run's RATD."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "difficulty", help="how hard is each harbour: plan geometry per map (+ RATD of a harbours run)",
        description="Per map (default: the harbour catalogue and halifax, montreal): raster size, "
                    "water share, median planned-path length, tortuosity and the share of plans "
                    "passing near land, over PLANS plans of the env's defaults (seed 0); with DIR "
                    "(a results folder of suites/harbours.yaml) the RATD IQM [95 % CI] of greedy, "
                    "avoid and random from its summary.csv. One line per map on stderr as it goes.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  harness difficulty results/reference/harbours --markdown   # the table of docs/maps.md\n"
               "  harness difficulty --maps halifax boston --plans 20 --out /tmp/difficulty.csv")
    p.add_argument("results", type=Path, nargs="?", default=None, metavar="DIR",
                   help="results folder of suites/harbours.yaml (optional: geometry only without it)")
    p.add_argument("--plans", type=int, default=200, help="plans per map (default 200)")
    p.add_argument("--near-px", type=float, default=5.0,
                   help="'near land' distance in pixels (default 5)")
    p.add_argument("--maps", nargs="*", default=None, help="default: the catalogue")
    p.add_argument("--out", type=Path, default=None, metavar="FILE.csv", help="write the table as CSV")
    p.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from harness.runner.difficulty import difficulty_table, markdown, print_row, write_csv

    rows = difficulty_table(args.maps, args.plans, args.near_px, args.results, progress=print_row)
    if args.out:
        write_csv(rows, args.out)
    if args.markdown:
        print(markdown(rows))
    return 0
