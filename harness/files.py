"""Reading files the user names, in bounded time and memory.

Every reader of a user-named file (suite files, claims files, AIS logs, result and suite
records of a results folder, map images) goes through :func:`check_input_file` before it
opens anything: a path that is missing, a folder, or not a regular file (a FIFO would block
the reader forever, ``/dev/zero`` never ends, a socket cannot be read) is one
:class:`~harness.errors.ConfigError` naming it, and so is a file over the reader's size
limit. Symbolic links are followed, so a ``result.json`` linked to ``/dev/zero`` is refused
as ``/dev/zero`` is. :func:`read_bounded` then reads at most ``limit + 1`` bytes, so a file
that grows (or lies about its size, as ``/proc`` files do) past the limit is refused too.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import Any

from harness.errors import ConfigError

__all__ = ["check_input_file", "env_limit", "read_bounded", "read_json"]


def env_limit(env_var: str, default: int) -> int:
    """``default``, or the positive integer in environment variable ``env_var``."""
    raw = os.environ.get(env_var)
    if raw is None or not raw.strip():
        return default
    try:
        value = int(raw)
    except ValueError:
        raise ConfigError(f"{env_var} must be an integer, got {raw!r}") from None
    if value < 1:
        raise ConfigError(f"{env_var} must be at least 1, got {value}")
    return value


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def check_input_file(path: str | os.PathLike[str], what: str, limit: int | None = None,
                     raise_with: str | None = None) -> int:
    """The size of regular file ``path``; :class:`ConfigError` (``"{what} {path} ..."``) when
    it is missing, unreadable, not a regular file or larger than ``limit`` bytes
    (``raise_with``: how to raise the limit, named in the message)."""
    try:
        st = os.stat(path)  # follows links: a link to /dev/zero is /dev/zero
    except FileNotFoundError:
        raise ConfigError(f"{what} {path} not found") from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        reason = getattr(exc, "strerror", None) or exc
        raise ConfigError(f"cannot read {what} {path}: {reason}") from None
    if not stat.S_ISREG(st.st_mode):
        raise ConfigError(f"{what} {path} is {_kind(st.st_mode)}, not a regular file; "
                          "give the path of a file")
    if limit is not None and st.st_size > limit:
        more = f" ({raise_with} raises it)" if raise_with else ""
        raise ConfigError(f"{what} {path} is {st.st_size:,} bytes, more than the limit of "
                          f"{limit:,}{more}")
    return st.st_size


def read_bounded(path: str | os.PathLike[str], limit: int, what: str,
                 raise_with: str | None = None) -> bytes:
    """The bytes of regular file ``path`` (:func:`check_input_file`), reading at most
    ``limit + 1`` of them."""
    check_input_file(path, what, limit, raise_with)
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    if len(data) > limit:
        more = f" ({raise_with} raises it)" if raise_with else ""
        raise ConfigError(f"{what} {path} is more than the limit of {limit:,} bytes{more}")
    return data


def read_json(path: str | Path, limit: int, what: str) -> Any:
    """The JSON value of file ``path`` (at most ``limit`` bytes); :class:`ConfigError` for a
    file that is not one, too large, not UTF-8 JSON or nested too deeply for the parser
    (a RecursionError, never a crash: the C parser counts its depth)."""
    data = read_bounded(path, limit, what)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{what} {path} is not UTF-8 text (byte {exc.start})") from None
    try:
        return json.loads(text)
    except RecursionError:
        raise ConfigError(f"{what} {path} is nested too deeply to read") from None
    except ValueError as exc:
        raise ConfigError(f"{what} {path} is not valid JSON ({exc})") from None
