"""The compiled step of :class:`harness.reactive.RuleFollowingFleet` (numba).

One function, :func:`fleet_step`, does per step what the module docstring of
:mod:`harness.reactive` says, in loops over vessels instead of numpy arrays: with 50 vessels
numpy spent ~1.6 ms a step in the overhead of a few hundred small array operations, 19x the
replayed env step (lab note ``2026-12-25-reactive-traffic``). The arithmetic is the numpy
version's, operation for operation (no fastmath), so a run gives the same positions; only the
bearings' ``atan2`` comes from libm instead of numpy's SIMD loops, which can differ in the last
bit (``tests/envs/test_reactive_kernel.py`` compares the two on random traffic). The first
use on a machine compiles it (~20 s, once: numba caches the machine code in ``__pycache__``).

State arrays (``mode``, ``held``, ``vel``, ``trig``, ``astern``) are updated in place.
``prm`` holds, in order: domain_m, horizon_s, exit_factor, critical_m, catch_up,
lookahead_s, dt, separation_m, stand_on_act_s, head_on_bearing, head_on_course, stern_lo,
stern_hi. ``water``: lon_min, lat_max, inv_res, origin lon, origin lat, metres per degree
east, north (a point in metres is water where ``land`` is False at its cell).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from harness.reactive import FOLLOW, GIVE_WAY, LAST_MOMENT, UNDER_WAY  # one definition
from harness.reactive.primitives import closest_risk, cpa, cpa_row, roles, wet, wet_ahead


@njit(cache=True)
def admit(out, placed, n_placed, own_p, own_v, mode, vel, sep, dt):
    """A vessel whose record starts (or that waits) enters where it is clear of every vessel
    placed (``placed[:n_placed]``) and of the own ships; otherwise it waits (NaN)."""
    if sep <= 0:
        return
    V, K = out.shape[0], own_p.shape[0]
    is_placed = np.zeros(V, np.bool_)
    for a in range(n_placed):
        is_placed[placed[a]] = True
    kept = np.empty((n_placed + 2 * K + V, 2))
    nk = 0
    for a in range(n_placed):
        kept[nk, 0], kept[nk, 1] = out[placed[a], 0], out[placed[a], 1]
        nk += 1
    for k in range(K):
        kept[nk, 0], kept[nk, 1] = own_p[k, 0], own_p[k, 1]
        nk += 1
    for k in range(K):
        kept[nk, 0] = own_p[k, 0] + own_v[k, 0] * dt
        kept[nk, 1] = own_p[k, 1] + own_v[k, 1] * dt
        nk += 1
    s2 = sep * sep
    for i in range(V):
        if is_placed[i] or not np.isfinite(out[i, 0]):
            continue
        blocked = False
        for b in range(nk):
            dx, dy = kept[b, 0] - out[i, 0], kept[b, 1] - out[i, 1]
            if dx * dx + dy * dy < s2:
                blocked = True
                break
        if blocked:
            out[i, 0] = out[i, 1] = np.nan
            mode[i] = FOLLOW
            vel[i, 0] = vel[i, 1] = 0.0
        else:
            kept[nk, 0], kept[nk, 1] = out[i, 0], out[i, 1]
            nk += 1


@njit(cache=True)
def _separate(p, v, own_p, own_v, sep, dt):
    """``v`` with every target stopped whose move would bring it nearer than ``sep`` to
    another vessel's move (the last resort of rule 17(b))."""
    n, K = p.shape[0], own_p.shape[0]
    V = np.empty((n + K, 2))
    V[:n] = v
    V[n:] = own_v
    if sep <= 0 or n < 1:
        return V[:n].copy()
    N = n + K
    P0 = np.empty((N, 2))
    P0[:n] = p
    P0[n:] = own_p
    reach = np.empty(N)
    for i in range(N):
        reach[i] = math.sqrt(V[i, 0] * V[i, 0] + V[i, 1] * V[i, 1]) * dt
    cap = N * (N - 1) // 2
    pi, pj = np.empty(cap, np.int64), np.empty(cap, np.int64)
    r0 = np.empty((cap, 2))
    d0 = np.empty(cap)
    m = 0
    for i in range(N):
        for j in range(i + 1, N):
            dx, dy = P0[i, 0] - P0[j, 0], P0[i, 1] - P0[j, 1]
            lim = sep + reach[i] + reach[j]
            if dx * dx + dy * dy > lim * lim * (1.0 + 1e-9):
                continue  # clearly apart (the exact test below decides near the limit)
            d = math.sqrt(dx * dx + dy * dy)
            if d < lim:
                pi[m], pj[m], d0[m] = i, j, d
                r0[m, 0], r0[m, 1] = P0[i, 0] - P0[j, 0], P0[i, 1] - P0[j, 1]
                m += 1
    if m == 0:
        return V[:n].copy()
    stop = np.zeros(N, np.bool_)
    for _ in range(n + 1):
        any_bad = False
        stop[:] = False
        for q in range(m):
            i, j = pi[q], pj[q]
            dvx, dvy = (V[i, 0] - V[j, 0]) * dt, (V[i, 1] - V[j, 1]) * dt
            vv = dvx * dvx + dvy * dvy
            t = -(r0[q, 0] * dvx + r0[q, 1] * dvy) / (vv if vv > 1e-12 else 1.0)
            t = min(max(t, 0.0), 1.0)
            ex, ey = r0[q, 0] + dvx * t, r0[q, 1] + dvy * t
            dmin = math.sqrt(ex * ex + ey * ey)
            if dmin < sep and dmin < d0[q] - 1e-6:
                any_bad = True
                for e in (i, j):
                    if e < n and abs(V[e, 0]) + abs(V[e, 1]) > 0:
                        stop[e] = True
        if not any_bad:
            break
        if not stop.any():
            break  # only the own ship moves into them: nothing a target can do
        for e in range(n):
            if stop[e]:
                V[e, 0] = V[e, 1] = 0.0
    return V[:n].copy()


