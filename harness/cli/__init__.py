"""The ``harness`` command line. Each sub-command lives in its own module of this package
and exposes ``add_parser(subparsers)``; errors the user can fix exit with code 2 and one
line on stderr, never a traceback."""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from collections.abc import Sequence

from harness.errors import HarnessError, reset_warnings

#: sub-command modules, in the order ``harness --help`` shows them
COMMANDS = ["listing", "maps", "plan", "run", "reference", "results", "more_plans", "gaps", "difficulty", "ais",
            "verify", "protocol", "site", "dataset", "figures", "new_plugin"]

#: options whose value may start with "-" (negative longitudes): "--from -63.6,44.6"
_NEGATIVE_VALUE_OPTIONS = {"--from", "--to", "--bbox"}
_NUMBERISH = re.compile(r"^-[\d.]")


def _join_negative_values(argv: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok in _NEGATIVE_VALUE_OPTIONS and i + 1 < len(argv) and _NUMBERISH.match(argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 too; keep it to one line + usage
        self.print_usage(sys.stderr)
        self.exit(2, f"harness: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from harness import __version__

    parser = _Parser(prog="harness", description="Benchmark harness for autonomous-vessel RL agents.")
    parser.add_argument("--version", action="version", version=f"vessel-harness {__version__}")
    parser.add_argument("--no-plugin", action="append", default=[], metavar="NAME",
                        help="block a plugin (plugin name, kind:name, entry point or distribution); "
                             "repeatable; also HARNESS_NO_PLUGINS=a,b")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod_name in COMMANDS:
        try:
            mod = importlib.import_module(f"harness.cli.{mod_name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"harness.cli.{mod_name}":
                continue  # command not built yet
            raise
        mod.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = _join_negative_values(list(sys.argv[1:] if argv is None else argv))
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    if args.no_plugin:
        from harness.registry import BLOCK_ENV, reset_registry

        existing = [p for p in os.environ.get(BLOCK_ENV, "").split(",") if p]
        os.environ[BLOCK_ENV] = ",".join(existing + args.no_plugin)
        reset_registry()
    reset_warnings()
    try:
        out = getattr(args, "out", None)
        if isinstance(out, (str, os.PathLike)) and out:  # every command's --out: never a reference
            from harness.runner.reference import refuse_reference

            refuse_reference(out, "--out")
        return int(args.func(args) or 0)
    except HarnessError as exc:
        print(f"harness: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("harness: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `harness leaderboard DIR | head`: the reader has all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no error at exit's flush
        return 0
    except OSError as exc:  # a file the user named cannot be read or written
        where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"harness: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
