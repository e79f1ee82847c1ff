"""Vectorised move checks of ``harness/MultiVesselNav-v0``: every vessel's move in one pass.

:class:`MoveChecker` gives the rewards and outcome codes (indices into :data:`OUTCOMES`) of
many simultaneous moves over a :class:`~harness.envs.nav.core.NavCore`: land by a summed-area
table (:func:`land_sat`) with the exact pixel traversal only near land, static obstacles and
every other moving vessel as swept relative segments (:func:`contacts`), then the destination
and goal circles (:func:`circle_contacts`); the same rules and order as ``VesselNav-v0``'s
step, plus ``hit_vessel``.
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np

from harness.envs import geometry
from harness.envs.nav.core import NavCore

__all__ = ["OUTCOMES", "MoveChecker", "land_sat", "contacts", "segments_clear", "circle_contacts",
           "CODE_NORMAL", "CODE_TARGET", "CODE_DEST", "CODE_LAND", "CODE_OBST", "CODE_VESSEL",
           "CODE_VANISH", "CODE_TIMEOUT"]

#: outcomes, as in VesselNav plus ``hit_vessel`` (a contact with another moving vessel)
OUTCOMES = ("normal", "arrive_target", "arrive_destination", "hit_land", "hit_obstacle",
            "hit_vessel", "vanish_target", "timeout")
#: outcome codes: indices into :data:`OUTCOMES`
(CODE_NORMAL, CODE_TARGET, CODE_DEST, CODE_LAND, CODE_OBST, CODE_VESSEL, CODE_VANISH,
 CODE_TIMEOUT) = range(8)

_SAT: weakref.WeakKeyDictionary[Any, dict[int, np.ndarray]] = weakref.WeakKeyDictionary()


def land_sat(geomap: Any, land: np.ndarray, pad: int) -> np.ndarray:
    """Summed-area table of the padded land raster (land count of any box in O(1))."""
    per = _SAT.setdefault(geomap, {})
    sat = per.get(pad)
    if sat is None:
        sat = np.zeros((land.shape[0] + 1, land.shape[1] + 1), np.int32)
        np.cumsum(np.cumsum(land, axis=0, dtype=np.int32), axis=1, out=sat[1:, 1:])
        per[pad] = sat
    return sat


class MoveChecker:
    """Rewards and outcomes of simultaneous moves on one core's map.

    ``rewards``: the env's reward table (VesselNav's keys plus ``reward_vessel``);
    ``max_move_px``: the largest move of any vessel in one step, in pixels (pairs further
    apart are not checked). :attr:`static_y` / :attr:`static_x` are the padded pixel
    centres of the episode's static obstacles (set by the env per episode).
    """

    def __init__(self, core: NavCore, rewards: dict[str, float], max_move_px: float):
        self.core = core
        self.rewards = rewards
        self.max_move_px = max_move_px
        self.sat = land_sat(core.geomap, core.md.land, core.pad)
        self.r_contact = core.r_obs_contact  # px: every other vessel is an obstacle vessel
        self.r_goal_contact = core.r_goal_contact
        self.static_y = self.static_x = np.zeros(0)

    def px(self, lonlat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Padded pixel ``(y, x)`` arrays of ``(n, 2)`` lon/lat."""
        return self.core.to_px(lonlat[:, 0], lonlat[:, 1])

    def evaluate(self, p0: np.ndarray, p1: np.ndarray, goals: np.ndarray, dests: np.ndarray,
                 q0: np.ndarray, q1: np.ndarray, self_col: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rewards, outcome codes and the mover hit (column of ``q``, -1) of the moves
        ``p0 -> p1`` while the movers go ``q0 -> q1`` (``self_col[i]``: agent ``i``'s own
        column in ``q``, or -1). Same rules and order as VesselNav's step: the
        earliest event along the move wins (ties: land, obstacle, vessel, destination,
        goal); without one, a goal outside the new view is ``vanish_target``."""
        n = len(p0)
        y0, x0 = self.px(p0)
        y1, x1 = self.px(p1)
        best_t = np.full(n, 2.0)
        code = np.zeros(n, np.int64)
        hit = np.full(n, -1, np.int64)
        # -- land: a summed-area box test, the exact traversal only where land is near
        # (the pixels the segment's box touches, with the edge tolerance of the traversal)
        eps = 1e-9
        r_lo = np.floor(np.minimum(y0, y1) - eps).astype(np.intp)
        r_hi = np.floor(np.maximum(y0, y1) + eps).astype(np.intp) + 1
        c_lo = np.floor(np.minimum(x0, x1) - eps).astype(np.intp)
        c_hi = np.floor(np.maximum(x0, x1) + eps).astype(np.intp) + 1
        sat = self.sat
        near = (sat[r_hi, c_hi] - sat[r_lo, c_hi] - sat[r_hi, c_lo] + sat[r_lo, c_lo]) > 0
        sus = np.flatnonzero(near)
        if sus.size:
            land = self.core.md.land
            hits = sus[~segments_clear(land, y0[sus], x0[sus], y1[sus], x1[sus])]
            for k in hits.tolist():  # the exact first contact only for real hits
                t = geometry.first_cell_hit(land, y0[k], x0[k], y1[k], x1[k])
                if t is not None:
                    best_t[k], code[k] = t, CODE_LAND
        # -- static obstacles, then moving vessels (relative swept segments)
        r = self.r_contact
        if self.static_y.size:
            t = contacts(y0, x0, y1 - y0, x1 - x0, self.static_y, self.static_x,
                          np.zeros_like(self.static_y), np.zeros_like(self.static_x), r,
                          reach=self.max_move_px + 1.0)[0]
            m = t < best_t
            best_t[m], code[m] = t[m], CODE_OBST
        if len(q0):
            qy0, qx0 = self.px(q0)
            qy1, qx1 = self.px(q1)
            t, j = contacts(y0, x0, y1 - y0, x1 - x0, qy0, qx0, qy1 - qy0, qx1 - qx0, r, self_col,
                             reach=self.max_move_px + 1.0)
            m = t < best_t
            best_t[m], code[m], hit[m] = t[m], CODE_VESSEL, j[m]
        # -- destination and goal
        inv, pad = self.core.inv_res, self.core.pad
        lon0, lat1 = self.core.lon_min, self.core.lat_max
        dy, dx = (lat1 - dests[:, 1]) * inv + pad, (dests[:, 0] - lon0) * inv + pad
        gy, gx = (lat1 - goals[:, 1]) * inv + pad, (goals[:, 0] - lon0) * inv + pad
        yy, xx = np.concatenate([y0, y0]), np.concatenate([x0, x0])
        tt = circle_contacts(yy, xx, np.concatenate([y1, y1]), np.concatenate([x1, x1]),
                             np.concatenate([dy, gy]), np.concatenate([dx, gx]),
                             self.r_goal_contact)
        t = tt[:n]
        m = t < best_t
        best_t[m], code[m] = t[m], CODE_DEST
        own = (goals[:, 0] != dests[:, 0]) | (goals[:, 1] != dests[:, 1])
        m = own & (tt[n:] < best_t)
        code[m] = CODE_TARGET
        rw = self.rewards
        reward = np.zeros(n)
        reward[code == CODE_LAND] = rw["reward_land"]
        reward[code == CODE_OBST] = rw["reward_obstacle"]
        reward[code == CODE_VESSEL] = rw["reward_vessel"]
        reward[(code == CODE_DEST) | (code == CODE_TARGET)] = rw["reward_arrive"]
        free = code == CODE_NORMAL
        if free.any():
            h = self.core.half
            yi, xi = y1.astype(np.intp), x1.astype(np.intp)
            vanish = free & ((np.abs(np.floor(gy).astype(np.intp) - yi) > h)
                             | (np.abs(np.floor(gx).astype(np.intp) - xi) > h))
            code[vanish] = CODE_VANISH
            reward[vanish] = rw["reward_vanish"]
            free &= ~vanish
            dl = self.core.md.dland
            dg0 = np.hypot(goals[:, 0] - p0[:, 0], goals[:, 1] - p0[:, 1])
            dg1 = np.hypot(goals[:, 0] - p1[:, 0], goals[:, 1] - p1[:, 1])
            shaping = (rw["reward_goal_coef"] * (dg0 - dg1)
                       - rw["reward_land_coef"] * (dl[y0.astype(np.intp), x0.astype(np.intp)]
                                                   - dl[yi, xi])
                       + rw["reward_step"])
            reward[free] = shaping[free]
        return reward, code, hit


def contacts(y0: np.ndarray, x0: np.ndarray, dy: np.ndarray, dx: np.ndarray,
              qy: np.ndarray, qx: np.ndarray, qdy: np.ndarray, qdx: np.ndarray, radius: float,
              self_col: np.ndarray | None = None, reach: float | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Earliest contact (``t`` in [0, 1], ``inf`` for none) of each mover ``i`` (from
    ``(y0, x0)`` by ``(dy, dx)``) with any mover ``j`` (from ``(qy, qx)`` by ``(qdy, qdx)``),
    both moving uniformly during the step: the relative segment comes closer than
    ``radius``. The same formula as :func:`harness.envs.geometry.circle_contact`. Pairs
    further apart than ``radius + reach`` (``reach``: the largest relative move) at the
    start are skipped."""
    n = len(y0)
    fy = y0[:, None] - qy[None, :]
    fx = x0[:, None] - qx[None, :]
    c = fy * fy + fx * fx - radius * radius
    if self_col is not None:
        rows = np.flatnonzero(self_col >= 0)
        c[rows, self_col[rows]] = np.inf
    best = np.full(n, np.inf)
    hit = np.full(n, -1, np.int64)
    if reach is None:
        i, j = np.nonzero(np.isfinite(c))
    else:
        i, j = np.nonzero(c < (radius + reach) ** 2 - radius * radius)
    if not i.size:
        return best, hit
    fy, fx, c = fy[i, j], fx[i, j], c[i, j]
    gy = dy[i] - qdy[j]
    gx = dx[i] - qdx[j]
    t = first_contact(gy * gy + gx * gx, fy * gy + fx * gx, c)
    order = np.lexsort((t, i))  # per row, the earliest first
    i, j, t = i[order], j[order], t[order]
    first = np.ones(i.size, bool)
    first[1:] = i[1:] != i[:-1]
    i, j, t = i[first], j[first], t[first]
    ok = np.isfinite(t)
    best[i[ok]] = t[ok]
    hit[i[ok]] = j[ok]
    return best, hit


def segments_clear(land: np.ndarray, y0: np.ndarray, x0: np.ndarray, y1: np.ndarray,
                    x1: np.ndarray) -> np.ndarray:
    """Vectorised exact land check of moves (padded px; the shared traversal of
    :mod:`harness.planning`): True where no land pixel touches the segment."""
    from harness.planning import segments_clear_chunk

    ncol = np.maximum(np.ceil(np.maximum(x0, x1)) - np.floor(np.minimum(x0, x1)) - 1, 0)
    nrow = np.maximum(np.ceil(np.maximum(y0, y1)) - np.floor(np.minimum(y0, y1)) - 1, 0)
    h, w = land.shape
    return segments_clear_chunk(land, h, w, y0, x0, y1, x1, ncol.astype(np.int64),
                                 nrow.astype(np.int64))


def circle_contacts(y0: np.ndarray, x0: np.ndarray, y1: np.ndarray, x1: np.ndarray,
                    cy: np.ndarray, cx: np.ndarray, radius: float) -> np.ndarray:
    """:func:`harness.envs.geometry.circle_contact` per row (``inf`` for no contact)."""
    fy, fx = y0 - cy, x0 - cx
    c = fy * fy + fx * fx - radius * radius
    dy, dx = y1 - y0, x1 - x0
    return first_contact(dy * dy + dx * dx, fy * dy + fx * dx, c)


def first_contact(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Earliest ``t`` in [0, 1] with ``a t^2 + 2 b t + c = 0`` (a move's squared distance to a
    circle minus its radius squared): 0 where it starts inside (``c < 0``), ``inf`` for none."""
    disc = b * b - a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / a
    t = np.where((a > 0) & (disc > 0) & (t >= 0) & (t <= 1), t, np.inf)
    return np.where(c < 0, 0.0, t)
