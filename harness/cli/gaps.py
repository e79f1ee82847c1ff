"""``harness gaps``: the generalisation gap per harbour of a cross-map suite's results."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "gaps", help="generalisation gap per test map: training-set RATD minus test-map RATD",
        description="The generalisation gap per test map of a cross-map suite "
                    "(suites/generalization-world*.yaml): per agent x augmentation x training "
                    "condition and seed, training-set RATD (a mix: the mean over its maps) minus "
                    "test-map RATD, mean over seeds with a 95 % bootstrap CI paired by seed. "
                    "Writes a CSV (one row per condition and test map).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  harness gaps results/generalization-world-small --markdown\n"
               "  harness gaps results/reference/generalization-world-small --out /tmp/gaps.csv\n"
               "  harness gaps results/reference/generalization-world-small --write-doc docs/results.md")
    p.add_argument("results", type=Path, metavar="DIR", help="results directory of a run")
    p.add_argument("--out", type=Path, default=None, metavar="FILE.csv",
                   help="CSV (default DIR/gaps.csv)")
    p.add_argument("--markdown", action="store_true",
                   help="also print the tables (per training condition, and the held-out harbours)")
    p.add_argument("--write-doc", type=Path, default=None, metavar="DOC.md",
                   help="instead: replace the generalisation-gap block of DOC.md (docs/results.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from harness.cli.run import check_writable, results_dir
    from harness.runner.gaps import gaps, held_out, held_out_markdown, markdown, write_doc

    results = results_dir(str(args.results))
    if args.write_doc is not None:
        changed = write_doc(results, args.write_doc)
        print(f"{args.write_doc}: {'updated' if changed else 'unchanged'}")
        return 0
    out = args.out or results / "gaps.csv"
    if args.out is None:  # --out itself is checked by the command line for every command
        check_writable(out, "--out FILE.csv")
    df = gaps(results)
    df.to_csv(out, index=False, float_format="%.4g")
    print(f"{len(df)} rows -> {out}")
    if args.markdown and not df.empty:
        for train in sorted(df["train_map"].unique()):
            print(f"\ntrained on {train}:\n")
            print(markdown(df, train))
        print("\nheld-out harbours (no condition trained on them), mean RATD over them:\n")
        print(held_out_markdown(held_out(results)))
    return 0
