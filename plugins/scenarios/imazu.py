"""``imazu``: the 22 Imazu encounter situations (one to three target ships).

Geometry (Imazu 1987, as specified by Sawada et al. 2021, J. Mar. Sci. Technol., and
implemented in TUD_RL's ``FossenImazu`` environment): the own ship sails north; every target
ship is on a collision course with it: all vessels reach the same point, the CPA, after the
same time ``TCPA``. The own ship starts ``TCPA`` before the CPA and its goal lies as far
beyond it, on a straight plan through the CPA. A target is given by its course; targets being overtaken (course 000 in cases 3,
7, 15, 17, 20, 22) sail slower than the own ship (``overtaken_speed`` of its speed), the
others at its speed. Cases 1 – 4 have one target, 5 – 12 two, 13 – 22 three. In this
formulation cases 5 and 8 (and 15 and 22) have the same courses and so coincide; they are
kept so that case numbers match the literature.

Scale: the own ship sails ``speed_kn`` (one env step north per ``time_step`` that the env
derives from it); ``tcpa_steps`` env steps to the CPA (default 12: ~1.3 km at the default
velocity, so that targets come into the 51 x 51 view several steps before the CPA). The
whole picture is turned by ``course`` (the own ship's course) and centred on ``center``
(default: the map's centre); on a map with land every vessel's track must stay on water.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, check_range, configure, hp
from harness.dynamics import KNOT, METRES_PER_DEG
from harness.errors import ConfigError
from harness.scenarios import Scenario, ScenarioSet, TargetShip, offset_lonlat

#: case -> target courses (degrees clockwise from north, the own ship sailing 000); a course
#: of 000 is a target being overtaken (sailing at ``overtaken_speed``)
IMAZU_CASES: dict[int, tuple[float, ...]] = {
    1: (180,), 2: (270,), 3: (0,), 4: (45,),
    5: (180, 270), 6: (350, 315), 7: (0, 315), 8: (180, 270), 9: (330, 270),
    10: (270, 15), 11: (90, 330), 12: (315, 350),
    13: (180, 10, 45), 14: (350, 315, 270), 15: (0, 315, 270), 16: (45, 90, 270),
    17: (0, 10, 315), 18: (225, 345, 330), 19: (15, 345, 225), 20: (0, 345, 270),
    21: (345, 15, 270), 22: (0, 315, 270),
}
#: the default env velocity (degrees of latitude per step) the step counts refer to
VELOCITY = 0.001


@dataclass
class ImazuConfig(PluginConfig):
    """``imazu``'s parameters: which cases, where, how fast and at what scale."""

    cases: Any = hp(None, "case numbers 1-22 to build (default all 22)")
    map: str = hp("open-water", "the map the situations are placed on")
    map_params: Any = hp(None, "the map's parameters")
    center: Any = hp(None, "lon,lat of the CPA (default: the map's centre)")
    course: float = hp(0.0, "the own ship's course, degrees clockwise from north")
    speed_kn: float = hp(10.0, "the own ship's speed, knots (sets the env's time step)")
    overtaken_speed: float = hp(0.5, "speed of a target being overtaken, as a fraction of own")
    tcpa_steps: int = hp(12, "env steps from the start to the CPA")
    time_limit: float = hp(2.0, "time limit, in multiples of the straight passage's time (2 x TCPA)")

    def __post_init__(self) -> None:
        cases = list(IMAZU_CASES) if self.cases is None else self.cases
        if isinstance(cases, (int, str)):
            cases = [cases]
        try:
            self.cases = [int(c) for c in cases]
        except (TypeError, ValueError):
            raise ConfigError(f"scenario 'imazu': cases must be numbers 1-22, got {cases!r}") from None
        bad = [c for c in self.cases if c not in IMAZU_CASES]
        if bad or not self.cases:
            raise ConfigError(f"scenario 'imazu': cases must be numbers 1-22, got {cases!r}")
        check_range("scenario 'imazu'", "speed_kn", float(self.speed_kn), 0.0, 60.0, lo_open=True)
        check_range("scenario 'imazu'", "overtaken_speed", float(self.overtaken_speed), 0.0, 1.0,
                    lo_open=True)
        check_range("scenario 'imazu'", "tcpa_steps", int(self.tcpa_steps), 3, 500)
        check_range("scenario 'imazu'", "time_limit", float(self.time_limit), 1.0, 20.0)
        if self.center is not None:
            try:
                lon, lat = (float(v) for v in (self.center.split(",") if isinstance(self.center, str)
                                               else self.center))
            except (TypeError, ValueError):
                raise ConfigError(f"scenario 'imazu': center must be lon,lat, got "
                                  f"{self.center!r}") from None
            self.center = (lon, lat)
        if self.map_params is not None and not isinstance(self.map_params, dict):
            raise ConfigError(f"scenario 'imazu': map_params must be a mapping, got {self.map_params!r}")


