"""The numpy version of :class:`harness.reactive.RuleFollowingFleet`'s step: the oracle the
compiled kernel (:mod:`harness.reactive.kernel`) is compared with
(``tests/envs/test_reactive_kernel.py``). Same algorithm, same arithmetic, in array
operations; ~20x slower at 50 vessels."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from harness.colregs import RULE_TABLE, roles_matrix
from harness.reactive import (
    _SPEEDS,
    _TURNS,
    FOLLOW,
    GIVE_WAY,
    LAST_MOMENT,
    UNDER_WAY,
    ColregParams,
    RuleFollowingFleet,
)


def _rotate(v: np.ndarray, deg: np.ndarray) -> np.ndarray:
    """``v`` (..., 2) east/north turned ``deg`` degrees clockwise (to starboard)."""
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return np.stack([v[..., 0] * c + v[..., 1] * s, -v[..., 0] * s + v[..., 1] * c], axis=-1)


def _cpa(p: np.ndarray, v: np.ndarray, q: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(DCPA, TCPA) of vessels at ``p`` with velocity ``v`` against ``q`` with ``w``
    (``(..., 2)``, broadcast over leading axes; by components: a sum over an axis of 2 is
    slow in numpy)."""
    rx, ry = q[..., 0] - p[..., 0], q[..., 1] - p[..., 1]
    vx, vy = w[..., 0] - v[..., 0], w[..., 1] - v[..., 1]
    vv = vx * vx + vy * vy
    moving = vv > 1e-12
    t = np.where(moving, -(rx * vx + ry * vy) / np.where(moving, vv, 1.0), 0.0)
    ex, ey = rx + vx * t, ry + vy * t
    return np.sqrt(ex * ex + ey * ey), t