@njit(cache=True)
def _choose(rows, p, u_vec, v_des, held_l, follow, astern, L, col, op, ov, ox, oy, wx, wy, prm,
            turn_c, turn_s,
            speeds, land, clear, water, has_water):
    """New velocities of ``rows`` (local indices): the held manoeuvre if it still clears,
    else the first of the manoeuvre grid that clears every risk, passes astern where rule 15
    asks and stays on water; else the first that clears on water; else the largest smallest
    DCPA on water; else stop."""
    domain, horizon, dt, lookahead = prm[0], prm[1], prm[6], prm[5]
    k, M = rows.shape[0], op.shape[0]
    C = turn_c.shape[0] + 1
    out = np.empty((k, 2))
    top = 0.0
    for r in range(k):
        a = rows[r]
        for vx, vy in ((u_vec[a, 0], u_vec[a, 1]), (v_des[a, 0], v_des[a, 1]),
                       (held_l[a, 0], held_l[a, 1])):
            top = max(top, math.sqrt(vx * vx + vy * vy))
    reach = np.zeros(M, np.bool_)
    for b in range(M):
        spd = math.sqrt(ov[b, 0] * ov[b, 0] + ov[b, 1] * ov[b, 1])
        lim = domain + (top + spd) * horizon
        lim2 = lim * lim
        for r in range(k):
            a = rows[r]
            dx, dy = p[a, 0] - op[b, 0], p[a, 1] - op[b, 1]
            g2 = dx * dx + dy * dy
            if g2 < lim2 * (1.0 - 1e-9) or (g2 < lim2 * (1.0 + 1e-9)
                                            and math.sqrt(g2) < lim):  # exact near the limit
                reach[b] = True
                break
    for r in range(k):
        reach[rows[r]] = True
    ns = max(1, math.ceil(lookahead / dt))
    cands = np.empty((C, 2))
    mask = reach.copy()
    buf = np.empty(M)
    dmin = np.empty(C)
    afloat = np.empty(C, np.int8)  # per candidate: -1 not tested, 0 runs aground, 1 stays afloat
    for r in range(k):
        a = rows[r]
        ux, uy = u_vec[a, 0], u_vec[a, 1]
        if math.sqrt(ux * ux + uy * uy) > UNDER_WAY:
            bx, by = ux, uy
        else:
            bx, by = v_des[a, 0], v_des[a, 1]
        for c in range(1, C):
            cs, sn, sp = turn_c[c - 1], turn_s[c - 1], speeds[c - 1]
            cands[c, 0] = (bx * cs + by * sn) * sp
            cands[c, 1] = (-bx * sn + by * cs) * sp
        if not follow[a]:
            cands[0, 0], cands[0, 1] = held_l[a, 0], held_l[a, 1]
        else:
            cands[0, 0], cands[0, 1] = cands[1, 0], cands[1, 1]
        px, py = p[a, 0], p[a, 1]
        mask[a] = False
        pick = -1
        for c in range(C):  # the first that clears, on water, astern where asked
            cx, cy = cands[c, 0], cands[c, 1]
            dmin[c] = closest_risk(px, py, cx, cy, ox, oy, wx, wy, mask, domain, horizon, buf)
            afloat[c] = -1
            if dmin[c] < np.inf:
                continue
            afloat[c] = 1 if not has_water or wet_ahead(px, py, cx, cy, ns, dt, land, clear,
                                                      water) else 0
            if afloat[c] == 0:
                continue
            if pick < 0:
                pick = c  # the first that clears on water, should none pass astern
            behind = True
            for b in range(M):
                if mask[b] and astern[L[a], col[b]]:
                    d, t = cpa(px, py, cx, cy, op[b, 0], op[b, 1], ov[b, 0], ov[b, 1])
                    tt = max(t, 0.0)
                    rx = (px + cx * tt) - (op[b, 0] + ov[b, 0] * tt)
                    ry = (py + cy * tt) - (op[b, 1] + ov[b, 1] * tt)
                    if not (rx * ov[b, 0] + ry * ov[b, 1] < 0.0):
                        behind = False
                        break
            if behind:
                pick = c
                break
        mask[a] = reach[a]
        if pick < 0:  # none clears: the largest smallest DCPA on water
            best_d = -np.inf
            for c in range(C):
                if dmin[c] <= best_d:
                    continue  # cannot win, afloat or not
                if afloat[c] < 0:
                    cx, cy = cands[c, 0], cands[c, 1]
                    afloat[c] = 1 if not has_water or wet_ahead(px, py, cx, cy, ns, dt, land,
                                                              clear, water) else 0
                dm = dmin[c] if afloat[c] == 1 else -1.0
                if dm > best_d:
                    best_d, pick = dm, c
            if best_d < 0:
                out[r, 0] = out[r, 1] = 0.0  # every way out runs aground: stop
                continue
        out[r, 0], out[r, 1] = cands[pick, 0], cands[pick, 1]
    return out


