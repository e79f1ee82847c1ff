"""Vessel dynamics: how an action moves the own vessel (the plugin kind ``dynamics``).

A dynamics plugin (hook ``register_dynamics`` in :mod:`harness.hookspecs`) subclasses
:class:`Dynamics`. ``harness/VesselNav-v0`` takes ``dynamics=NAME`` and ``dynamics_params``;
it calls :meth:`Dynamics.bind` once with its action type, its ``velocity`` (degrees per
axis per step: the kinematic speed), ``time_step`` (seconds per step) and the map's latitude,
:meth:`Dynamics.reset` at the start of every plan with a heading towards the plan's first
waypoint, and :meth:`Dynamics.step` for every action, which returns the move in degrees.

Capabilities: ``action_types`` (as for agents) and ``control``: ``"direction"`` when an
action names a direction of travel (the kinematic model; a heading autopilot), so that the
rotation augmentations (SAR, D4) and the planner-following agents (``greedy``, ``avoid``)
apply; ``"rudder"`` when an action is a rudder command (rotating the map does not rotate a
rudder command: the suite refuses those combinations up front).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from harness.errors import ConfigError

__all__ = ["ACTION_DIRECTIONS", "ACTION_NAMES", "CONTROLS", "Dynamics", "KNOT", "METRES_PER_DEG",
           "heading_of", "make_dynamics"]

#: discrete actions: (east, north) compass directions, clockwise from north; a diagonal
#: move changes longitude and latitude by ``velocity`` each (as in the original)
ACTION_NAMES = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")
ACTION_DIRECTIONS = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)],
                             dtype=np.float64)
#: what an action can command
CONTROLS = ("direction", "rudder")
#: metres per degree of latitude (the env's lon/lat frame, as harness.colregs.to_local)
METRES_PER_DEG = math.radians(1.0) * 6_371_008.8
#: metres per second in one knot (one nautical mile, 1852 m, per hour)
KNOT = 1852.0 / 3600.0


def heading_of(east: float, north: float) -> float:
    """Degrees clockwise from north of the direction ``(east, north)``, in [0, 360)."""
    return math.degrees(math.atan2(east, north)) % 360.0


class Dynamics:
    """How an action moves the own vessel (subclass this; see the module docstring).

    Subclasses set ``name``, ``capabilities`` and usually a ``Config`` dataclass
    (:mod:`harness.config`), and implement :meth:`step`; :meth:`bind`, :meth:`reset` and
    :meth:`state` have defaults for a model without state.
    """

    name: ClassVar[str] = ""
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "control": "direction"}

    action_type: str = "discrete"
    velocity: float = 0.001
    time_step: float = 20.0
    latitude: float = 0.0

    def bind(self, *, action_type: str, velocity: float, time_step: float,
             latitude: float) -> None:
        """The env's action type, speed (degrees per axis per step), seconds per step and
        latitude (for metres per degree of longitude); called once, before any step."""
        self.action_type, self.velocity = action_type, float(velocity)
        self.time_step, self.latitude = float(time_step), float(latitude)

    @property
    def metres_per_deg_lon(self) -> float:
        return METRES_PER_DEG * math.cos(math.radians(self.latitude))

    def action_space(self) -> spaces.Space:
        """``Discrete(8)`` compass directions or ``Box(-1, 1, (2,))`` (east, north) for
        direction control; rudder models override it."""
        if self.action_type == "discrete":
            return spaces.Discrete(len(ACTION_DIRECTIONS))
        return spaces.Box(-1.0, 1.0, (2,), np.float32)

    def action_directions(self) -> np.ndarray | None:
        """``(n, 2)`` (east, north) of each discrete action when actions are directions
        (what ``greedy`` and the rotation augmentations read); else ``None``."""
        if self.capabilities.get("control", "direction") == "direction" and self.action_type == "discrete":
            return ACTION_DIRECTIONS.copy()
        return None

    def reset(self, heading: float) -> None:
        """A new plan starts, the vessel pointing ``heading`` degrees (clockwise from north)."""

    def step(self, action: Any) -> tuple[float, float]:
        """The move ``(dlon, dlat)`` in degrees of one env step under ``action``."""
        raise NotImplementedError

    def state(self) -> dict[str, float]:
        """The model's state for ``info`` and tests (e.g. heading, yaw rate, rudder angle)."""
        return {}

    @property
    def heading(self) -> float | None:
        """The vessel's heading in degrees clockwise from north, ``None`` for a model without."""
        return None


def make_dynamics(dynamics: Any, params: dict[str, Any] | None) -> Dynamics:
    """A :class:`Dynamics` from a plugin name, class or instance (with ``params``)."""
    params = dict(params or {})
    if isinstance(dynamics, Dynamics):
        if params:
            raise ConfigError("dynamics_params were given with a dynamics instance; pass its "
                              "name or class")
        return dynamics
    if isinstance(dynamics, str):
        from harness.registry import get_registry

        return get_registry().create("dynamics", dynamics, **params)
    if isinstance(dynamics, type) and issubclass(dynamics, Dynamics):
        return dynamics(**params)
    raise ConfigError(f"dynamics must be a dynamics plugin name, class or instance, got {dynamics!r}")