def _owns(own_pos: np.ndarray | None, own_vel: np.ndarray | None
          ) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The own ships as ``(K, 2)`` positions and velocities (``None``: none)."""
    if own_pos is None:
        return None, None
    pos = np.atleast_2d(np.asarray(own_pos, float))
    vel = np.zeros_like(pos) if own_vel is None else np.atleast_2d(np.asarray(own_vel, float))
    return pos, vel


class NumpyFleet:
    """The rule-following targets of one plan (module docstring), vectorised over vessels.

    ``water(points)`` says which ``(n, 2)`` metre points are water (a manoeuvre must not run
    aground); ``dt`` is seconds per step; ``separation_m``: the distance between centres below
    which a target stops rather than move nearer to a vessel (the last resort), and within
    which of another vessel a target whose record starts waits to enter. :meth:`reset`
    starts a plan; :meth:`step` moves every target one step and returns the new positions.
    """

    def __init__(self, params: ColregParams, dt: float,
                 water: Callable[[np.ndarray], np.ndarray] | None = None,
                 separation_m: float = 0.0):
        self.p, self.dt, self.water = params, float(dt), water
        self.separation_m = float(separation_m)  # no two vessels' centres nearer (0: off)
        self.actions = 0  # manoeuvres started this plan (for tests and the record)
        self.reset(0)

    reset = RuleFollowingFleet.reset  # the same state

    def step(self, pos: np.ndarray, nominal_next: np.ndarray, nominal_vel: np.ndarray,
             own_pos: np.ndarray | None, own_vel: np.ndarray | None, *,
             decide: bool = True) -> np.ndarray:
        """Positions after one step. ``pos`` (V, 2): the targets now (NaN: absent);
        ``nominal_next`` (V, 2): their record's position at the next step (NaN: gone then);
        ``nominal_vel`` (V, 2): the record's velocity there; ``own_pos`` / ``own_vel``: the own
        ship now and its last velocity, ``(2,)``, or ``(K, 2)`` for K own ships, K at most
        :meth:`reset`'s ``owns`` (``None``: no own ship); ``decide=False``: sail the record and
        only note the velocities (a plan's first step)."""
        P, dt = self.p, self.dt
        nominal_vel = np.where(np.isfinite(nominal_vel), nominal_vel, 0.0)
        own_pos, own_vel = _owns(own_pos, own_vel)
        here = np.isfinite(pos[:, 0])
        out = nominal_next.copy()  # a vessel appearing or sailing its record
        live = np.flatnonzero(here & np.isfinite(nominal_next[:, 0]))
        gone = ~here
        self.mode[gone] = FOLLOW
        self.trig[gone] = False
        self.astern[gone] = False
        if not live.size:
            self.vel = np.zeros_like(out)
            return self._admit(out, live, own_pos, own_vel)
        p = pos[live]
        n = len(live)
        v_des = (nominal_next[live] - p) / dt
        u_vec = nominal_vel[live]
        u = np.sqrt((u_vec ** 2).sum(1))
        cap = np.maximum(P.catch_up * u, UNDER_WAY)
        sp = np.sqrt((v_des ** 2).sum(1))
        over = sp > cap
        v_des[over] *= (cap[over] / sp[over])[:, None]
        if not decide:  # watch: sail the record, keep apart
            self.mode[:] = FOLLOW
            return self._move(out, live, p, v_des, np.zeros(n, np.int8), nominal_next, own_pos,
                              own_vel)
        # everyone else on straight lines at the velocity of their last step
        others_p, others_v = p, self.vel[live]
        cols = live
        if own_pos is not None:
            others_p = np.vstack([p, own_pos])
            others_v = np.vstack([others_v, own_vel])
            cols = np.append(live, len(self.mode) + np.arange(len(own_pos)))
        me = np.arange(n)
        mode = self.mode[live]
        held = self.held[live]
        follow = mode == FOLLOW
        intent = np.where(follow[:, None], v_des, held)
        d, t = _cpa(p[:, None], intent[:, None], others_p[None], others_v[None])
        risky = (d < P.domain_m) & (t >= 0.0) & (t <= P.horizon_s)
        risky[me, me] = False
        any_risk = risky.any(1)
        new_v = intent.copy()
        choose = np.zeros(n, bool)
        trig = self.trig[live][:, cols]
        astern = self.astern[live][:, cols]
        # -- in an encounter: hold, re-choose, or rejoin the track (rule 8(d)) -------------
        nf = np.flatnonzero(~follow)
        if nf.size:
            trig[nf] |= risky[nf]
            dd, tt = _cpa(p[nf, None], v_des[nf, None], others_p[None], others_v[None])
            still = (dd < P.exit_factor * P.domain_m) & (tt >= 0.0) & (tt <= P.horizon_s)
            still[np.arange(nf.size), nf] = False
            # past and clear: opening from every vessel kept clear of, on the held course and
            # on the way back, and no risk on the way back
            past = ~(trig[nf] & ((t[nf] >= 0.0) | (tt >= 0.0))).any(1) & ~still.any(1)
            rejoin = nf[past]
            mode[rejoin] = FOLLOW
            new_v[rejoin] = v_des[rejoin]
            trig[rejoin] = False
            astern[rejoin] = False
            # the held manoeuvre no longer clears: choose again (hysteresis: not for a risk
            # that stays within the domain's outer band, DCPA >= domain / exit_factor)
            worse = ((d[nf] < P.domain_m / P.exit_factor) & risky[nf]).any(1)
            choose[nf[~past & worse]] = True
            if self.water is not None:  # a held course that meets the shore: choose again
                ahead = ~self.water(p[nf] + held[nf] * (2 * dt))
                choose[nf[~past & ahead]] = True
        # -- a new risk: the roles decide (rules 13 - 17) ------------------------------------
        fr = np.flatnonzero(follow & any_risk)
        if fr.size:
            course_v = np.where((u[fr, None] > UNDER_WAY), u_vec[fr], v_des[fr])
            give, stand, crossing = roles_matrix(p[fr], course_v, others_p, others_v, RULE_TABLE)
            r = risky[fr]
            gw = (r & give).any(1)
            crit = (r & stand & (d[fr] < P.critical_m) & (t[fr] < RULE_TABLE.stand_on_act_s)).any(1)
            act = gw | crit  # otherwise rule 17(a): keep course and speed
            rows = fr[act]
            mode[fr[gw]] = GIVE_WAY
            mode[fr[~gw & crit]] = LAST_MOMENT
            trig[rows] = r[act]
            astern[rows] = (r & give & crossing & gw[:, None])[act]
            choose[rows] = True
            self.actions += int(act.sum())
        rows = np.flatnonzero(choose)
        if rows.size:
            new_v[rows] = self._choose(p[rows], u_vec[rows], v_des[rows], rows, others_p,
                                       others_v, held[rows], ~follow[rows], astern[rows])
        self.mode[live] = mode
        self.held[live] = new_v
        tr_full = self.trig[live]
        tr_full[:, cols] = trig
        self.trig[live] = tr_full
        as_full = self.astern[live]
        as_full[:, cols] = astern
        self.astern[live] = as_full
        return self._move(out, live, p, new_v, mode, nominal_next, own_pos, own_vel)

    def _choose(self, p: np.ndarray, u_nom: np.ndarray, v_des: np.ndarray, me: np.ndarray,
                others_p: np.ndarray, others_v: np.ndarray, held: np.ndarray,
                has_held: np.ndarray, astern: np.ndarray) -> np.ndarray:
        """Per row: the held manoeuvre (where ``has_held``) if it still clears, else the first
        manoeuvre of :data:`MANOEUVRES` (from the record's course and speed) that clears
        every risk, passes astern of the vessels of its ``astern`` row (rule 15) and stays on
        water; else the first that clears and stays on water; else the one with the largest
        smallest DCPA on water; else stop."""
        P = self.p
        k = len(p)
        # only vessels that could come within the domain inside the horizon
        speed = np.sqrt((others_v ** 2).sum(1))
        top = float(np.sqrt((np.vstack([u_nom, v_des, held]) ** 2).sum(1)).max(initial=0.0))
        gap = np.sqrt(((p[:, None] - others_p[None]) ** 2).sum(2))  # (k, m)
        reach = (gap < P.domain_m + (top + speed[None]) * P.horizon_s).any(0)
        reach[me] = True
        keep = np.flatnonzero(reach)
        where = np.searchsorted(keep, me)
        others_p, others_v, astern = others_p[keep], others_v[keep], astern[:, keep]
        me = where
        base = np.where((np.sqrt((u_nom ** 2).sum(1)) > UNDER_WAY)[:, None], u_nom, v_des)
        cands = _rotate(base[:, None, :], _TURNS[None, :]) * _SPEEDS[None, :, None]  # (k, C, 2)
        first = np.where(has_held[:, None], held, cands[:, 0])
        cands = np.concatenate([first[:, None], cands], axis=1)  # (k, C + 1, 2)
        d, t = _cpa(p[:, None, None], cands[:, :, None], others_p[None, None], others_v[None, None])
        risk = (d < P.domain_m) & (t >= 0.0) & (t <= P.horizon_s)
        risk[np.arange(k), :, me] = False
        clear = ~risk.any(2)
        wet = self._on_water(p, cands)
        ok = clear & wet
        if astern.any():
            tt = np.maximum(t, 0.0)[..., None]
            rel = (p[:, None, None] + cands[:, :, None] * tt) - (others_p[None, None] + others_v[None, None] * tt)
            behind = ((rel * others_v[None, None]).sum(-1) < 0.0) | ~astern[:, None, :]
            best = ok & behind.all(2)
        else:
            best = ok
        dmin = np.where(risk, d, np.inf).min(2)
        dmin = np.where(wet, dmin, -1.0)
        pick = np.where(best.any(1), best.argmax(1),
                        np.where(ok.any(1), ok.argmax(1), dmin.argmax(1)))
        out = cands[np.arange(k), pick]
        out[~ok.any(1) & (dmin.max(1) < 0)] = 0.0  # every way out runs aground: stop
        return out

    def _on_water(self, p: np.ndarray, cands: np.ndarray) -> np.ndarray:
        """(k, C): whether each candidate of each row keeps ``lookahead_s`` of water ahead."""
        if self.water is None:
            return np.ones(cands.shape[:2], bool)
        n = max(1, math.ceil(self.p.lookahead_s / self.dt))
        steps = np.arange(1, n + 1) * self.dt
        pts = p[:, None, None] + cands[:, :, None] * steps[None, None, :, None]  # (k, C, n, 2)
        return self.water(pts.reshape(-1, 2)).reshape(cands.shape[:2] + (n,)).all(2)

    def _move(self, out: np.ndarray, live: np.ndarray, p: np.ndarray, new_v: np.ndarray,
              mode: np.ndarray, nominal_next: np.ndarray, own_pos: np.ndarray | None,
              own_vel: np.ndarray | None) -> np.ndarray:
        """Move the ``live`` targets by ``new_v`` (kept apart), let waiting ones enter."""
        new_v = self._separate(p, new_v, own_pos, own_vel)
        moved = p + new_v * self.dt
        if self.water is not None:  # a manoeuvre never runs aground: it stops at the shore
            off = (mode != FOLLOW) & ~self.water(moved)
            if off.any():
                new_v[off] = 0.0
                moved[off] = p[off]
        # on the track: the record's position exactly (a replay until a risk arises)
        on_track = (mode == FOLLOW) & (np.linalg.norm(moved - nominal_next[live], axis=1) < 1e-6)
        moved[on_track] = nominal_next[live][on_track]
        out[live] = moved
        vel = np.zeros_like(out)
        vel[live] = new_v
        self.vel = vel
        return self._admit(out, live, own_pos, own_vel)

    def admit(self, pos: np.ndarray, own_pos: np.ndarray | None = None) -> np.ndarray:
        """``pos`` (V, 2) at a plan's start without the vessels that lie within the
        separation of one before them or of the own ship (NaN: they enter once clear)."""
        return self._admit(pos, np.zeros(0, np.intp), *_owns(own_pos, None))

    def _admit(self, out: np.ndarray, placed: np.ndarray, own_pos: np.ndarray | None,
               own_vel: np.ndarray | None) -> np.ndarray:
        """A vessel whose record starts (or that waits to enter) enters where it is clear of
        every vessel placed and of the own ship; otherwise it waits (NaN)."""
        S = self.separation_m
        if S <= 0:
            return out
        fresh = np.isfinite(out[:, 0])
        fresh[placed] = False
        if not fresh.any():
            return out
        taken = [out[placed]]
        if own_pos is not None:
            taken.append(np.vstack([own_pos, own_pos + own_vel * self.dt]))
        kept = np.concatenate(taken)
        for i in np.flatnonzero(fresh).tolist():
            if len(kept) and (((kept - out[i]) ** 2).sum(1) < S * S).any():
                out[i] = np.nan
                self.mode[i] = FOLLOW
                self.vel[i] = 0.0
                continue
            kept = np.vstack([kept, out[i][None]])
        return out

    def _separate(self, p: np.ndarray, v: np.ndarray, own_pos: np.ndarray | None,
                  own_vel: np.ndarray | None) -> np.ndarray:
        """``v`` with every target stopped whose move this step would bring it nearer than
        the separation to another vessel's move (the own ship's at its last velocity):
        the last resort of rule 17(b), so that targets never touch each other."""
        S = self.separation_m
        if S <= 0 or len(p) < 1:
            return v
        n = len(p)
        P0 = p if own_pos is None else np.vstack([p, own_pos])
        V0 = v if own_pos is None else np.vstack([v, own_vel])
        # only pairs that one step can bring within the separation
        reach = np.sqrt((V0 ** 2).sum(1)) * self.dt
        dx = P0[:, 0, None] - P0[None, :, 0]
        dy = P0[:, 1, None] - P0[None, :, 1]
        d0 = np.sqrt(dx * dx + dy * dy)
        near = d0 < S + reach[:, None] + reach[None, :]
        near[np.tril_indices(len(P0))] = False
        i, j = np.nonzero(near)
        if not i.size:
            return v
        v = v.copy()
        V = V0.copy()
        V[:n] = v
        r0 = P0[i] - P0[j]
        d0 = d0[i, j]
        for _ in range(n + 1):
            dv = (V[i] - V[j]) * self.dt
            vv = (dv ** 2).sum(1)
            t = np.clip(-(r0 * dv).sum(1) / np.where(vv > 1e-12, vv, 1.0), 0.0, 1.0)
            dmin = np.sqrt(((r0 + dv * t[:, None]) ** 2).sum(1))
            bad = (dmin < S) & (dmin < d0 - 1e-6)  # closing in below the separation
            if not bad.any():
                break
            ends = np.concatenate([i[bad], j[bad]])
            ends = ends[(ends < n)]
            ends = ends[np.abs(V[ends]).sum(1) > 0]
            if not ends.size:
                break  # only the own ship moves into them: nothing a target can do
            V[ends] = 0.0
        return V[:n]
