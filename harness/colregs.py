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
           "relative_bearing", "to_local", "EARTH_RADIUS_M"]

EARTH_RADIUS_M = 6_371_008.8
#: the stern sector starts 22.5 degrees abaft the beam (rule 13)
STERN_SECTOR = (112.5, 247.5)


def to_local(lonlat: Any, origin: tuple[float, float]) -> np.ndarray:
    """lon/lat (degrees, shape (..., 2)) to metres east / north of ``origin`` (equirectangular
    at the origin's latitude: exact enough within a harbour)."""
    p = np.asarray(lonlat, dtype=float)
    lon0, lat0 = origin
    k = math.radians(1.0) * EARTH_RADIUS_M
    return np.stack([(p[..., 0] - lon0) * k * math.cos(math.radians(lat0)),
                     (p[..., 1] - lat0) * k], axis=-1)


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
