"""vessel-harness: benchmark harness for deep-RL autonomous-vessel navigation agents."""

from __future__ import annotations

from harness.hookspecs import hookimpl

__version__ = "0.1.0"
__all__ = ["__version__", "hookimpl"]