@njit(cache=True)
def fleet_step(pos, nxt, nom_v, own_p, own_v, decide, mode, held, vel, trig, astern, prm,
               turn_c, turn_s, speeds, land, clear, water, has_water):
    """Positions after one step, and the number of manoeuvres started (module docstring)."""
    domain, horizon, exit_f, critical, catch_up = prm[0], prm[1], prm[2], prm[3], prm[4]
    dt, sep, stand_act = prm[6], prm[7], prm[8]
    V, K = pos.shape[0], own_p.shape[0]
    out = nxt.copy()
    L = np.empty(V, np.int64)
    n = 0
    for i in range(V):
        if not np.isfinite(pos[i, 0]):
            mode[i] = FOLLOW
            trig[i, :] = False
            astern[i, :] = False
        elif np.isfinite(nxt[i, 0]):
            L[n] = i
            n += 1
    L = L[:n]
    if n == 0:
        vel[:] = 0.0
        admit(out, L, 0, own_p, own_v, mode, vel, sep, dt)
        return out, 0
    p = np.empty((n, 2))
    v_des = np.empty((n, 2))
    u_vec = np.empty((n, 2))
    u = np.empty(n)
    for a in range(n):
        i = L[a]
        p[a, 0], p[a, 1] = pos[i, 0], pos[i, 1]
        vx, vy = (nxt[i, 0] - p[a, 0]) / dt, (nxt[i, 1] - p[a, 1]) / dt
        ux, uy = nom_v[i, 0], nom_v[i, 1]
        ux = ux if np.isfinite(ux) else 0.0  # a vessel appearing or leaving
        uy = uy if np.isfinite(uy) else 0.0
        u_vec[a, 0], u_vec[a, 1] = ux, uy
        u[a] = math.sqrt(ux * ux + uy * uy)
        cap = max(catch_up * u[a], UNDER_WAY)
        sp = math.sqrt(vx * vx + vy * vy)
        if sp > cap:
            f = cap / sp
            vx, vy = vx * f, vy * f
        v_des[a, 0], v_des[a, 1] = vx, vy
    mode_l = np.zeros(n, np.int8)
    if not decide:  # watch: sail the record, keep apart
        mode[:] = FOLLOW
        return _move(out, L, p, v_des, mode_l, nxt, own_p, own_v, mode, vel, prm, land, water,
                     has_water), 0
    M = n + K
    op = np.empty((M, 2))
    ov = np.empty((M, 2))
    col = np.empty(M, np.int64)
    for a in range(n):
        op[a, 0], op[a, 1] = p[a, 0], p[a, 1]
        ov[a, 0], ov[a, 1] = vel[L[a], 0], vel[L[a], 1]
        col[a] = L[a]
    for k in range(K):
        op[n + k, 0], op[n + k, 1] = own_p[k, 0], own_p[k, 1]
        ov[n + k, 0], ov[n + k, 1] = own_v[k, 0], own_v[k, 1]
        col[n + k] = V + k
    follow = np.empty(n, np.bool_)
    intent = np.empty((n, 2))
    for a in range(n):
        mode_l[a] = mode[L[a]]
        follow[a] = mode_l[a] == FOLLOW
        src = v_des if follow[a] else held
        j = a if follow[a] else L[a]
        intent[a, 0], intent[a, 1] = src[j, 0], src[j, 1]
    d = np.empty((n, M))
    t = np.empty((n, M))
    risky = np.zeros((n, M), np.bool_)
    ox, oy = op[:, 0].copy(), op[:, 1].copy()
    wx, wy = ov[:, 0].copy(), ov[:, 1].copy()
    for a in range(n):
        cpa_row(p[a, 0], p[a, 1], intent[a, 0], intent[a, 1], ox, oy, wx, wy, d[a], t[a])
        da, ta, ra = d[a], t[a], risky[a]
        for b in range(M):
            ra[b] = da[b] < domain and ta[b] >= 0.0 and ta[b] <= horizon
        ra[a] = False
    new_v = intent.copy()
    choose = np.zeros(n, np.bool_)
    actions = 0
    dd_b, tt_b = np.empty(M), np.empty(M)
    for a in range(n):
        if follow[a]:
            continue
        # in an encounter: hold, re-choose, or rejoin the track (rule 8(d))
        tr = trig[L[a]]
        past, worse = True, False
        for b in range(M):
            tr[col[b]] = tr[col[b]] or risky[a, b]
            if d[a, b] < domain / exit_f and risky[a, b]:
                worse = True
            if tr[col[b]] and t[a, b] >= 0.0:
                past = False  # not yet opening from one kept clear of
        if past:  # and on the way back?
            cpa_row(p[a, 0], p[a, 1], v_des[a, 0], v_des[a, 1], ox, oy, wx, wy, dd_b, tt_b)
            for b in range(M):
                dd, tt = dd_b[b], tt_b[b]
                if b != a and dd < exit_f * domain and tt >= 0.0 and tt <= horizon:
                    past = False  # still a risk on the way back
                    break
                if tr[col[b]] and tt >= 0.0:
                    past = False  # the way back closes on one kept clear of
                    break
        if past:
            mode_l[a] = FOLLOW
            new_v[a, 0], new_v[a, 1] = v_des[a, 0], v_des[a, 1]
            for b in range(M):
                trig[L[a], col[b]] = False
                astern[L[a], col[b]] = False
            continue
        if worse:
            choose[a] = True
        elif has_water and not wet(p[a, 0] + held[L[a], 0] * (2 * dt),
                                    p[a, 1] + held[L[a], 1] * (2 * dt), land, water):
            choose[a] = True  # a held course that meets the shore: choose again
    give_cross = np.zeros(M, np.bool_)
    for a in range(n):
        if not follow[a]:
            continue
        at_risk = False
        for b in range(M):
            at_risk = at_risk or risky[a, b]
        if not at_risk:
            continue
        # a new risk: the roles decide (rules 13 - 17)
        if u[a] > UNDER_WAY:
            cvx, cvy = u_vec[a, 0], u_vec[a, 1]
        else:
            cvx, cvy = v_des[a, 0], v_des[a, 1]
        gw, crit = False, False
        for b in range(M):
            if not risky[a, b]:
                continue
            give, stand, crossing = roles(p[a, 0], p[a, 1], cvx, cvy, op[b, 0], op[b, 1],
                                           ov[b, 0], ov[b, 1], prm)
            gw = gw or give
            crit = crit or (stand and d[a, b] < critical and t[a, b] < stand_act)
            give_cross[b] = give and crossing
        if not (gw or crit):
            continue  # rule 17(a): keep course and speed
        mode_l[a] = GIVE_WAY if gw else LAST_MOMENT
        for b in range(M):
            trig[L[a], col[b]] = risky[a, b]
            astern[L[a], col[b]] = gw and risky[a, b] and give_cross[b]  # rule 15: pass astern
        choose[a] = True
        actions += 1
    rows = np.flatnonzero(choose)
    if rows.shape[0]:
        held_l = np.empty((n, 2))
        for a in range(n):
            held_l[a, 0], held_l[a, 1] = held[L[a], 0], held[L[a], 1]
        got = _choose(rows, p, u_vec, v_des, held_l, follow, astern, L, col, op, ov, ox, oy, wx, wy,
                      prm, turn_c,
                      turn_s, speeds, land, clear, water, has_water)
        for r in range(rows.shape[0]):
            new_v[rows[r], 0], new_v[rows[r], 1] = got[r, 0], got[r, 1]
    for a in range(n):
        i = L[a]
        mode[i] = mode_l[a]
        held[i, 0], held[i, 1] = new_v[a, 0], new_v[a, 1]
    return _move(out, L, p, new_v, mode_l, nxt, own_p, own_v, mode, vel, prm, land, water,
                 has_water), actions


