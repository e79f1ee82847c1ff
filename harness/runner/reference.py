"""Committed reference results are only read: a folder holding a ``.reference`` file, and
everything below it at any depth, is never written by any command.

:func:`refuse_reference` is the one check; every writer calls it with the path it is about to
write (``harness run --out``, ``harness plot --out``, ``harness report --out``, ``harness
leaderboard --write``, and the command line for every ``--out`` of every command), so an
explicit ``--out results/reference/X/cells/sub`` or ``--out X/report.html`` is refused as
``results/reference/X`` itself is.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from harness.errors import ConfigError

__all__ = ["REFERENCE_MARKER", "reference_folder", "refuse_reference"]

#: a file of this name marks a folder of committed reference results: no command writes there
REFERENCE_MARKER = ".reference"


def reference_folder(path: str | os.PathLike[str]) -> Path | None:
    """The marked reference folder ``path`` is (or lies in, at any depth), else ``None``.

    Both the path as written (made absolute) and with symbolic links resolved are checked, so
    neither ``X/cells/../cells/c`` nor a link into ``X`` gets past."""
    p = Path(path)
    candidates = [Path(os.path.abspath(p))]
    with contextlib.suppress(OSError, RuntimeError, ValueError):  # a link loop, a NUL byte
        candidates.append(p.resolve())
    for cand in candidates:
        for folder in [cand, *cand.parents]:
            try:
                if (folder / REFERENCE_MARKER).is_file():
                    return folder
            except (OSError, ValueError):
                continue
    return None


def refuse_reference(path: str | os.PathLike[str], option: str = "--out", *,
                     fix: str | None = None) -> None:
    """:class:`ConfigError` when ``path`` is inside a committed reference folder; the message
    says to write elsewhere with ``option`` (or says ``fix``)."""
    folder = reference_folder(path)
    if folder is not None:
        inside = "" if Path(os.path.abspath(path)) == folder else f" ({path} is inside it)"
        raise ConfigError(f"{folder} holds committed reference results ({REFERENCE_MARKER}) and is "
                          f"never written{inside}; "
                          + (fix or f"write elsewhere with {option}"))
