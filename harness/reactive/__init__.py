"""Target ships that keep the rules of the road: the ``traffic_behaviour`` setting.

Moving traffic is a record of tracks (synthetic vessels on planner paths, or AIS). With
``traffic_behaviour="replay"`` (the default) every vessel sails its record, blind to the own
vessel. With ``traffic_behaviour="colreg"`` every target ship is a :class:`RuleFollowingFleet`
member: it sails its record exactly until a risk of collision arises with any vessel (the own
ship or another target), then acts as COLREG 1972 asks and afterwards rejoins its record.

Per time step, for every target ``i`` (positions in metres, velocities in m/s):

1. **Intent.** ``v_des`` steers to the record's next position (its track), at most
   ``catch_up`` times the record's speed: a vessel on its track sails the record exactly; one
   that left it returns along the shortest line and catches up with its timetable.
2. **Risk (rule 7).** Against every other vessel ``j`` on a straight course at its present
   velocity: DCPA below ``domain_m`` with 0 <= TCPA <= ``horizon_s``.
3. **Roles (rules 13 - 15)** by :data:`harness.colregs.RULE_TABLE` (the sectors of the
   navigation-lights rules): overtaking -> give way; overtaken -> stand on; head-on -> both
   give way; crossing -> the vessel with the other on her starboard side gives way. A target
   that is not under way (under 0.1 m/s) never stands on against a moving ship.
4. **Give way (rules 8, 16).** Take the first manoeuvre of :data:`MANOEUVRES` that clears every
   risk (DCPA >= ``domain_m``) and keeps ``lookahead_s`` of water ahead: course alterations to
   starboard of 35 - 90 degrees at the record's speed ("early and substantial"), then
   reductions of speed ("slowing where a turn will not do"), then stopping; hold it until
   every risk is past (the pair opens or DCPA of the intent >= ``exit_factor`` x domain:
   hysteresis) and resume the track (rule 8(d): "until the other vessel is finally past and
   clear").
5. **Stand on (rule 17).** Keep course and speed (the intent). When the give-way vessel's
   action does not come and the distance at CPA stays below ``critical_m`` with TCPA under
   the table's ``stand_on_act_s``, act as in 4 (17(a)(ii), (b)); only starboard turns or slowing, never a turn to port
   for a vessel on the port side (17(c)).

Vessels decide simultaneously from the state at the start of the step (their neighbours'
velocities of the last step; on a plan's first step they only watch and sail the record), as in the ISM-style traffic of CommonOcean and TUD_RL's
rule-aware targets; the manoeuvre set is the course-offset x speed-factor grid of
scenario-based MPC (Johansen et al. 2016, used by NTNU's colav-simulator), searched in the
order the rules prefer instead of by a cost.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.colregs import RULE_TABLE
from harness.config import check_number
from harness.errors import ConfigError

__all__ = ["BEHAVIOURS", "MANOEUVRES", "ColregParams", "RasterWater", "RuleFollowingFleet",
           "check_behaviour"]

#: the values of the env setting ``traffic_behaviour``
BEHAVIOURS = ("replay", "colreg")
#: (course alteration to starboard in degrees, speed factor), in the order tried
#: (the smallest turn, 35 degrees, and the smallest slowing, to 0.4, lie beyond rule 8's 30
#: degrees and half the speed in the rule table: "readily apparent" however a track is
#: projected)
MANOEUVRES = ((35.0, 1.0), (50.0, 1.0), (65.0, 1.0), (90.0, 1.0), (35.0, 0.4), (65.0, 0.4),
              (0.0, 0.4), (90.0, 0.2), (0.0, 0.2), (0.0, 0.0))
_TURNS = np.array([m[0] for m in MANOEUVRES])
_SPEEDS = np.array([m[1] for m in MANOEUVRES])
# a turn to starboard by ``a``: (x, y) -> (x cos a + y sin a, -x sin a + y cos a)
_TURN_COS, _TURN_SIN = np.cos(np.radians(_TURNS)), np.sin(np.radians(_TURNS))
#: modes of a target
FOLLOW, GIVE_WAY, LAST_MOMENT = 0, 1, 2
#: below this speed (m/s) a vessel is not under way
UNDER_WAY = 0.1


@dataclass(frozen=True)
class ColregParams:
    """The settings of the rule-following targets (``traffic_behaviour_params``)."""

    domain_m: float = 500.0  # DCPA below this is a risk of collision (the env's risk_domain)
    horizon_s: float = 600.0  # the largest TCPA that counts (the env's risk_horizon)
    exit_factor: float = RULE_TABLE.exit_hysteresis  # a risk ends at DCPA >= this x domain
    # (with TCPA below RULE_TABLE.stand_on_act_s: the give-way vessel's action has not come)
    critical_m: float = 150.0  # rule 17: the stand-on vessel acts below this DCPA
    catch_up: float = 1.5  # rejoining the track: at most this multiple of the record's speed
    lookahead_s: float = 120.0  # a manoeuvre must keep this much water ahead

    @classmethod
    def check(cls, params: dict | None, *, domain_m: float, horizon_s: float) -> ColregParams:
        p = dict(params or {})
        unknown = sorted(set(p) - set(cls.__dataclass_fields__) - {"domain_m", "horizon_s"})
        if unknown:
            raise ConfigError(f"traffic_behaviour_params: unknown key(s) {unknown}; known: "
                              f"{sorted(cls.__dataclass_fields__)}")
        if "domain_m" in p or "horizon_s" in p:
            raise ConfigError("traffic_behaviour_params: the risk domain and horizon are the "
                              "env's risk_domain and risk_horizon; set those instead")
        kw = {k: float(check_number(f"traffic_behaviour_params.{k}", v, low=0.0))
              for k, v in p.items()}
        if kw.get("exit_factor", 1.2) < 1.0:
            raise ConfigError("traffic_behaviour_params.exit_factor must be >= 1 (the hysteresis "
                              "widens the domain), got " + str(kw["exit_factor"]))
        if kw.get("catch_up", 1.5) < 1.0:
            raise ConfigError("traffic_behaviour_params.catch_up must be >= 1 (a vessel that "
                              "left its track must be able to rejoin it), got " + str(kw["catch_up"]))
        return cls(domain_m=float(domain_m), horizon_s=float(horizon_s), **kw)


def check_behaviour(behaviour: object, params: object = None) -> tuple[str, dict]:
    """The checked ``traffic_behaviour`` and ``traffic_behaviour_params`` (as a dict): the
    one check both environments run."""
    if behaviour not in BEHAVIOURS:
        raise ConfigError(f"traffic_behaviour must be one of {', '.join(map(repr, BEHAVIOURS))}, "
                          f"got {behaviour!r}")
    if params is not None and not isinstance(params, dict):
        raise ConfigError(f"traffic_behaviour_params must be a mapping, got {type(params).__name__}")
    if params and behaviour == "replay":
        raise ConfigError("traffic_behaviour_params is used with traffic_behaviour='colreg' only "
                          "(a replay has no parameters)")
    checked = dict(params or {})
    ColregParams.check(checked, domain_m=500.0, horizon_s=600.0)
    return str(behaviour), checked


_NO_SHIPS = np.zeros((0, 2))


def _owns(own_pos: np.ndarray | None, own_vel: np.ndarray | None
          ) -> tuple[np.ndarray, np.ndarray]:
    """The own ships as ``(K, 2)`` positions and velocities (``None``: none, K = 0)."""
    if own_pos is None:
        return _NO_SHIPS, _NO_SHIPS
    pos = np.ascontiguousarray(own_pos, float).reshape(-1, 2)
    vel = np.zeros_like(pos) if own_vel is None else \
        np.ascontiguousarray(own_vel, float).reshape(-1, 2)
    return pos, vel


@dataclass(frozen=True)
class RasterWater:
    """Where a target may sail: the map's land raster seen from the fleet's metre frame.

    A point ``(x, y)`` metres is ``origin + (x, y) / k`` in lon/lat, and water where it falls
    in a cell of ``land`` (rows from ``lat_max`` down, columns from ``lon_min``, ``inv_res``
    cells per degree) that is not land; outside the raster is not water."""

    land: np.ndarray
    lon_min: float
    lat_max: float
    inv_res: float
    origin: tuple[float, float]
    k: tuple[float, float]
    #: per cell, padded by one cell of not-water: the distance in cells from its centre to
    #: the nearest cell that is not water (lets the lookahead skip points in open water)
    clear: np.ndarray = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.clear is None:
            import cv2

            water = np.pad(~np.asarray(self.land, bool), 1).astype(np.uint8)
            object.__setattr__(self, "clear", cv2.distanceTransform(
                water, cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64))

    @classmethod
    def of(cls, core, origin, k) -> RasterWater:
        """The water of an env core (``harness.envs.nav.core``) in the frame ``origin``, ``k``."""
        return cls(np.ascontiguousarray(core.geomap.land, bool), float(core.lon_min),
                   float(core.lat_max), float(core.inv_res),
                   (float(origin[0]), float(origin[1])), (float(k[0]), float(k[1])))

    def __call__(self, pts_m: np.ndarray) -> np.ndarray:
        """Whether each ``(..., 2)`` metre point is water (the kernel's test, in numpy)."""
        ll = pts_m / np.asarray(self.k) + np.asarray(self.origin)
        rows = np.floor((self.lat_max - ll[..., 1]) * self.inv_res).astype(np.intp)
        cols = np.floor((ll[..., 0] - self.lon_min) * self.inv_res).astype(np.intp)
        h, w = self.land.shape
        inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        ok = np.zeros(rows.shape, bool)
        ok[inside] = ~self.land[rows[inside], cols[inside]]
        return ok

    def params(self) -> np.ndarray:
        return np.array([self.lon_min, self.lat_max, self.inv_res, *self.origin, *self.k])


class RuleFollowingFleet:
    """The rule-following targets of one plan (module docstring); the step is compiled
    (:mod:`harness.reactive.kernel`).

    ``water`` (:class:`RasterWater`) says where a target may sail (a manoeuvre must not run
    aground; ``None``: everywhere); ``dt`` is seconds per step; ``separation_m``: the
    distance between centres below which a target stops rather than move nearer to a vessel
    (the last resort), and within which of another vessel a target whose record starts waits
    to enter. :meth:`reset` starts a plan; :meth:`step` moves every target one step and
    returns the new positions.
    """

    def __init__(self, params: ColregParams, dt: float, water: RasterWater | None = None,
                 separation_m: float = 0.0):
        from harness.reactive import kernel  # numba: imported with the first reactive traffic

        self._k = kernel
        self.p, self.dt, self.water = params, float(dt), water
        self.separation_m = float(separation_m)  # no two vessels' centres nearer (0: off)
        t = RULE_TABLE
        self._prm = np.array([params.domain_m, params.horizon_s, params.exit_factor,
                              params.critical_m, params.catch_up, params.lookahead_s, self.dt,
                              self.separation_m, t.stand_on_act_s, t.head_on_bearing,
                              t.head_on_course, *t.stern_sector], float)
        if water is None:
            self._land, self._clear, self._wprm = np.zeros((1, 1), bool), np.zeros((3, 3)), np.zeros(7)
        else:
            self._land, self._clear, self._wprm = water.land, water.clear, water.params()
        self.actions = 0  # manoeuvres started this plan (for tests and the record)
        self.reset(0)

    def reset(self, n: int, owns: int = 1) -> None:
        """A new plan of ``n`` targets among ``owns`` own ships (the vessels the env moves)."""
        self.owns = int(owns)
        self.mode = np.zeros(n, np.int8)
        self.held = np.zeros((n, 2))
        self.vel = np.zeros((n, 2))
        # per target, over every vessel (columns n ...: the own ships): whom it keeps clear
        # of, and astern of whom it must pass (rule 15)
        self.trig = np.zeros((n, n + self.owns), bool)
        self.astern = np.zeros((n, n + self.owns), bool)
        self.actions = 0

    def step(self, pos: np.ndarray, nominal_next: np.ndarray, nominal_vel: np.ndarray,
             own_pos: np.ndarray | None, own_vel: np.ndarray | None, *,
             decide: bool = True) -> np.ndarray:
        """Positions after one step. ``pos`` (V, 2): the targets now (NaN: absent);
        ``nominal_next`` (V, 2): their record's position at the next step (NaN: gone then);
        ``nominal_vel`` (V, 2): the record's velocity there (a non-finite component counts as 0:
        a vessel appearing or leaving); ``own_pos`` / ``own_vel``: the own
        ship now and its last velocity, ``(2,)``, or ``(K, 2)`` for K own ships, K at most
        :meth:`reset`'s ``owns`` (``None``: no own ship); ``decide=False``: sail the record and
        only note the velocities (a plan's first step)."""
        own_pos, own_vel = _owns(own_pos, own_vel)
        f = np.ascontiguousarray
        out, acts = self._k.fleet_step(
            f(pos, float), f(nominal_next, float), f(nominal_vel, float), own_pos, own_vel,
            bool(decide), self.mode, self.held, self.vel, self.trig, self.astern, self._prm,
            _TURN_COS, _TURN_SIN, _SPEEDS, self._land, self._clear, self._wprm,
            self.water is not None)
        self.actions += int(acts)
        return out

    def admit(self, pos: np.ndarray, own_pos: np.ndarray | None = None) -> np.ndarray:
        """``pos`` (V, 2) at a plan's start without the vessels that lie within the
        separation of one before them or of the own ship (NaN: they enter once clear)."""
        own_p, own_v = _owns(own_pos, None)
        out = np.array(pos, float)
        self._k.admit(out, np.zeros(0, np.int64), 0, own_p, own_v, self.mode, self.vel,
                      self.separation_m, self.dt)
        return out
