"""Errors that reach the user as one clear line (the CLI prints them and exits with code 2)."""

from __future__ import annotations

import sys

#: the warnings :func:`warn` printed since the command started (:func:`reset_warnings`)
_WARNED: set[str] = set()


def warn(line: str) -> None:
    """``harness: warning: LINE`` on stderr, once per command however many readers of the
    command meet the same problem (a damaged cell read by the leaderboard and the figures)."""
    if line not in _WARNED:
        _WARNED.add(line)
        print(f"harness: warning: {line}", file=sys.stderr)


def reset_warnings() -> None:
    """Forget the warnings printed so far (the CLI calls it as each command starts)."""
    _WARNED.clear()


class HarnessError(Exception):
    """A problem the user can fix; the message names the problem and the fix."""


class ConfigError(HarnessError, ValueError):
    """Bad parameters, a malformed suite, an out-of-range value."""


class PluginNotFoundError(HarnessError, LookupError):
    """No plugin of that kind and name; the message lists the known names."""


class PluginConflictError(HarnessError):
    """Two plugins of the same kind claim the same name."""


class PluginLoadError(HarnessError):
    """A plugin declared without importing it (:class:`harness.registry.LazyPlugin`) whose
    module fails to import, or whose class is not what the declaration says."""


class MapError(HarnessError, ValueError):
    """A map that cannot be built: bad box, no water, unreadable file."""


class CacheError(HarnessError):
    """A cache file that failed validation (callers rebuild it)."""


class CheckpointError(HarnessError):
    """A checkpoint that cannot be trusted or does not fit the agent."""
