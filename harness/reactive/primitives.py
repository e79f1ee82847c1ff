"""The compiled pieces of the rule-following step (numba): CPA against one or many vessels,
the water tests, the roles of rules 13 - 15, and the env's painting and record lookups.
:mod:`harness.reactive.kernel` composes them; the arithmetic is the numpy version's (see
there)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_DEG = 180.0 / math.pi


@njit(cache=True, inline="always")
def cpa(px, py, vx, vy, qx, qy, wx, wy):
    rx, ry = qx - px, qy - py
    ux, uy = wx - vx, wy - vy
    vv = ux * ux + uy * uy
    t = -(rx * ux + ry * uy) / vv if vv > 1e-12 else 0.0
    ex, ey = rx + ux * t, ry + uy * t
    return math.sqrt(ex * ex + ey * ey), t


@njit(cache=True, inline="always")
def wet(x, y, land, water):
    lon = x / water[5] + water[3]
    lat = y / water[6] + water[4]
    r = math.floor((water[1] - lat) * water[2])
    c = math.floor((lon - water[0]) * water[2])
    if r < 0 or r >= land.shape[0] or c < 0 or c >= land.shape[1]:
        return False
    return not land[int(r), int(c)]


@njit(cache=True, inline="always")
def course(vx, vy):
    return (math.atan2(vx, vy) * _DEG) % 360.0


@njit(cache=True, inline="always")
def roles(px, py, cvx, cvy, qx, qy, wx, wy, prm):
    """(give_way, stand_on, crossing) of rules 13 - 15, as ``harness.colregs.roles_matrix``."""
    lo, hi = prm[11], prm[12]
    c_i = course(cvx, cvy)
    c_j = course(wx, wy)
    true = math.atan2(qx - px, qy - py) * _DEG
    b_ij = (true - c_i) % 360.0
    b_ji = (true + 180.0 - c_j) % 360.0
    ahead = min(b_ij, 360.0 - b_ij) <= prm[9]
    dd = (c_i - c_j + 180.0) % 360.0 - 180.0
    if dd == -180.0:
        dd = 180.0
    head_on = ahead and abs(abs(dd) - 180.0) <= prm[10]
    overtaking = b_ji > lo and b_ji < hi and not head_on
    overtaken = b_ij > lo and b_ij < hi and not head_on and not overtaking
    crossing = not (head_on or overtaking or overtaken)
    still = math.sqrt(wx * wx + wy * wy) < 0.1
    give = head_on or overtaking or (crossing and b_ij > 0.0 and b_ij < lo) or still
    return give, not give, crossing


@njit(cache=True, inline="always")
def cpa_row(px, py, vx, vy, ox, oy, wx, wy, d, t):
    """``_cpa`` of one vessel against arrays of others, into ``d`` and ``t`` (SIMD)."""
    for b in range(ox.shape[0]):
        rx, ry = ox[b] - px, oy[b] - py
        ux, uy = wx[b] - vx, wy[b] - vy
        vv = ux * ux + uy * uy
        tb = -(rx * ux + ry * uy) / vv if vv > 1e-12 else 0.0
        ex, ey = rx + ux * tb, ry + uy * tb
        d[b] = math.sqrt(ex * ex + ey * ey)
        t[b] = tb


@njit(cache=True, inline="always")
def closest_risk(px, py, cx, cy, ox, oy, wx, wy, mask, domain, horizon, buf):
    """The smallest DCPA below ``domain`` within the horizon of velocity ``(cx, cy)`` from
    ``(px, py)`` against the vessels where ``mask`` (``inf``: no risk). Written over arrays
    of coordinates so that the loop compiles to SIMD (4x the scalar loop); it repeats
    :func:`cpa_row`'s arithmetic rather than call it: the fused loop is 30 % faster."""
    for b in range(ox.shape[0]):
        rx, ry = ox[b] - px, oy[b] - py
        ux, uy = wx[b] - cx, wy[b] - cy
        vv = ux * ux + uy * uy
        t = -(rx * ux + ry * uy) / vv if vv > 1e-12 else 0.0
        ex, ey = rx + ux * t, ry + uy * t
        d = math.sqrt(ex * ex + ey * ey)
        buf[b] = d if (mask[b] and d < domain and t >= 0.0 and t <= horizon) else np.inf
    dm = np.inf
    for b in range(ox.shape[0]):
        dm = min(dm, buf[b])
    return dm


