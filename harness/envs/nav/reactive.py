"""Reactive traffic in ``harness/VesselNav-v0`` (``traffic_behaviour="colreg"``).

:class:`ReactiveTraffic` is a :class:`~harness.envs.nav.traffic.PlanTraffic` whose vessels are
a :class:`harness.reactive.RuleFollowingFleet`: the record gives each vessel's track and
timetable, the fleet decides each step from the state at its start (the own ship's position
and last move included) where every vessel goes. The plan's positions are kept per step, so
views of earlier frames, goal relabelling and :func:`~harness.envs.nav.traffic.plan_risk` see
the traffic as it sailed; record steps before the plan started are the record's.

The own ship's move of step ``t`` is swept against the vessels' moves of the same step, as with
replayed traffic; the vessels see the own ship as it was at the start of the step.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harness.colregs import metres_per_degree
from harness.dynamics import METRES_PER_DEG
from harness.envs.nav.traffic import TRAFFIC_PAINT, PlanTraffic, TrafficSettings
from harness.reactive import ColregParams, RasterWater, RuleFollowingFleet

__all__ = ["ReactiveTraffic"]

#: pixel positions of sailed steps kept (frames of views and relabelling read recent steps)
_PX_CACHE = 32


class ReactiveTraffic(PlanTraffic):
    """Traffic whose vessels keep the rules of the road (module docstring)."""

    reactive = True

    def __init__(self, core: Any, settings: TrafficSettings, ais: Any = None,
                 params: dict[str, Any] | None = None):
        super().__init__(core, settings, ais)
        self.params = ColregParams.check(params, domain_m=settings.risk_domain,
                                         horizon_s=settings.risk_horizon)
        lon0, lat0 = core.lon_min, core.lat_max
        self._o = np.array([lon0, lat0])
        self._k = metres_per_degree(core.geomap.bbox)
        # two traffic discs touch at 2 x obstacle_radius; keep a half more between centres
        sep = 1.5 * 2 * core.settings.obstacle_radius * METRES_PER_DEG
        self.fleet = RuleFollowingFleet(self.params, settings.time_step,
                                        water=RasterWater.of(core, self._o, self._k),
                                        separation_m=sep)
        tr, ids = self.tracks, self.ids
        self._start, self._len, self._off = (np.ascontiguousarray(a[ids], np.int64)
                                             for a in (tr.start, tr.length, tr.offset))
        self._nom = np.ascontiguousarray((tr.lonlat - self._o) * self._k)  # every record row, m
        self._hist: list[np.ndarray] = []  # (V, 2) metres per plan step, NaN: absent
        self._own: list[np.ndarray] = []  # own ship, metres, per plan step seen
        self._px: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # px of sailed steps
        self._rec: dict[int, np.ndarray] = {}
        from harness.reactive import primitives  # numba: loaded with the first reactive traffic

        self._kernel = primitives
        c = core
        self._frame = np.array([self._k[0], self._k[1], self._o[0], self._o[1], c.lat_max,
                                c.lon_min, c.inv_res, c.pad], float)

    # -- frames ---------------------------------------------------------------------------
    def _lonlat(self, m: np.ndarray) -> np.ndarray:
        return m / self._k + self._o

    def _record_m(self, s: int) -> np.ndarray:
        """(V, 2) metres of the record at step ``s`` (NaN: absent); the last few cached (a
        step reads its own and the next, which the next step reads again)."""
        s = int(s)
        got = self._rec.get(s)
        if got is None:
            got = self._rec[s] = self._kernel.record_at(self._nom, self._start, self._len,
                                                        self._off, s)
            if len(self._rec) > 4:
                self._rec.pop(next(iter(self._rec)))
        return got

    # -- per plan -------------------------------------------------------------------------
    def begin_plan(self) -> None:
        self.fleet.reset(len(self.ids))
        self._hist = [self.fleet.admit(self._record_m(self.s0))]
        self._own = []
        self._px = {}
        self._rec = {}

    def _advance(self, t: int, own_px: tuple[float, float]) -> None:
        """Simulate until plan step ``t + 1``, the own ship at ``own_px`` (padded px) at ``t``."""
        while len(self._hist) <= t + 1:
            n = len(self._hist) - 1  # simulate n -> n + 1
            if len(self._own) <= n:
                y, x = own_px
                c = self.core
                lon = (x - c.pad) * c.resolution + c.lon_min
                lat = c.lat_max - (y - c.pad) * c.resolution
                own = np.array([(lon - self._o[0]) * self._k[0], (lat - self._o[1]) * self._k[1]])
                self._own.extend([own] * (n + 1 - len(self._own)))
            own = self._own[n]
            own_v = (own - self._own[n - 1]) / self.settings.time_step if n else np.zeros(2)
            s = self.s0 + n
            nxt = self._record_m(s + 1)
            nom_v = (nxt - self._record_m(s)) / self.settings.time_step  # NaN: appears, leaves
            self._hist.append(self.fleet.step(self._hist[n], nxt, nom_v, own, own_v, decide=n > 0))

    def _plan_m(self, s: int) -> np.ndarray:
        n = s - self.s0
        if 0 <= n < len(self._hist):
            return self._hist[n]
        return self._record_m(s)

    def px_at(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        s = int(s)
        got = self._px.get(s)
        if got is None:
            got = self._kernel.px_of(self._plan_m(s), self._frame)
            if s - self.s0 < len(self._hist):  # sailed (or before the plan): final, kept
                if len(self._px) >= _PX_CACHE:
                    self._px.pop(next(iter(self._px)))
                self._px[s] = got
        return got

    def lonlat_at(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        m = self._plan_m(int(s))
        here = np.isfinite(m[:, 0])
        return self.ids[here], self._lonlat(m[here])

    def contact(self, t: int, y0: float, x0: float, y1: float, x1: float) -> float | None:
        self._advance(t, (y0, x0))
        return super().contact(t, y0, x0, y1, x1)

    def paint(self, views: np.ndarray, r0: int, c0: int, steps: list[int]) -> None:
        for j, s in enumerate(steps):
            y, x = self.px_at(int(s))
            self._kernel.paint_discs(views[j], y, x, self.core.r_obs_draw, r0, c0,
                                     TRAFFIC_PAINT)

    def plan_positions(self, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ll = np.stack([self._lonlat(self._plan_m(int(s))) for s in steps], axis=1)  # (V, n, 2)
        present = np.isfinite(ll[..., 0])
        return self.ids, present, ll
