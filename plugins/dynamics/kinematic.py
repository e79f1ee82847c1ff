"""``kinematic`` — the paper's vessel: an action sets the velocity for one step.

Discrete actions are the 8 compass moves of ``velocity`` degrees per axis (a diagonal move
changes longitude and latitude by ``velocity`` each, as in the original); continuous actions
``(east, north)`` in [-1, 1]² scale ``velocity``. No state. ``harness/VesselNav-v0`` uses it
by default, through its own identical fast path, so results with it are today's results.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, configure
from harness.dynamics import ACTION_DIRECTIONS, Dynamics


@dataclass
class KinematicConfig(PluginConfig):
    """No parameters: the env's velocity and action type are all it needs."""


class Kinematic(Dynamics):
    """Velocity control: the action is the step's move (the paper's model)."""

    name: ClassVar[str] = "kinematic"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "control": "direction"}
    Config: ClassVar[type] = KinematicConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        self.config = configure(self, "dynamics", args, params)

    def step(self, action: Any) -> tuple[float, float]:
        v = self.velocity
        if self.action_type == "discrete":
            e, n = ACTION_DIRECTIONS[int(action)]
            return float(e) * v, float(n) * v
        a = np.clip(np.asarray(action, dtype=float).reshape(2), -1.0, 1.0)
        return float(a[0]) * v, float(a[1]) * v
