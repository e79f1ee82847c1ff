"""Collision-risk geometry and the rules of the road for pairs of vessels.

Everything here is plain numpy on a local flat frame: positions in metres (x east, y north),
velocities in m/s, courses in degrees clockwise from north. :func:`to_local` converts lon/lat.

* :func:`cpa` — distance at and time to the closest point of approach (DCPA, TCPA) of two
  vessels on straight courses (the standard relative-motion formula: with relative position
  ``r`` and velocity ``v`` of the target, ``TCPA = -r·v / |v|²``, ``DCPA = |r + v·TCPA|``).
* :func:`relative_bearing` — where a target lies from a vessel's bow, 0 – 360° clockwise.
* :func:`classify_encounter` — COLREG rules 13 – 15 (overtaking, head-on, crossing) with
  the own vessel's role (give-way or stand-on). The rule text is qualitative; the sectors
  used here are the usual operationalisation, and each threshold is a parameter:

  - **Overtaking (rule 13)**: a vessel coming up with another from more than 22.5° abaft
    her beam, i.e. inside the other's stern sector (relative bearing 112.5° – 247.5° from
    the other's bow, the sector of her stern light). The overtaking vessel keeps out of the
    way (give-way); the overtaken one stands on.
  - **Head-on (rule 14)**: reciprocal or nearly reciprocal courses with each vessel ahead of
    the other: the target within ``head_on_bearing`` (default 10°) of the bow and the
    courses within ``head_on_course`` (default 10°) of opposite. Both give way (each alters
    course to starboard).
  - **Crossing (rule 15)**: any other risk-bearing encounter. The vessel that has the other
    on her own starboard side (relative bearing 0° – 112.5°) gives way; the other (target on
    the port side, 247.5° – 360°) stands on.

  An encounter needs a risk of collision first: DCPA below ``domain`` metres and
  0 ≤ TCPA ≤ ``horizon`` seconds (rule 7's "risk of collision", made numeric).
* :func:`give_way_compliance` — a simple check on what the give-way vessel did over an
  encounter: it altered course to starboard by at least ``min_alteration`` degrees (rule 16
  and rule 8's "large enough to be readily apparent") and, in a crossing, passed astern of
  the stand-on vessel (rule 15: "avoid crossing ahead"); head-on, the two passed port to
  port (rule 14).

References: COLREG 1972 (IMO), rules 7, 8, 13 – 16; the sectors as in the navigation-lights
rules (stern light 135° = 2 × 67.5° abaft the beam). Imazu (1987) and TUD_RL's encounter
scenarios use the same three situations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Encounter", "classify_encounter", "cpa", "course_of", "give_way_compliance",
           "relative_bearing", "to_local", "EARTH_RADIUS_M", "RuleTable", "RULE_TABLE", "metres_per_degree",
           "SCORED_RULES", "RULE_TABLE_DOC", "pair_encounters", "roles_matrix", "score_encounter",
           "step_violation"]

EARTH_RADIUS_M = 6_371_008.8
#: the stern sector starts 22.5 degrees abaft the beam (rule 13)
STERN_SECTOR = (112.5, 247.5)
#: the rules :func:`score_encounter` gives a verdict on, in the order of the tables
SCORED_RULES = (8, 13, 14, 15, 16, 17)


@dataclass(frozen=True)
class RuleTable:
    """The sectors and thresholds that turn the qualitative rules into verdicts: one
    versioned table used by the rule-following targets (:mod:`harness.reactive`) and by the
    per-rule scores (:func:`score_encounter`); docs/reference/colregs.md prints it.

    The operationalisation follows Woerner et al. (2018, "Quantifying protocol evaluation
    for autonomous collision avoidance", Autonomous Robots 43) and the sector conventions of
    TUD_RL's COLREG environments: roles from the navigation-lights sectors; an action is
    "readily apparent" (rule 8) when the course changes by ``apparent_course`` degrees or the
    speed by ``apparent_speed``; "early" (rule 16) when it starts while TCPA is still at least
    ``early_fraction`` of its value when the encounter began; "well clear" when the closest approach is at
    least ``clear_m``; the stand-on vessel (rule 17) keeps course within ``keep_course``
    degrees and speed within ``keep_speed`` while the closest approach is more than
    ``stand_on_act_s`` seconds away (later, rule 17(a)(ii) and (b) let her act). A changed value is a new ``version``: scores of two versions are not
    compared.
    """

    version: int = 1
    stern_sector: tuple[float, float] = STERN_SECTOR  # rule 13: 22.5 deg abaft the beam
    head_on_bearing: float = 10.0  # rule 14: target within this of the bow ...
    head_on_course: float = 10.0  # ... on a course within this of reciprocal
    apparent_course: float = 30.0  # rule 8: readily apparent course change, degrees
    apparent_speed: float = 0.5  # rule 8: or a speed change of this fraction
    early_fraction: float = 0.5  # rule 16: action while TCPA >= this x TCPA at the start
    clear_m: float = 100.0  # rules 13, 16: closest approach at least this (metres)
    keep_course: float = 10.0  # rule 17: stand-on course kept within this (degrees) ...
    keep_speed: float = 0.2  # ... and speed within this fraction
    stand_on_act_s: float = 120.0  # rule 17(a)(ii): with TCPA below this she may act
    course_window_s: float = 60.0  # courses and speeds are made good over this long
    entry_hysteresis: float = 1.0  # an encounter starts at DCPA < domain x this ...
    exit_hysteresis: float = 1.2  # ... and ends when DCPA >= domain x this, or TCPA < 0


#: the table in use (version 1)
RULE_TABLE = RuleTable()
#: what each entry of :class:`RuleTable` decides (docs/reference/colregs.md prints both)
RULE_TABLE_DOC = {
    "version": "the table's version; scores of two versions are not compared",
    "stern_sector": "rule 13: relative bearings (degrees from the bow) of the stern sector, "
                    "22.5 degrees abaft either beam",
    "head_on_bearing": "rule 14: the other vessel within this many degrees of the bow ...",
    "head_on_course": "rule 14: ... on a course within this many degrees of reciprocal",
    "apparent_course": "rule 8: a course change of at least this many degrees is readily apparent",
    "apparent_speed": "rule 8: or a speed change of at least this fraction",
    "early_fraction": "rule 16: early = the action began while TCPA was at least this fraction "
                      "of its value when the encounter began",
    "clear_m": "rules 13, 16: passing at least this many metres off is well clear",
    "keep_course": "rule 17: the stand-on vessel keeps course within this many degrees ...",
    "keep_speed": "rule 17: ... and speed within this fraction",
    "stand_on_act_s": "rule 17(a)(ii): with TCPA below this many seconds the stand-on vessel may act",
    "course_window_s": "courses and speeds are those made good over this many seconds (an "
                       "8-direction vessel zigzags 45 degrees a step on a straight line)",
    "entry_hysteresis": "an encounter begins when DCPA < risk_domain x this",
    "exit_hysteresis": "an encounter ends when DCPA >= risk_domain x this, or TCPA < 0",
}


def to_local(lonlat: Any, origin: tuple[float, float]) -> np.ndarray:
    """lon/lat (degrees, shape (..., 2)) to metres east / north of ``origin`` (equirectangular
    at the origin's latitude: exact enough within a harbour)."""
    p = np.asarray(lonlat, dtype=float)
    lon0, lat0 = origin
    k = math.radians(1.0) * EARTH_RADIUS_M
    return np.stack([(p[..., 0] - lon0) * k * math.cos(math.radians(lat0)),
                     (p[..., 1] - lat0) * k], axis=-1)


def metres_per_degree(bbox: Any) -> np.ndarray:
    """``(east, north)`` metres per degree of lon / lat at the middle latitude of ``bbox``
    (lon_min, lon_max, lat_min, lat_max): the flat frame of a map's traffic."""
    lat = 0.5 * (float(bbox[2]) + float(bbox[3]))
    k = math.radians(1.0) * EARTH_RADIUS_M
    return np.array([k * math.cos(math.radians(lat)), k])


def course_of(velocity: Any) -> np.ndarray:
    """Course over ground in degrees clockwise from north, [0, 360), of (vx east, vy north)."""
    v = np.asarray(velocity, dtype=float)
    return np.degrees(np.arctan2(v[..., 0], v[..., 1])) % 360.0


def cpa(p_own: Any, v_own: Any, p_tgt: Any, v_tgt: Any) -> tuple[np.ndarray, np.ndarray]:
    """(DCPA in metres, TCPA in seconds) of own and target on straight courses; vectorised
    over leading axes. TCPA < 0: the closest point is behind (the vessels are separating).
    Equal velocities: TCPA 0 and DCPA the present distance."""
    r = np.asarray(p_tgt, float) - np.asarray(p_own, float)
    v = np.asarray(v_tgt, float) - np.asarray(v_own, float)
    vv = (v * v).sum(-1)
    safe = np.where(vv > 1e-12, vv, 1.0)
    t = np.where(vv > 1e-12, -(r * v).sum(-1) / safe, 0.0)
    d = np.linalg.norm(r + v * t[..., None], axis=-1)
    return d, t


def relative_bearing(p_own: Any, course_own: Any, p_tgt: Any) -> np.ndarray:
    """Bearing of the target from the own vessel's bow, degrees clockwise in [0, 360)."""
    r = np.asarray(p_tgt, float) - np.asarray(p_own, float)
    true = np.degrees(np.arctan2(r[..., 0], r[..., 1]))
    return (true - np.asarray(course_own, float)) % 360.0


def _angle_diff(a: Any, b: Any) -> np.ndarray:
    """Signed a - b wrapped to (-180, 180]."""
    d = (np.asarray(a, float) - np.asarray(b, float) + 180.0) % 360.0 - 180.0
    return np.where(d == -180.0, 180.0, d)


@dataclass(frozen=True)
class Encounter:
    """One classified encounter of the own vessel with a target."""

    kind: str  # "none" (no risk), "head-on", "overtaking", "overtaken", "crossing"
    role: str  # "give-way", "stand-on" or "" (no risk)
    dcpa: float  # metres
    tcpa: float  # seconds
    bearing: float  # target's relative bearing from own bow, degrees


def classify_encounter(p_own: Any, v_own: Any, p_tgt: Any, v_tgt: Any, *,
                       domain: float = 500.0, horizon: float = 600.0,
                       head_on_bearing: float = 10.0, head_on_course: float = 10.0) -> Encounter:
    """The COLREG situation of own vs target (module docstring). Positions in metres,
    velocities in m/s; ``domain``: the DCPA (m) below which there is a risk of collision;
    ``horizon``: the largest TCPA (s) that counts."""
    dcpa, tcpa = (float(x) for x in cpa(p_own, v_own, p_tgt, v_tgt))
    c_own, c_tgt = float(course_of(v_own)), float(course_of(v_tgt))
    b_tgt = float(relative_bearing(p_own, c_own, p_tgt))  # target seen from own
    b_own = float(relative_bearing(p_tgt, c_tgt, p_own))  # own seen from target
    if not (dcpa < domain and 0.0 <= tcpa <= horizon):
        return Encounter("none", "", dcpa, tcpa, b_tgt)
    ahead = min(b_tgt, 360.0 - b_tgt) <= head_on_bearing
    reciprocal = abs(abs(float(_angle_diff(c_own, c_tgt))) - 180.0) <= head_on_course
    if ahead and reciprocal:
        return Encounter("head-on", "give-way", dcpa, tcpa, b_tgt)
    lo, hi = STERN_SECTOR
    if lo < b_own < hi:  # own is in the target's stern sector: own overtakes
        return Encounter("overtaking", "give-way", dcpa, tcpa, b_tgt)
    if lo < b_tgt < hi:  # the target comes up from own's stern sector
        return Encounter("overtaken", "stand-on", dcpa, tcpa, b_tgt)
    role = "give-way" if 0.0 < b_tgt < lo else "stand-on"
    return Encounter("crossing", role, dcpa, tcpa, b_tgt)


def give_way_compliance(own_track: Any, tgt_track: Any, kind: str, *,
                        min_alteration: float = 10.0, min_passing: float = 100.0) -> dict[str, Any]:
    """Did the give-way vessel act as the rules ask over this encounter?

    ``own_track`` / ``tgt_track``: positions (T, 2) in metres at the same times, from the
    moment the encounter was classified to (at least) the closest approach. Returns
    ``{"altered_starboard": bool, "alteration": degrees (positive = starboard),
    "passed": "astern" | "ahead" | "port-to-port" | "starboard-to-starboard",
    "closest": metres, "compliant": bool}``. Compliant: in a crossing, altered to starboard by
    ``min_alteration`` degrees or more and passed astern of the target; head-on, altered to
    starboard and passed port to port; overtaking, kept at least ``min_passing`` metres off
    (rule 13 says keep out of the way, not which side).
    """
    own, tgt = np.asarray(own_track, float), np.asarray(tgt_track, float)
    if own.shape != tgt.shape or own.ndim != 2 or own.shape[1] != 2 or len(own) < 3:
        raise ValueError("tracks must be (T, 2) arrays of the same T >= 3")
    v_own = np.diff(own, axis=0)
    moving = np.linalg.norm(v_own, axis=1) > 1e-9
    if moving.sum() < 2:
        raise ValueError("the own vessel does not move over the track")
    courses = course_of(v_own[moving])
    turn = _angle_diff(courses[1:], courses[:-1])
    alteration = float(turn.sum())
    # the closest approach on the recorded tracks
    dist = np.linalg.norm(tgt - own, axis=1)
    closest = float(dist.min())
    i = int(np.argmin(dist))
    i = min(max(i, 1), len(own) - 1)
    c_own_i = float(course_of(own[i] - own[i - 1]))
    c_tgt_i = float(course_of(tgt[i] - tgt[i - 1])) if np.linalg.norm(tgt[i] - tgt[i - 1]) > 1e-9 \
        else c_own_i
    side = float(relative_bearing(own[i], c_own_i, tgt[i]))  # where the target is at CPA
    own_from_tgt = float(relative_bearing(tgt[i], c_tgt_i, own[i]))
    if kind == "head-on":
        passed = "port-to-port" if side > 180.0 else "starboard-to-starboard"
    else:
        passed = "astern" if 90.0 < own_from_tgt < 270.0 else "ahead"
    altered = alteration >= min_alteration
    if kind == "head-on":
        ok = altered and passed == "port-to-port"
    elif kind == "crossing":
        ok = altered and passed == "astern"
    else:
        ok = closest >= min_passing
    return {"altered_starboard": altered, "alteration": alteration, "passed": passed,
            "closest": closest, "compliant": bool(ok)}


def roles_matrix(p: Any, v: Any, q: Any, w: Any, table: RuleTable = RULE_TABLE
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised roles of rules 13 - 15: ``(give_way, stand_on, crossing)`` boolean ``(m, n)`` arrays
    for vessels ``p`` / ``v`` (``(m, 2)`` metres, m/s) against vessels ``q`` / ``w``
    (``(n, 2)``), whatever the risk (combine with a risk mask). Head-on: both give way. A
    vessel ``j`` not under way (< 0.1 m/s) is given way to."""
    p, v, q, w = (np.asarray(a, float) for a in (p, v, q, w))
    c_i = course_of(v)[:, None]
    c_j = course_of(w)[None, :]
    r = q[None] - p[:, None]
    true_ij = np.degrees(np.arctan2(r[..., 0], r[..., 1]))
    b_ij = (true_ij - c_i) % 360.0  # j seen from i's bow
    b_ji = (true_ij + 180.0 - c_j) % 360.0  # i seen from j's bow
    lo, hi = table.stern_sector
    ahead = np.minimum(b_ij, 360.0 - b_ij) <= table.head_on_bearing
    recip = np.abs(np.abs(_angle_diff(c_i, c_j)) - 180.0) <= table.head_on_course
    head_on = ahead & recip
    overtaking = (b_ji > lo) & (b_ji < hi) & ~head_on  # i comes up astern of j
    overtaken = (b_ij > lo) & (b_ij < hi) & ~head_on & ~overtaking
    crossing = ~(head_on | overtaking | overtaken)
    still = (np.linalg.norm(w, axis=1) < 0.1)[None, :]
    give = head_on | overtaking | (crossing & (b_ij > 0.0) & (b_ij < lo)) | still
    stand = ~give
    return give, stand, crossing


def score_encounter(own_track: Any, tgt_track: Any, kind: str, role: str, *, dt: float,
                    table: RuleTable = RULE_TABLE) -> dict[int, bool | None]:
    """The verdict on each rule of :data:`SCORED_RULES` for the own vessel in one encounter.

    ``own_track`` / ``tgt_track``: ``(T, 2)`` metres at the same times, ``dt`` seconds apart,
    from the step the encounter was classified (``kind``, ``role`` by
    :func:`classify_encounter`) to its end. ``True``: kept; ``False``: broken; ``None``: not
    applicable (rule 13 outside overtaking, 14 outside head-on, 15 outside crossing, 8 and 16
    for the give-way vessel only, 17 for the stand-on vessel only).

    * 13 (overtaking, give way): closest approach >= ``clear_m``.
    * 14 (head-on): altered to starboard and passed port to port.
    * 15 (crossing, give way): did not cross ahead of the stand-on vessel.
    * 8 (give way): the action, until the pair opens (TCPA < 0), was readily apparent (a
      course change >= ``apparent_course`` or a speed change >= ``apparent_speed``) and not a
      turn to port.
    * 16 (give way): the action (half a readily apparent change) began early (TCPA still >=
      ``early_fraction`` x its value at the start) and they passed well clear (>= ``clear_m``).
    * 17 (stand on): kept course (``keep_course``) and speed (``keep_speed``) while TCPA was
      above ``stand_on_act_s``; after that, any action but a turn to port.
    """
    own, tgt = np.asarray(own_track, float), np.asarray(tgt_track, float)
    out: dict[int, bool | None] = {r: None for r in SCORED_RULES}
    if own.shape != tgt.shape or own.ndim != 2 or len(own) < 3:
        return out
    # course and speed made good over course_window_s (a vessel on 8 compass directions
    # zigzags 45 degrees from step to step on a straight line)
    w = max(1, round(table.course_window_s / dt))
    if len(own) < w + 2:
        w = 1
    vel = (own[w:] - own[:-w]) / (w * dt)
    vel = np.concatenate([vel, np.repeat(vel[-1:], w - 1, axis=0)])  # (T - 1, 2)
    speed = np.linalg.norm(vel, axis=1)
    dist = np.linalg.norm(tgt - own, axis=1)
    i_cpa = int(np.argmin(dist))
    closest = float(dist[i_cpa])
    moving = speed > 1e-6
    courses = course_of(vel)
    c0 = float(courses[0]) if moving[0] else float(courses[np.argmax(moving)]) if moving.any() else 0.0
    s0 = float(speed[0])
    dev = np.where(moving, _angle_diff(courses, c0), 0.0)  # + = starboard of the first course
    ds = (speed - s0) / max(s0, 1e-6)
    # TCPA from the step's own moves (the geometry the encounter was classified on)
    _, tcpa = cpa(own[:-1], np.diff(own, axis=0) / dt, tgt[:-1], np.diff(tgt, axis=0) / dt)
    if role == "give-way":
        # the manoeuvre: until the pair opens (TCPA < 0); a return to the track comes after
        opens = np.flatnonzero(tcpa < 0)
        before = slice(0, int(opens[0]) + 1 if opens.size else len(tcpa))  # + the opening move
        turn = dev[before]
        starboard = float(turn.max(initial=0.0))
        port = float(-turn.min(initial=0.0))
        slowed = float(-ds[before].min(initial=0.0))
        apparent = starboard >= table.apparent_course or slowed >= table.apparent_speed
        out[8] = bool(apparent and port < table.apparent_course)
        acted = (dev >= table.apparent_course * 0.5) | (ds <= -table.apparent_speed * 0.5)
        if acted.any():
            first = int(np.argmax(acted))
            # TCPA just before the action, against TCPA when the encounter began
            early = tcpa[max(first - 1, 0)] >= table.early_fraction * tcpa[0]
        else:
            early = False
        out[16] = bool(early and closest >= table.clear_m)
    if role == "stand-on" or kind == "overtaken":
        far = tcpa > table.stand_on_act_s
        kept = (np.abs(dev) <= table.keep_course) & (np.abs(ds) <= table.keep_speed)
        no_port = dev >= -table.keep_course
        out[17] = bool(np.where(far, kept, no_port).all())
    if kind == "overtaking":
        out[13] = bool(closest >= table.clear_m)
    elif kind == "head-on":
        j = min(max(i_cpa, 1), len(own) - 1)
        c = float(course_of(own[j] - own[j - 1])) if np.linalg.norm(own[j] - own[j - 1]) > 1e-9 else c0
        side = float(relative_bearing(own[j], c, tgt[j]))
        out[14] = bool(float(dev.max(initial=0.0)) >= table.keep_course and side > 180.0)
    elif kind == "crossing" and role == "give-way":
        j = min(max(i_cpa, 1), len(own) - 1)
        d_t = tgt[j] - tgt[j - 1]
        c_t = float(course_of(d_t)) if np.linalg.norm(d_t) > 1e-9 else c0
        own_from_tgt = float(relative_bearing(tgt[j], c_t, own[j]))
        out[15] = bool(90.0 < own_from_tgt < 270.0)
    return out


def pair_encounters(tracks: Any, dt: float, *, domain: float = 500.0, horizon: float = 600.0,
                    who: Any = None, table: RuleTable = RULE_TABLE) -> list[dict[str, Any]]:
    """Every encounter of the vessels of ``tracks`` (``(V, T, 2)`` metres, ``dt`` seconds
    apart, NaN where a vessel is absent), seen from each vessel of ``who`` (default all):
    for each ordered pair ``(i, j)`` with a risk of collision, classified at the first risky
    step and scored from there to the end of the encounter (TCPA < 0, or DCPA >= domain x
    ``exit_hysteresis``, after the closest approach) by :func:`score_encounter`. Returns
    dicts ``{"i", "j", "step", "kind", "role", "closest_m", "rules": {rule: verdict}}``."""
    x = np.asarray(tracks, float)
    V, T = x.shape[:2]
    out: list[dict[str, Any]] = []
    if T < 3:
        return out
    vel = np.diff(x, axis=1) / dt  # (V, T - 1, 2)
    for i in (range(V) if who is None else who):
        for j in range(V):
            if i == j:
                continue
            ok = np.isfinite(x[i, :-1, 0]) & np.isfinite(x[j, :-1, 0]) & np.isfinite(vel[i, :, 0]) \
                & np.isfinite(vel[j, :, 0]) & (np.linalg.norm(np.nan_to_num(vel[i]), axis=1) > 1e-9)
            if not ok.any():
                continue
            d, t = cpa(x[i, :-1], vel[i], x[j, :-1], vel[j])
            risky = ok & (d < domain * table.entry_hysteresis) & (t >= 0) & (t <= horizon)
            if not risky.any():
                continue
            a = int(np.flatnonzero(risky)[0])
            enc = classify_encounter(x[i, a], vel[i, a], x[j, a], vel[j, a], domain=domain * 1.001
                                     * table.entry_hysteresis, horizon=horizon,
                                     head_on_bearing=table.head_on_bearing,
                                     head_on_course=table.head_on_course)
            if enc.kind == "none":
                continue
            dist = np.linalg.norm(x[i] - x[j], axis=1)
            both = np.isfinite(dist)
            seen = np.flatnonzero(both[a:]) + a
            i_cpa = int(seen[np.argmin(dist[seen])])
            # the end: after the closest approach, once the pair opens or clears the domain
            b = i_cpa + 1
            while b < T - 1 and ok[b] and not (t[b] < 0 or d[b] >= domain * table.exit_hysteresis):
                b += 1
            b = min(max(b + 1, a + 3), T)
            seg = slice(a, b)
            if not (both[seg].all() and b - a >= 3):
                continue
            out.append({"i": i, "j": j, "step": a, "kind": enc.kind, "role": enc.role,
                        "closest_m": float(dist[i_cpa]),
                        "rules": score_encounter(x[i, seg], x[j, seg], enc.kind, enc.role, dt=dt,
                                                 table=table)})
    return out


def step_violation(own_prev: Any, own_now: Any, own_next: Any, tgt_now: Any, tgt_prev: Any,
                   dt: float, *, domain: float = 500.0, horizon: float = 600.0,
                   table: RuleTable = RULE_TABLE) -> bool:
    """Whether the own ship's move ``own_now -> own_next`` breaks a rule against any target
    (the env's optional COLREG reward term). Positions in metres: ``own_prev`` is the own ship
    a step before ``own_now``; ``tgt_now`` / ``tgt_prev`` ``(n, 2)`` the targets now and a step
    before (NaN: absent). A target is at risk when DCPA < ``domain`` with 0 <= TCPA <=
    ``horizon`` on the last moves; against one the own ship must give way to, the move breaks
    rules 8 / 16 when it turns to port by more than ``keep_course``; against one it stands on
    to (TCPA above ``stand_on_act_s``), rule 17 when it changes course by more than
    ``keep_course`` or speed by more than ``keep_speed``."""
    p0, p1, p2 = (np.asarray(a, float) for a in (own_prev, own_now, own_next))
    q1, q0 = np.asarray(tgt_now, float), np.asarray(tgt_prev, float)
    ok = np.isfinite(q1[:, 0]) & np.isfinite(q0[:, 0])
    v_last, v_step = (p1 - p0) / dt, (p2 - p1) / dt
    s_last = float(np.hypot(*v_last))
    if not ok.any() or s_last < 1e-6:
        return False
    q, w = q1[ok], (q1[ok] - q0[ok]) / dt
    d, t = cpa(p1[None], v_last[None], q, w)
    risky = (d < domain) & (t >= 0.0) & (t <= horizon)
    if not risky.any():
        return False
    give, stand, _ = roles_matrix(p1[None], v_last[None], q[risky], w[risky], table)
    turn = float(_angle_diff(course_of(v_step), course_of(v_last))) if np.hypot(*v_step) > 1e-6 else 0.0
    if give[0].any() and turn < -table.keep_course:
        return True
    far = stand[0] & (t[risky] > table.stand_on_act_s)
    changed = abs(turn) > table.keep_course or abs(float(np.hypot(*v_step)) - s_last) > table.keep_speed * s_last
    return bool(far.any() and changed)