@njit(cache=True)
def _move(out, L, p, new_v, mode_l, nxt, own_p, own_v, mode, vel, prm, land, water,
          has_water):
    """Move the live targets by ``new_v`` (kept apart), let waiting ones enter."""
    dt, sep = prm[6], prm[7]
    n = L.shape[0]
    v = _separate(p, new_v, own_p, own_v, sep, dt)
    vel[:] = 0.0
    for a in range(n):
        i = L[a]
        mx, my = p[a, 0] + v[a, 0] * dt, p[a, 1] + v[a, 1] * dt
        if has_water and mode_l[a] != FOLLOW and not wet(mx, my, land, water):
            v[a, 0] = v[a, 1] = 0.0  # a manoeuvre never runs aground: it stops at the shore
            mx, my = p[a, 0], p[a, 1]
        if mode_l[a] == FOLLOW:  # on the track: the record's position exactly
            dx, dy = mx - nxt[i, 0], my - nxt[i, 1]
            if math.sqrt(dx * dx + dy * dy) < 1e-6:
                mx, my = nxt[i, 0], nxt[i, 1]
        out[i, 0], out[i, 1] = mx, my
        vel[i, 0], vel[i, 1] = v[a, 0], v[a, 1]
    admit(out, L, n, own_p, own_v, mode, vel, sep, dt)
    return out
