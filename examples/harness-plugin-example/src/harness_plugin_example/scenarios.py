"""``near-head-on``: head-on encounters at several lateral offsets (a scenario-set plugin).

The own ship sails north on open water; one target comes the opposite way on a parallel
course ``offset`` metres to starboard (positive) or port (negative) of the own ship's line,
both at ``speed_kn``, meeting after ``tcpa_s`` seconds. Offset 0 is COLREG rule 14's
head-on collision course; small offsets are the "nearly reciprocal" cases where rule 14
still applies. Written only against ``harness.scenarios``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from harness.config import PluginConfig, check_range, configure, hp
from harness.errors import ConfigError
from harness.scenarios import KNOT, Scenario, ScenarioSet, TargetShip, offset_lonlat

#: the meeting point: the centre of the built-in ``open-water`` map
CENTRE = (-63.5, 44.3)


@dataclass
class NearHeadOnConfig(PluginConfig):
    offsets: Any = hp([-150.0, -50.0, 0.0, 50.0, 150.0], "target's lateral offsets, metres")
    speed_kn: float = hp(10.0, "the own ship's and the target's speed, knots")
    tcpa_s: float = hp(260.0, "seconds from the start to the meeting")

    def __post_init__(self) -> None:
        check_range(None, "speed_kn", float(self.speed_kn), 0.0, 60.0, lo_open=True)
        check_range(None, "tcpa_s", float(self.tcpa_s), 0.0, 3600.0, lo_open=True)
        try:
            self.offsets = [float(o) for o in self.offsets]
        except (TypeError, ValueError):
            raise ConfigError(f"offsets must be numbers (metres), got {self.offsets!r}") from None
        if not self.offsets or any(abs(o) > 1000.0 for o in self.offsets):
            raise ConfigError(f"offsets must be 1+ values within 1,000 m, got {self.offsets!r}")


class NearHeadOn(ScenarioSet):
    """Head-on encounters with the target offset to either side of the own ship's line."""

    name: ClassVar[str] = "near-head-on"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}
    Config: ClassVar[type] = NearHeadOnConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        self.config = configure(self, "scenario", args, params)

    def build(self) -> list[Scenario]:
        c = self.config
        dist = float(c.speed_kn) * KNOT * float(c.tcpa_s)
        origin = offset_lonlat(*CENTRE, 0.0, -dist)
        goal = offset_lonlat(*CENTRE, 0.0, dist)
        return [Scenario(name=f"near-head-on{o:+g}m", origin=origin, goal=goal,
                         targets=(TargetShip(start=offset_lonlat(*CENTRE, o, dist), course=180.0,
                                             speed_kn=float(c.speed_kn)),),
                         time_limit_s=4 * float(c.tcpa_s), own_speed_kn=float(c.speed_kn),
                         map="open-water", kind=f"head-on, offset {o:+g} m", path=(origin, goal))
                for o in c.offsets]
