"""``nomoto`` and ``nomoto-rudder`` — first-order steering dynamics (Nomoto et al. 1957).

The yaw rate ``r`` follows the rudder angle ``δ`` as ``T ṙ + r = K δ``; the heading ``ψ``
integrates ``r``; the vessel sails at a constant speed ``u`` along its heading. The rudder
moves towards its command at most ``rudder_rate`` degrees per second and never beyond
``rudder_max``. Each env step (``time_step`` seconds) is integrated in sub-steps of at most
``substep`` seconds, each exact for the yaw rate (the rudder angle held at the sub-step's
mean) and for the arc sailed at the sub-step's mean yaw rate. The autopilot's damping term
acts on the yaw rate at the end of the sub-step (solved for: an implicit step), which keeps
it stable at any sub-step length (an explicit one needs sub-steps under T / (K Kd): 15 per
20-s step for the small vessel).

* ``nomoto`` (``control: direction``): an action is the heading to steer, like a kinematic
  action's direction (discrete: the 8 compass directions; continuous: ``(east, north)``),
  and a PD autopilot turns the rudder, ``δ = Kp (ψ_d − ψ) − Kd r`` with the gains that give
  the closed loop a natural frequency ``autopilot_wn`` and damping ``autopilot_zeta``
  (Fossen 2011, §15.2: ``Kp = wn² T / K``, ``Kd = (2 ζ wn T − 1) / K``). ``greedy``,
  ``avoid`` and SAR work unchanged; the vessel just cannot turn on the spot.
* ``nomoto-rudder`` (``control: rudder``): an action is the rudder command (discrete: 5
  commands, hard port, half port, midships, half starboard, hard starboard; continuous: one
  value in [-1, 1] × ``rudder_max``). The view shows the heading (``HEADING`` pixels ahead of
  the vessel), since a rudder command means nothing without it.

Vessels (``vessel``):

* ``large`` — the Mariner-class cargo ship (L = 160.9 m, U = 7.7 m/s): K = 0.185 1/s,
  T = T1 + T2 − T3 = 118 + 7.8 − 18.5 = 107.3 s from its second-order Nomoto constants, rudder
  limits 40° and 5°/s (Fossen's Marine Systems Simulator, ``exNomoto.m`` and ``mariner.m``;
  Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion Control*, §7.2).
* ``small`` — the same hull scaled to L = 20 m at 5 m/s with Nomoto's non-dimensional
  constants held (K' = K L / U = 3.86, T' = T U / L = 5.15): K = 0.965 1/s, T = 20.6 s;
  rudder limits 35° and 10°/s (assumed: typical small-craft steering gear, not from a
  measured vessel).

The linear model overstates turning at large rudder angles (its steady radius at 40°,
u / (K δ), is 0.37 L for the Mariner; real ships turn in a few lengths): lower ``rudder_max``
for more realistic circles.

Speed: constant (the service speed ``speed``) unless ``nomoto-rudder`` has
``speed_control``: then an action also commands the speed, which moves towards it at most
``accel`` m/s² (small 0.2, large 0.02: assumed, not measured; the Mariner would take ~6 min
from rest to its 7.7 m/s). Discrete actions are the 5 rudder commands × 3 speeds (half,
three quarters, full: action ``i`` is rudder ``i % 5`` at speed ``i // 5``); continuous
actions are ``(rudder, speed)`` with speed -1 .. 1 mapped to half .. full speed. Turning
does not slow the vessel (the first-order model has no surge-yaw coupling).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from harness.config import PluginConfig, check_range, configure, hp
from harness.dynamics import ACTION_DIRECTIONS, KNOT, METRES_PER_DEG, Dynamics
from harness.errors import ConfigError

#: K (1/s), T (s), rudder_max (deg), rudder_rate (deg/s), autopilot natural frequency (rad/s)
VESSELS = {
    "large": {"K": 0.185, "T": 107.3, "rudder_max": 40.0, "rudder_rate": 5.0, "wn": 0.05,
              "accel": 0.02},
    "small": {"K": 0.965, "T": 20.6, "rudder_max": 35.0, "rudder_rate": 10.0, "wn": 0.2,
              "accel": 0.2},
}
#: the speed commands of ``nomoto-rudder`` with ``speed_control`` (fractions of the service
#: speed): discrete actions cross the rudder commands with these three
SPEED_LEVELS = np.array([0.5, 0.75, 1.0])
#: the slowest continuous speed command, as a fraction of the service speed
MIN_SPEED = 0.5
#: the discrete rudder commands of ``nomoto-rudder``, as fractions of rudder_max
RUDDER_COMMANDS = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
#: the heading (radians) of each discrete direction action
_HEADINGS = tuple(math.atan2(float(e), float(n)) for e, n in ACTION_DIRECTIONS)


@dataclass
class NomotoConfig(PluginConfig):
    vessel: str = hp("small", "vessel preset: 'small' (20 m) or 'large' (Mariner cargo ship, 161 m)")
    K: float = hp(0.0, "Nomoto gain K, 1/s (0: the preset's)")
    T: float = hp(0.0, "Nomoto time constant T, s (0: the preset's)")
    rudder_max: float = hp(0.0, "largest rudder angle, degrees (0: the preset's)")
    rudder_rate: float = hp(0.0, "largest rudder rate, degrees per second (0: the preset's)")
    speed: float = hp(0.0, "speed through the water, knots (0: the env's kinematic speed, velocity degrees of latitude per time_step)")
    substep: float = hp(4.0, "longest integration sub-step, seconds")
    autopilot_wn: float = hp(0.0, "heading autopilot's natural frequency, rad/s (0: the preset's)")
    autopilot_zeta: float = hp(1.0, "heading autopilot's damping ratio")
    speed_control: bool = hp(False, "nomoto-rudder only: actions also command the speed (half to full)")
    accel: float = hp(0.0, "largest speed change, m/s^2, with speed_control (0: the preset's)")

    def __post_init__(self) -> None:
        if self.vessel not in VESSELS:
            raise ConfigError(f"vessel must be one of {sorted(VESSELS)}, got {self.vessel!r}")
        for name, hi in (("K", 100.0), ("T", 10_000.0), ("rudder_max", 90.0),
                         ("rudder_rate", 1000.0), ("speed", 100.0), ("autopilot_wn", 10.0),
                         ("accel", 10.0)):
            check_range(None, name, getattr(self, name), 0.0, hi)
        check_range(None, "substep", self.substep, 1e-3, 600.0)
        check_range(None, "autopilot_zeta", self.autopilot_zeta, 0.0, 10.0)


class Nomoto(Dynamics):
    """First-order steering under a heading autopilot: an action is a heading to steer."""

    name: ClassVar[str] = "nomoto"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "control": "direction"}
    Config: ClassVar[type] = NomotoConfig

    def __init__(self, *args: Any, **params: Any) -> None:
        c = self.config = configure(self, "dynamics", args, params)
        pre = VESSELS[c.vessel]
        self.K = c.K or pre["K"]
        self.T = c.T or pre["T"]
        self.rudder_max = math.radians(c.rudder_max or pre["rudder_max"])
        self.rudder_rate = math.radians(c.rudder_rate or pre["rudder_rate"])
        wn = c.autopilot_wn or pre["wn"]
        self.kp = wn * wn * self.T / self.K
        self.kd = max((2.0 * c.autopilot_zeta * wn * self.T - 1.0) / self.K, 0.0)
        self.psi = self.r = self.delta = 0.0
        self.u = self.u_service = c.speed * KNOT
        self.accel = c.accel or pre["accel"]
        if c.speed_control and self.capabilities.get("control") != "rudder":
            raise ConfigError(f"dynamics {self.name!r}: speed_control needs rudder commands; "
                              "use nomoto-rudder (a heading autopilot takes no speed command)")

    def bind(self, *, action_type: str, velocity: float, time_step: float, latitude: float) -> None:
        super().bind(action_type=action_type, velocity=velocity, time_step=time_step,
                     latitude=latitude)
        if not self.config.speed:
            self.u = self.u_service = velocity * METRES_PER_DEG / time_step
        # the autopilot's D term is implicit (it acts on the sub-step's own yaw rate), so it
        # is stable at any sub-step: the sub-step is limited by accuracy only
        n = max(1, math.ceil(time_step / self.config.substep - 1e-9))
        self.n_sub, self.dt = n, time_step / n
        self.decay = math.exp(-self.dt / self.T)
        # r1 = a * r + b * (delta + c) / 2 over a sub-step with the rudder moving delta -> c
        self._a, self._b = self.decay, self.K * (1.0 - self.decay)
        self._implicit = 1.0 + 0.5 * self.kd * self._b
        self.m_lat, self.m_lon = METRES_PER_DEG, self.metres_per_deg_lon

    def reset(self, heading: float) -> None:
        self.psi, self.r, self.delta = math.radians(heading % 360.0), 0.0, 0.0
        self.u = self.u_service

    # -- commands -------------------------------------------------------------------------
    def rudder_command(self, action: Any) -> float | None:
        """The rudder command (radians) of ``action``, or ``None`` for the autopilot."""
        return None

    def speed_command(self, action: Any) -> float | None:
        """The commanded speed (m/s) of ``action``, or ``None`` to keep the speed."""
        return None

    def desired_heading(self, action: Any) -> float:
        if self.action_type == "discrete":
            return _HEADINGS[int(action)]
        else:
            e, n = (float(v) for v in np.asarray(action, dtype=float).reshape(2))
            if math.hypot(e, n) < 1e-9:
                return self.psi  # no direction: hold the heading
        return math.atan2(e, n)

    # -- the model ------------------------------------------------------------------------
    def step(self, action: Any) -> tuple[float, float]:
        cmd = self.rudder_command(action)
        goal = self.desired_heading(action) if cmd is None else 0.0
        u_cmd = self.speed_command(action)
        du = self.accel * self.dt
        psi, r, delta = self.psi, self.r, self.delta
        K, T, dt, decay, u = self.K, self.T, self.dt, self.decay, self.u
        a, b, implicit, kp, kd = self._a, self._b, self._implicit, self.kp, self.kd
        two_pi, pi = 2.0 * math.pi, math.pi
        dmax, dd = self.rudder_max, self.rudder_rate * self.dt
        east = north = 0.0
        for _ in range(self.n_sub):
            if cmd is None:  # PD autopilot on the heading error, wrapped to (-pi, pi]
                err = (goal - psi + pi) % two_pi - pi
                # D term on the end-of-sub-step yaw rate (implicit): c = kp e - kd r1(c)
                c = (kp * err - kd * (a * r + 0.5 * b * delta)) / implicit
            else:
                c = cmd
            c = min(max(c, -dmax), dmax)
            new = delta + min(max(c - delta, -dd), dd)
            d_mean = 0.5 * (delta + new)
            delta = new
            # exact yaw rate and heading change with the rudder held at its mean
            ss = K * d_mean
            r1 = ss + (r - ss) * decay
            dpsi = ss * dt + (r - ss) * T * (1.0 - decay)
            # the arc sailed at the mean yaw rate: chord = u dt sinc(dpsi / 2), mid heading
            half = 0.5 * dpsi
            if u_cmd is not None:  # speed towards its command, at most accel per second
                u_new = u + min(max(u_cmd - u, -du), du)
                u_mean, u = 0.5 * (u + u_new), u_new
            else:
                u_mean = u
            chord = u_mean * dt * (math.sin(half) / half if abs(half) > 1e-9 else 1.0)
            mid = psi + half
            east += chord * math.sin(mid)
            north += chord * math.cos(mid)
            psi, r = psi + dpsi, r1
        self.psi, self.r, self.delta, self.u = psi % (2.0 * math.pi), r, delta, u
        return east / self.m_lon, north / self.m_lat

    def state(self) -> dict[str, float]:
        return {"heading": math.degrees(self.psi) % 360.0, "yaw_rate": math.degrees(self.r),
                "rudder": math.degrees(self.delta), "speed": self.u}

    @property
    def heading(self) -> float | None:
        return math.degrees(self.psi) % 360.0

    def turning_radius(self, rudder: float) -> float:
        """Steady turning radius (metres) at a rudder angle of ``rudder`` degrees: u / (K δ)."""
        return self.u / (self.K * math.radians(rudder))


class NomotoRudder(Nomoto):
    """First-order steering dynamics: an action is a rudder command."""

    name: ClassVar[str] = "nomoto-rudder"
    capabilities: ClassVar[dict[str, Any]] = {"action_types": {"discrete", "continuous"},
                                              "control": "rudder"}

    def action_space(self) -> spaces.Space:
        speed = self.config.speed_control
        if self.action_type == "discrete":
            return spaces.Discrete(len(RUDDER_COMMANDS) * (len(SPEED_LEVELS) if speed else 1))
        return spaces.Box(-1.0, 1.0, (2 if speed else 1,), np.float32)

    def rudder_command(self, action: Any) -> float | None:
        if self.action_type == "discrete":
            return float(RUDDER_COMMANDS[int(action) % len(RUDDER_COMMANDS)]) * self.rudder_max
        return float(np.clip(np.asarray(action, dtype=float).reshape(-1)[0], -1, 1)) * self.rudder_max

    def speed_command(self, action: Any) -> float | None:
        if not self.config.speed_control:
            return None
        if self.action_type == "discrete":
            return float(SPEED_LEVELS[int(action) // len(RUDDER_COMMANDS)]) * self.u_service
        a = float(np.clip(np.asarray(action, dtype=float).reshape(-1)[1], -1, 1))
        return (MIN_SPEED + (1.0 - MIN_SPEED) * (a + 1.0) / 2.0) * self.u_service
