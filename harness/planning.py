"""Path-planning protocol: path planners, simplifiers and the intermediate-goal rule.

Coordinates are lon/lat degrees; paths are ``(N, 2)`` float arrays of ``[lon, lat]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from harness.maps import GeoMap


@dataclass(frozen=True)
class PlanResult:
    """The outcome of a path query. ``reachable=False`` is an ordinary result, not an error:
    callers (environments, the CLI) decide what to do, with ``reason`` saying why."""

    path: np.ndarray  # (N, 2) lon/lat, first = start, last = goal; empty when unreachable
    reachable: bool
    reason: str = ""
    length_deg: float = float("nan")
    meta: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def unreachable(cls, reason: str) -> PlanResult:
        return cls(np.zeros((0, 2)), False, reason)


class PathPlanner:
    """Base class of path-planner plugins.

    ``__init__`` takes the planner's parameters (keywords). :meth:`prepare` builds what
    the planner needs for one map (graph, tables; may use the disk cache) and is called
    once per map; :meth:`plan` answers one query and must be cheap.
    """

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {}

    def prepare(self, geomap: GeoMap) -> PathPlanner:
        raise NotImplementedError

    def plan(self, start: tuple[float, float], goal: tuple[float, float]) -> PlanResult:
        raise NotImplementedError


class Simplifier:
    """Base class of path-simplifier plugins: keep a subsequence of a path."""

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {}

    def simplify(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        """Return the kept points (a subsequence of ``path``, same first and last)."""
        return path[self.keep_indices(path, geomap)]

    def keep_indices(self, path: np.ndarray, geomap: GeoMap | None = None) -> np.ndarray:
        raise NotImplementedError
