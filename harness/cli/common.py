"""Helpers shared by the sub-command modules."""

from __future__ import annotations

import argparse
import re
from collections.abc import Iterable
from typing import Any

import yaml

from harness.errors import ConfigError

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# numbers PyYAML (YAML 1.1) leaves as strings: 1e-4, 5E3, .5e2
_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def add_command(sub: argparse._SubParsersAction, name: str, summary: str, examples: Iterable[str],
                description: str | None = None, **kw: Any) -> argparse.ArgumentParser:
    """A sub-command whose ``--help`` says what it does (``summary``, then ``description``)
    and ends with examples."""
    # argparse %-formats a sub-command's help (so "%%" there) but not its description
    text = summary[0].upper() + summary[1:].rstrip(".").replace("%%", "%") + "." + (
        f"\n\n{description}" if description else "")
    return sub.add_parser(name, help=summary, description=text,
                          formatter_class=argparse.RawDescriptionHelpFormatter,
                          epilog="examples:\n" + "\n".join(f"  {e}" for e in examples), **kw)


#: the largest ``--dpi`` of the commands that draw (a figure is at most 8 x 17 inches: 600 dpi
#: is ~50 million pixels, ~200 MB while it is drawn)
MAX_DPI = 600


def check_dpi(dpi: int) -> int:
    """``--dpi`` in ``[1, MAX_DPI]``; :class:`ConfigError` otherwise."""
    if not 1 <= dpi <= MAX_DPI:
        raise ConfigError(f"--dpi must be in [1, {MAX_DPI}], got {dpi}")
    return dpi


def parse_value(text: str) -> Any:
    """A ``--param`` value: YAML (``0.5`` -> float, ``[1, 2]`` -> list, ``true`` -> bool).

    Text that is not valid YAML stays a string; ``1e-4`` becomes a float.
    """
    try:
        value = yaml.safe_load(text) if text.strip() else None
    except yaml.YAMLError:
        return text
    if isinstance(value, str) and _NUMBER.match(value.strip()):
        return float(value)
    return value


def parse_params(items: Iterable[str] | None) -> dict[str, Any]:
    """``["k=v", ...]`` -> ``{"k": parsed v}`` (see :func:`parse_value`); later keys win."""
    params: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not _KEY.match(key):
            raise ConfigError(f"--param {item!r} is not KEY=VALUE (e.g. --param resolution=0.0005)")
        params[key] = parse_value(value)
    return params


def add_param_option(parser: argparse.ArgumentParser, what: str = "plugin") -> None:
    """Add the repeatable ``--param KEY=VALUE`` option."""
    parser.add_argument("--param", "-p", action="append", default=[], metavar="KEY=VALUE",
                        help=f"{what} parameter, repeatable; VALUE is YAML "
                             "(numbers, lists, true/false), e.g. bbox=-63.6,-63.5,44.6,44.7")
