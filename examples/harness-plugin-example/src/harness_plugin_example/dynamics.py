"""``tidal-drift``: the kinematic vessel set by a tidal current (a dynamics plugin).

The action moves the vessel as in the paper's model; on top, a tidal stream of amplitude
``amplitude`` m/s flows towards ``direction`` (degrees clockwise from north), reversing with
the tide: ``u(t) = amplitude * cos(2 pi (t / period + phase))``, ``t`` the seconds since
the plan started. The default period is the principal lunar semi-diurnal tide (M2,
12.42 h). Written only against ``harness.dynamics.Dynamics``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from harness.config import PluginConfig, check_range, configure, hp
from harness.dynamics import ACTION_DIRECTIONS, METRES_PER_DEG, Dynamics

#: the M2 tide's period, seconds
M2_PERIOD = 12.4206 * 3600.0


@dataclass
class TidalDriftConfig(PluginConfig):
    amplitude: float = hp(0.5, "peak tidal stream, m/s")
    direction: float = hp(90.0, "where the flood stream flows to, degrees clockwise from north")
    period: float = hp(M2_PERIOD, "tidal period, seconds (M2: 12.42 h)")
    phase: float = hp(0.0, "tide phase at the start of a plan, in periods (0: peak flood)")

    def __post_init__(self) -> None:
        check_range(None, "amplitude", self.amplitude, 0.0, 5.0)
        check_range(None, "period", self.period, 60.0, 10 * 86_400.0)


class TidalDrift(Dynamics):
    """The kinematic vessel set by a tidal stream that reverses with the tide."""

    name: ClassVar[str] = "tidal-drift"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "control": "direction"}
    Config: ClassVar[type] = TidalDriftConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        self.config = configure(self, "dynamics", args, params)
        self._t = 0.0

    def reset(self, heading: float) -> None:
        self._t = 0.0

    def current(self) -> tuple[float, float]:
        """The stream (east, north) in m/s now."""
        c = self.config
        u = c.amplitude * math.cos(2 * math.pi * (self._t / c.period + c.phase))
        d = math.radians(c.direction)
        return u * math.sin(d), u * math.cos(d)

    def step(self, action: Any) -> tuple[float, float]:
        v = self.velocity
        if self.action_type == "discrete":
            e, n = ACTION_DIRECTIONS[int(action)]
        else:
            e, n = np.clip(np.asarray(action, dtype=float).reshape(2), -1.0, 1.0)
        ce, cn = self.current()
        self._t += self.time_step
        return (float(e) * v + ce * self.time_step / self.metres_per_deg_lon,
                float(n) * v + cn * self.time_step / METRES_PER_DEG)

    def state(self) -> dict[str, float]:
        ce, cn = self.current()
        return {"current_east": ce, "current_north": cn, "t": self._t}
