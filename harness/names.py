"""What a name that becomes part of a results path may be.

Agent names and labels, map labels and plugin names end up in cell folder names
(``cells/<label>__<augmentation>__<map>__s<seed>__<key>``), leaderboard rows and file names, so
they follow one pattern: a letter or digit, then letters, digits and ``_ . + -``. No path
separator (``a/b`` would nest a folder no reader finds), no leading dot (``.``/``..`` escape the
results folder), no NUL or lone surrogate (which no file system path can hold).
"""

from __future__ import annotations

import re

__all__ = ["MAX_NAME_LENGTH", "PATH_NAME_PATTERN", "path_name_problem"]

PATH_NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$"
MAX_NAME_LENGTH = 64


def path_name_problem(value: object) -> str | None:
    """Why ``value`` cannot be part of a results path (``None`` when it can)."""
    if not isinstance(value, str) or not value:
        return f"must be a non-empty string, got {value!r}"
    if len(value) > MAX_NAME_LENGTH:
        return f"{value[:20]!r}... is {len(value)} characters long; at most {MAX_NAME_LENGTH}"
    if not re.fullmatch(PATH_NAME_PATTERN, value):
        return (f"{value!r} cannot name a results folder: start with a letter or digit and use "
                "only letters, digits and _ . + - (no '/', no leading dot)")
    return None
