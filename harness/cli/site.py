"""``harness site``: a static leaderboard site over results folders."""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.cli.common import add_command


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub, "site", "a static leaderboard site (HTML) over results folders",
        ["harness site results/reference/* --out site",
         "harness site results/reference/imazu-rules-small results/my-run --out /tmp/lb --no-reports"],
        description="One page per track (a results folder's suite): a sortable table per test "
                    "map with RATD IQM and its 95 % interval, the per-rule COLREG scores where "
                    "present, and the folder's report; index.html lists the tracks. The pages "
                    "open from disk and fetch nothing.")
    p.add_argument("dirs", nargs="+", type=Path, metavar="DIR", help="results folders")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="the site folder")
    p.add_argument("--no-reports", action="store_true",
                   help="skip each folder's HTML report (faster; the pages link none)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import sys

    from harness.runner.site import build_site

    dirs = [d for d in args.dirs if (d / "summary.csv").is_file() or not d.is_dir()]
    for d in args.dirs:
        if d not in dirs:  # a folder of other tables (results/reference/sb3-comparison)
            print(f"skipped {d}: no summary.csv (not the folder of a harness run)", file=sys.stderr)
    index = build_site(dirs, args.out, reports=not args.no_reports)
    print(f"{len(dirs)} tracks -> {index}")
    return 0
