"""``harness results migrate``: a results folder of the JSON layout in the Parquet layout."""

from __future__ import annotations

import argparse
from pathlib import Path

_FORMAT = argparse.RawDescriptionHelpFormatter


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("results", help="maintain results folders (migrate to the Parquet layout)",
                       description="Maintain results folders of `harness run`.",
                       formatter_class=_FORMAT,
                       epilog="example:\n  harness results migrate results/my-suite")
    actions = p.add_subparsers(dest="results_command", metavar="ACTION", required=True)
    text = ("rewrite a results folder of the JSON layout (per-plan records in every result.json) "
            "in the Parquet layout (one plans.parquet, compact result.json), checking that its "
            "tables come out the same; refused while a run writes there; a migrated folder is "
            "left as it is")
    mig = actions.add_parser("migrate", help=text, description=text[0].upper() + text[1:] + ".",
                             formatter_class=_FORMAT,
                             epilog="example:\n  harness results migrate results/quick\n"
                                    "  harness results migrate results/reference/* --allow-reference")
    mig.add_argument("folders", type=Path, nargs="+", metavar="DIR",
                     help="results folders (the --out DIR of `harness run`)")
    mig.add_argument("--allow-reference", action="store_true",
                     help="also rewrite committed reference folders (their data is unchanged)")
    mig.set_defaults(func=migrate)


def migrate(args: argparse.Namespace) -> int:
    from harness.runner.migrate import migrate as migrate_folder

    for folder in args.folders:
        s = migrate_folder(folder, allow_reference=args.allow_reference)
        if s.cells == 0 and s.bytes_after == s.bytes_before:
            print(f"{folder}: already in the Parquet layout")
        else:
            print(f"{folder}: {s.cells} result.json rewritten, {s.rows:,} per-plan rows in "
                  f"plans.parquet; {s.bytes_before / 1e6:.1f} MB -> {s.bytes_after / 1e6:.1f} MB "
                  "(checkpoints not counted)")
    return 0
