"""``harness reference install``: a finished run becomes a committed reference folder."""

from __future__ import annotations

import argparse
from pathlib import Path

_FORMAT = argparse.RawDescriptionHelpFormatter


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reference", help="install a finished run as committed reference results",
                       description="Committed reference results (results/reference/NAME/, "
                                   "read-only: a .reference marker).",
                       formatter_class=_FORMAT,
                       epilog="example:\n  harness reference install results/unfinished/paper-dmax-small")
    actions = p.add_subparsers(dest="reference_command", metavar="ACTION", required=True)
    text = ("install a finished run as results/reference/NAME/ (result.json of every cell, "
            "tables, figures, the read-only marker); refused while a cell is missing or failed")
    ins = actions.add_parser(
        "install", help=text, description=text[0].upper() + text[1:] + ".",
        formatter_class=_FORMAT,
        epilog="example:\n"
               "  harness reference install results/unfinished/paper-dmax-small\n"
               "  harness reference install results/paper-dmax-small --name paper-dmax-small --keep\n"
               "then: python -m harness.runner.docs_tables (the docs' generated tables)")
    ins.add_argument("run", type=Path,
                     help="a finished `harness run` folder, e.g. results/unfinished/NAME")
    ins.add_argument("--name", help="reference folder name (default: the run folder's name)")
    ins.add_argument("--root", type=Path, default=Path("results/reference"),
                     help="where reference folders live (default: results/reference)")
    ins.add_argument("--keep", action="store_true", help="keep the run folder after installing it")
    ins.set_defaults(func=install)


def install(args: argparse.Namespace) -> int:
    from harness.runner.install import install as install_run

    install_run(args.run, args.root, args.name or args.run.resolve().name, keep=args.keep)
    return 0