@njit(cache=True, inline="always")
def wet_ahead(px, py, cx, cy, ns, dt, land, clear, water):
    """Whether ``ns`` steps of velocity ``(cx, cy)`` from ``(px, py)`` stay on water.

    ``clear``: per cell (padded by one), the distance in cells from its centre to the nearest
    cell that is not water. Points within that distance less 2.5 cells of a tested point lie in
    water cells and are skipped: the answer is the point-by-point test's, at a fraction of it
    in open water."""
    step = math.sqrt((cx * dt / water[5] * water[2]) ** 2 + (cy * dt / water[6] * water[2]) ** 2)
    s = 1
    while s <= ns:
        st = s * dt
        x, y = px + cx * st, py + cy * st
        lon = x / water[5] + water[3]
        lat = y / water[6] + water[4]
        r = math.floor((water[1] - lat) * water[2])
        c = math.floor((lon - water[0]) * water[2])
        if r < 0 or r >= land.shape[0] or c < 0 or c >= land.shape[1] or land[int(r), int(c)]:
            return False
        if step <= 0.0:
            return True  # every point is this one
        s += 1 + max(0, int((clear[int(r) + 1, int(c) + 1] - 2.5) / step))
    return True


@njit(cache=True)
def paint_discs(view, ys, xs, radius, r0, c0, lut):
    """Paint into ``view`` (whose top-left pixel is ``(r0, c0)``), through ``lut``, the
    pixels of :func:`harness.envs.views.disc_pixels_many` around each finite centre
    ``(ys, xs)`` (the same pixels: the same arithmetic)."""
    n = view.shape[0]
    k = max(math.ceil(radius), 1)
    rr = radius * radius
    for v in range(ys.shape[0]):
        y, x = ys[v], xs[v]
        if not (np.isfinite(y) and np.isfinite(x)):
            continue
        fy, fx = math.floor(y), math.floor(x)
        gy, gx = y - fy, x - fx
        for i in range(2 * k + 1):
            oi = float(i - k)
            dy = max(max(oi - gy, gy - oi - 1.0), 0.0)
            r = int(fy + oi) - r0
            if r < 0 or r >= n:
                continue
            for j in range(2 * k + 1):
                oj = float(j - k)
                dx = max(max(oj - gx, gx - oj - 1.0), 0.0)
                if dy * dy + dx * dx < rr or (i == k and j == k):
                    c = int(fx + oj) - c0
                    if 0 <= c < n:
                        view[r, c] = lut[view[r, c]]


@njit(cache=True)
def record_at(nom, start, length, offset, s):
    """(V, 2): row ``offset + s - start`` of ``nom`` per vessel present at record step ``s``
    (``start <= s < start + length``), NaN for the others."""
    V = start.shape[0]
    out = np.full((V, 2), np.nan)
    for v in range(V):
        k = s - start[v]
        if 0 <= k < length[v]:
            out[v, 0], out[v, 1] = nom[offset[v] + k, 0], nom[offset[v] + k, 1]
    return out


@njit(cache=True)
def px_of(m, frame):
    """Padded px ``(y, x)`` of metre points ``m`` (V, 2): ``lon/lat = m / k + origin``, then
    the core's ``to_px``; ``frame``: kx, ky, origin lon, origin lat, lat_max, lon_min, inv_res,
    pad (NaN stays NaN)."""
    V = m.shape[0]
    y, x = np.empty(V), np.empty(V)
    for v in range(V):
        lon = m[v, 0] / frame[0] + frame[2]
        lat = m[v, 1] / frame[1] + frame[3]
        y[v] = (frame[4] - lat) * frame[6] + frame[7]
        x[v] = (lon - frame[5]) * frame[6] + frame[7]
    return y, x
