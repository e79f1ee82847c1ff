"""Errors that reach the user as one clear line (the CLI prints them and exits with code 2)."""

from __future__ import annotations


class HarnessError(Exception):
    """A problem the user can fix; the message names the problem and the fix."""


class ConfigError(HarnessError, ValueError):
    """Bad parameters, a malformed suite, an out-of-range value."""


class PluginNotFoundError(HarnessError, LookupError):
    """No plugin of that kind and name; the message lists the known names."""


class PluginConflictError(HarnessError):
    """Two plugins of the same kind claim the same name."""


class MapError(HarnessError, ValueError):
    """A map that cannot be built: bad box, no water, unreadable file."""


class CacheError(HarnessError):
    """A cache file that failed validation (callers rebuild it)."""


class CheckpointError(HarnessError):
    """A checkpoint that cannot be trusted or does not fit the agent."""
