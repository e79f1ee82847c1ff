"""``harness verify``: is a results folder what its suite and records say?"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "verify", help="check a results folder against its suite and its records; one verdict line",
        description="Check a results folder (a submission): the suite and its fingerprint, every "
                    "cell finished and of that suite with its versions recorded, the same seeds "
                    "for every configuration, the tables equal to those rebuilt from the "
                    "per-plan records, the same plans for cells with the same seed, and a sample "
                    "of cells re-evaluated (classical agents; learners whose best.pt is there). "
                    "Prints one verdict line; exit 0 verified, 1 rejected.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  harness verify results/reference/quick\n"
               "  harness verify results/my-suite --rerun 5 --tolerance 1")
    p.add_argument("dir", type=Path, metavar="DIR", help="the results folder")
    p.add_argument("--rerun", type=int, default=2, metavar="N",
                   help="cells to re-evaluate (default 2; 0: none)")
    p.add_argument("--tolerance", type=float, default=0.0, metavar="POINTS",
                   help="RATD points a re-evaluation may differ by (default 0: exact; another CPU "
                        "class can differ, say 1)")
    p.add_argument("--track", metavar="NAME", default=None,
                   help="also check that the folder belongs to this protocol track (harness "
                        "protocol list): the track's suite but for the agents, its seeds, its plans")
    p.add_argument("--all", action="store_true", help="print every problem, not only the first")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from harness.errors import ConfigError
    from harness.runner.verify import verify

    if args.rerun < 0 or not args.tolerance >= 0:
        raise ConfigError("--rerun and --tolerance must be >= 0")
    if args.track is not None:
        from harness.runner.protocol import track_suite

        track_suite(args.track)  # an unknown track: one line, exit 2
    got = verify(args.dir, rerun=args.rerun, tolerance=args.tolerance)
    problems = got["problems"]
    if args.track is not None and not problems:
        from harness.runner.protocol import check_folder

        problems = [f"not track {args.track}: {p}" for p in check_folder(args.dir, args.track)]
    if problems:
        more = f" (+{len(problems) - 1} more; --all lists them)" if len(problems) > 1 and not args.all else ""
        print(f"rejected: {args.dir}: {problems[0]}{more}")
        if args.all:
            for p in problems[1:]:
                print(f"  {p}")
        return 1
    seeds = got["seeds"]
    track = f" (track {args.track} of protocol v1)" if args.track else ""
    print(f"verified{track}: {args.dir}: {got['cells']} cells, seeds {seeds[0]}-{seeds[-1]} "
          f"({len(seeds)}), tables rebuilt from the records, {got['plan_pairs']} plan comparisons, "
          f"{len(got['rerun'])} cell(s) re-evaluated")
    return 0
