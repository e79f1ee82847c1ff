"""Deprecated: the agent API moved to :mod:`harness.agents` (vessel-harness 0.2).

Plugins written against 0.1 imported ``from harness.agent import AgentConfig, BaseAgent, ...``;
those imports keep working for one release, with a :class:`DeprecationWarning` naming the new
module. Write ``from harness.agents import ...`` instead.
"""

from __future__ import annotations

import warnings
from typing import Any


def __getattr__(name: str) -> Any:
    import harness.agents as agents

    if name.startswith("__"):
        raise AttributeError(name)
    warnings.warn("harness.agent is deprecated; import from harness.agents instead",
                  DeprecationWarning, stacklevel=2)
    try:
        return getattr(agents, name)
    except AttributeError:
        raise AttributeError(f"module 'harness.agent' has no attribute {name!r} "
                             "(it moved to harness.agents)") from None