def _kind(courses: tuple[float, ...]) -> str:
    """What the case is for the own ship, by COLREG rules 13 - 15 (each target once)."""
    from harness.colregs import classify_encounter

    out = []
    for c in courses:
        # the target's position and velocity at TCPA 100 s before a common CPA (metres)
        r = math.radians(c)
        v_t = np.array([math.sin(r), math.cos(r)]) * (0.5 if c == 0 else 1.0)
        enc = classify_encounter(np.array([0.0, -100.0]), np.array([0.0, 1.0]), -v_t * 100.0,
                                 v_t, domain=50.0, horizon=1000.0)
        out.append(f"{enc.kind} ({enc.role})" if enc.kind == "crossing" else enc.kind)
    return " + ".join(out)


class Imazu(ScenarioSet):
    """The 22 Imazu encounter situations (1-3 target ships) on open water or a harbour."""

    name: ClassVar[str] = "imazu"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}
    Config: ClassVar[type] = ImazuConfig

    def __init__(self, *args: Any, **params: Any):
        self.config = configure(self, "scenario", args, params)

    def build(self) -> list[Scenario]:
        from harness.maps import load_map

        c = self.config
        geomap = load_map(c.map, **(c.map_params or {}))
        lon_min, lon_max, lat_min, lat_max = geomap.bbox
        cx, cy = c.center if c.center is not None else ((lon_min + lon_max) / 2,
                                                        (lat_min + lat_max) / 2)
        v_own = float(c.speed_kn) * KNOT
        time_step = VELOCITY * METRES_PER_DEG / v_own
        tcpa = int(c.tcpa_steps) * time_step
        turn = float(c.course)

        def at(dist_m: float, bearing: float) -> tuple[float, float]:
            b = math.radians(bearing)
            return offset_lonlat(cx, cy, dist_m * math.sin(b), dist_m * math.cos(b))

        origin = at(-v_own * tcpa, turn)
        goal = at(v_own * tcpa, turn)
        out = []
        for case in c.cases:
            courses = IMAZU_CASES[case]
            targets = []
            for i, rel in enumerate(courses):
                speed = float(c.speed_kn) * (float(c.overtaken_speed) if rel == 0 else 1.0)
                course = (rel + turn) % 360.0
                targets.append(TargetShip(start=at(-speed * KNOT * tcpa, course), course=course,
                                          speed_kn=speed, mmsi=990_000_000 + case * 10 + i))
            sc = Scenario(name=f"imazu-{case:02d}", origin=origin, goal=goal,
                          targets=tuple(targets), time_limit_s=float(c.time_limit) * 2 * tcpa,
                          own_speed_kn=float(c.speed_kn), map=c.map,
                          map_params=dict(c.map_params or {}), kind=_kind(courses),
                          path=(origin, goal))
            _check_on_water(sc, geomap, time_step)
            out.append(sc)
        return out


def _check_on_water(sc: Scenario, geomap: Any, time_step: float) -> None:
    """Every vessel's track (the own ship's straight line to the goal; each target's track
    over the time limit) lies on the map's water."""
    t = np.arange(0.0, sc.time_limit_s + time_step, time_step)
    own = np.linspace(sc.origin, sc.goal, 50)
    for who, pts in [("the own ship's line to its goal", own),
                     *[(f"target {i}", tgt.positions(t[: len(t) // 2 + 1]))
                       for i, tgt in enumerate(sc.targets)]]:
        inside = geomap.contains(pts[:, 0], pts[:, 1])
        land = np.zeros(len(pts), bool)
        land[inside] = geomap.is_land(pts[inside, 0], pts[inside, 1])
        if (~inside).any() or land.any():
            k = int(np.flatnonzero(~inside | land)[0])
            what = "leaves the map" if not inside[k] else "crosses land"
            raise ConfigError(
                f"scenario {sc.name!r}: {who} {what} at ({pts[k, 0]:.5f}, {pts[k, 1]:.5f}) on map "
                f"{geomap.name!r}; choose another center or course (or a smaller tcpa_steps)")
