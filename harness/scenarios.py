"""Encounter scenarios: fixed test situations (the plugin kind ``scenario``).

A scenario fixes everything a random plan draws: the map (or open water), the own vessel's
origin, goal and speed, the other vessels' initial states and behaviour (a straight line, a
scripted turn, or a replayed track) and the time limit. A *scenario set* plugin (hook
``register_scenarios`` in :mod:`harness.hookspecs`) subclasses :class:`ScenarioSet` and
returns its scenarios from :meth:`ScenarioSet.build`; built-ins are ``imazu`` (the 22
Imazu encounter situations) and ``ais-encounters`` (close-quarters situations mined from an
AIS file). A suite's ``test_maps`` entry may name a scenario set instead of a map: each
scenario is then one evaluation plan of :class:`harness.envs.nav.scenarios.ScenarioEnv`,
and the cell's ``result.json`` gives each scenario's outcome and collision-risk metrics
(docs/environments.md, "Scenarios").

Units: positions are ``(lon, lat)`` degrees, courses degrees clockwise from north, speeds
knots, times seconds. The own vessel's speed is what the env's kinematic step gives
(``velocity`` degrees of latitude per step): a scenario with ``own_speed_kn`` sets the
env's ``time_step`` so that one step north takes the own vessel ``own_speed_kn`` forward,
and the other vessels' tracks are sampled on that clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from harness.dynamics import KNOT, METRES_PER_DEG
from harness.errors import ConfigError

__all__ = [
    "TargetShip", "Scenario", "ScenarioSet", "scenario_time_step", "target_tracks",
    "load_scenarios", "is_scenario_set", "offset_lonlat",
]

#: most vessels a scenario may hold (a replayed AIS encounter keeps at most this many)
MAX_TARGETS = 64


def offset_lonlat(lon: float, lat: float, east_m: float, north_m: float) -> tuple[float, float]:
    """The point ``east_m`` / ``north_m`` metres from ``(lon, lat)`` (local flat frame, as
    :func:`harness.colregs.to_local`)."""
    return (lon + east_m / (METRES_PER_DEG * math.cos(math.radians(lat))),
            lat + north_m / METRES_PER_DEG)


@dataclass(frozen=True)
class TargetShip:
    """Another vessel of a scenario: where it is at time 0 and how it moves.

    ``behaviour``: ``"straight"`` (``course`` and ``speed_kn`` for the whole scenario),
    ``"turn"`` (straight, then from ``turn_at_s`` on course ``turn_to``) or ``"track"``
    (``track``: ``(T, 2)`` lon/lat positions at times ``track_times``, seconds, interpolated
    and held still after the last one).
    """

    start: tuple[float, float]
    course: float = 0.0
    speed_kn: float = 10.0
    behaviour: str = "straight"
    turn_at_s: float | None = None
    turn_to: float | None = None
    track: np.ndarray | None = field(default=None, compare=False, repr=False)
    track_times: np.ndarray | None = field(default=None, compare=False, repr=False)
    mmsi: int = 0

    def check(self, where: str) -> None:
        if self.behaviour not in ("straight", "turn", "track"):
            raise ConfigError(f"{where}: behaviour must be 'straight', 'turn' or 'track', got "
                              f"{self.behaviour!r}")
        if not all(math.isfinite(float(v)) for v in self.start):
            raise ConfigError(f"{where}: start must be a finite (lon, lat), got {self.start!r}")
        if self.behaviour != "track" and not (0.0 <= float(self.speed_kn) <= 60.0):
            raise ConfigError(f"{where}: speed_kn must be in [0, 60] knots, got {self.speed_kn!r}")
        if self.behaviour == "turn" and (self.turn_at_s is None or self.turn_to is None
                                         or not float(self.turn_at_s) >= 0):
            raise ConfigError(f"{where}: behaviour 'turn' needs turn_at_s >= 0 and turn_to "
                              "(degrees)")
        if self.behaviour == "track":
            tr = None if self.track is None else np.asarray(self.track, float)
            tt = None if self.track_times is None else np.asarray(self.track_times, float)
            if (tr is None or tt is None or tr.ndim != 2 or tr.shape[1] != 2 or len(tr) < 2
                    or tt.shape != (len(tr),) or not np.isfinite(tr).all()
                    or not np.isfinite(tt).all() or (np.diff(tt) <= 0).any()):
                raise ConfigError(f"{where}: behaviour 'track' needs track (T >= 2 lon/lat "
                                  "rows) and increasing track_times (T seconds)")

    def positions(self, times: np.ndarray) -> np.ndarray:
        """``(len(times), 2)`` lon/lat at ``times`` (seconds from the scenario's start)."""
        t = np.asarray(times, float)
        if self.behaviour == "track":
            tr = np.asarray(self.track, float)
            tt = np.asarray(self.track_times, float)
            return np.column_stack([np.interp(t, tt, tr[:, 0]), np.interp(t, tt, tr[:, 1])])
        lon0, lat0 = float(self.start[0]), float(self.start[1])
        v = float(self.speed_kn) * KNOT
        c = math.radians(float(self.course))
        if self.behaviour == "straight":
            east, north = v * t * math.sin(c), v * t * math.cos(c)
        else:
            t1 = float(self.turn_at_s)
            c2 = math.radians(float(self.turn_to))
            a, b = np.minimum(t, t1), np.maximum(t - t1, 0.0)
            east = v * (a * math.sin(c) + b * math.sin(c2))
            north = v * (a * math.cos(c) + b * math.cos(c2))
        m_lon = METRES_PER_DEG * math.cos(math.radians(lat0))
        return np.column_stack([lon0 + east / m_lon, lat0 + north / METRES_PER_DEG])


@dataclass(frozen=True)
class Scenario:
    """One test situation (see the module docstring); ``kind`` says what it is, e.g.
    ``"head-on"`` or ``"crossing + overtaking"``; ``path`` is the own vessel's plan."""

    name: str
    origin: tuple[float, float]
    goal: tuple[float, float]
    targets: tuple[TargetShip, ...]
    time_limit_s: float
    own_speed_kn: float = 10.0
    map: str = "open-water"
    map_params: dict[str, Any] = field(default_factory=dict)
    kind: str = ""
    #: the own vessel's plan: lon/lat waypoints from origin to goal (``None``: the env's
    #: planner and simplifier plan it on the scenario's map)
    path: tuple[tuple[float, float], ...] | None = None

    def check(self) -> None:
        where = f"scenario {self.name!r}"
        if not self.name or not isinstance(self.name, str):
            raise ConfigError(f"a scenario needs a non-empty name, got {self.name!r}")
        for label, p in (("origin", self.origin), ("goal", self.goal)):
            if len(p) != 2 or not all(math.isfinite(float(v)) for v in p):
                raise ConfigError(f"{where}: {label} must be a finite (lon, lat), got {p!r}")
        if not (0.0 < float(self.own_speed_kn) <= 60.0):
            raise ConfigError(f"{where}: own_speed_kn must be in (0, 60] knots, got "
                              f"{self.own_speed_kn!r}")
        if not (float(self.time_limit_s) > 0 and math.isfinite(float(self.time_limit_s))):
            raise ConfigError(f"{where}: time_limit_s must be > 0 seconds, got {self.time_limit_s!r}")
        if len(self.targets) > MAX_TARGETS:
            raise ConfigError(f"{where}: {len(self.targets)} target vessels, more than "
                              f"{MAX_TARGETS}")
        for i, t in enumerate(self.targets):
            t.check(f"{where}, target {i}")
        if self.path is not None:
            p = np.asarray(self.path, float)
            if (p.ndim != 2 or p.shape[1] != 2 or len(p) < 2 or not np.isfinite(p).all()
                    or not np.allclose(p[0], self.origin) or not np.allclose(p[-1], self.goal)):
                raise ConfigError(f"{where}: path must be >= 2 finite lon/lat waypoints from "
                                  "origin to goal (or None: the planner plans it)")

    def summary(self) -> dict[str, Any]:
        """What ``result.json`` records about the scenario itself."""
        return {"name": self.name, "kind": self.kind, "targets": len(self.targets),
                "origin": [round(float(v), 6) for v in self.origin],
                "goal": [round(float(v), 6) for v in self.goal],
                "own_speed_kn": float(self.own_speed_kn), "time_limit_s": float(self.time_limit_s)}


def scenario_time_step(scenario: Scenario, velocity: float) -> float:
    """Seconds per env step that make one kinematic step north (``velocity`` degrees of
    latitude) the own vessel's ``own_speed_kn``."""
    return velocity * METRES_PER_DEG / (float(scenario.own_speed_kn) * KNOT)


def target_tracks(scenario: Scenario, time_step: float) -> Any:
    """The scenario's target vessels as :class:`harness.ais.Tracks` on a clock of
    ``time_step`` seconds (step 0 = the scenario's start), covering its time limit and one
    step more."""
    from harness.ais.tracks import Tracks

    n = int(math.ceil(float(scenario.time_limit_s) / time_step)) + 2
    times = np.arange(n) * time_step
    if not scenario.targets:
        raise ConfigError(f"scenario {scenario.name!r} has no target vessel; a scenario is an "
                          "encounter (use a plain map for plans without traffic)")
    pos = [t.positions(times) for t in scenario.targets]
    k = len(pos)
    mmsi = np.array([t.mmsi or 900_000_001 + i for i, t in enumerate(scenario.targets)], np.int64)
    return Tracks(time_step=float(time_step), t0=0.0, mmsi=mmsi,
                  start=np.zeros(k, np.int64), length=np.full(k, n, np.int64),
                  offset=np.arange(k, dtype=np.int64) * n,
                  lonlat=np.concatenate(pos).astype(np.float64),
                  source=f"scenario {scenario.name}", synthetic=True)


class ScenarioSet:
    """Base class of scenario-set plugins.

    Subclasses set ``name``, ``capabilities = {"env_kind": "nav"}``, declare parameters as a
    ``Config`` dataclass (:mod:`harness.config`) and implement :meth:`build`, which returns
    the scenarios in a fixed order (the same parameters give the same list).
    """

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}

    def build(self) -> list[Scenario]:
        raise NotImplementedError


def is_scenario_set(name: str) -> bool:
    """Whether ``name`` is a registered scenario set (and not a map)."""
    from harness.registry import get_registry

    reg = get_registry()
    return name in reg.names("scenario") and name not in reg.names("map")


def load_scenarios(name: str, **params: Any) -> list[Scenario]:
    """The checked scenarios of the scenario set ``name`` built with ``params``."""
    from harness.registry import get_registry

    cls = get_registry().get("scenario", name)
    scenarios = cls(**params).build()
    if not scenarios:
        raise ConfigError(f"scenario set {name!r} gave no scenario; check its parameters "
                          f"(harness list --params {name})")
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ConfigError(f"scenario set {name!r} gave scenarios with the same name: "
                          f"{sorted({n for n in names if names.count(n) > 1})}")
    for s in scenarios:
        s.check()
    return scenarios
