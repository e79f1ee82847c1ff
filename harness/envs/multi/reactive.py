"""Rule-following traffic in ``harness/MultiVesselNav-v0`` (``traffic_behaviour="colreg"``).

:class:`MultiFleet` runs a :class:`harness.reactive.RuleFollowingFleet` over the episode's
scripted tracks with every controlled vessel (egos and learning AIS vessels) as an own ship:
at the start of each step the targets decide from the controlled vessels' positions and last
moves, then the step's moves are checked as with replayed traffic. Positions are kept per
step of the episode; record steps outside it are the record's.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harness.colregs import metres_per_degree
from harness.dynamics import METRES_PER_DEG
from harness.reactive import ColregParams, RasterWater, RuleFollowingFleet

__all__ = ["MultiFleet", "make_fleet"]


def make_fleet(env: Any, behaviour: str, params: dict[str, Any] | None) -> MultiFleet | None:
    """The env's rule-following traffic, or ``None`` for a replay (or no traffic)."""
    if behaviour == "replay" or env.traffic is None:
        return None
    return MultiFleet(env.traffic, env.geomap, env.time_step,
                      2 * env.core.settings.obstacle_radius * METRES_PER_DEG * 1.5,
                      ColregParams.check(params, domain_m=500.0, horizon_s=600.0),
                      core=env.core)


class MultiFleet:
    """The scripted traffic of one MultiVesselNav episode as rule-following targets."""

    def __init__(self, tracks: Any, geomap: Any, dt: float, separation_m: float,
                 params: ColregParams, core: Any = None):
        self.tracks, self.dt = tracks, float(dt)
        lon0, lat_max = geomap.bbox[0], geomap.bbox[3]
        self._o = np.array([lon0, lat_max])
        self._k = metres_per_degree(geomap.bbox)
        self._nom = (tracks.lonlat - self._o) * self._k
        water = None if core is None else RasterWater.of(core, self._o, self._k)
        self.fleet = RuleFollowingFleet(params, dt, water=water, separation_m=separation_m)
        self.ids = np.zeros(0, np.int64)
        self.s0 = 0
        self._hist: list[np.ndarray] = []
        self._own_last: np.ndarray | None = None

    def _record_m(self, s: int) -> np.ndarray:
        tr, ids = self.tracks, self.ids
        k = s - tr.start[ids]
        here = (k >= 0) & (k < tr.length[ids])
        out = np.full((len(ids), 2), np.nan)
        out[here] = self._nom[tr.offset[ids][here] + k[here]]
        return out

    def begin(self, s0: int, scripted: np.ndarray, owns: int) -> None:
        """A new episode from record step ``s0`` over the ``scripted`` tracks, with at most
        ``owns`` controlled vessels."""
        self.s0, self.ids = int(s0), np.asarray(scripted, np.int64)
        self.fleet.reset(len(self.ids), owns=max(1, owns))
        self._hist = [self.fleet.admit(self._record_m(self.s0))]
        self._own_last = None

    def advance(self, t: int, own_lonlat: np.ndarray) -> None:
        """Simulate episode step ``t`` -> ``t + 1``; ``own_lonlat``: the controlled vessels now."""
        if len(self._hist) > t + 1 or not len(self.ids):
            return
        own = (np.asarray(own_lonlat, float) - self._o) * self._k
        last = self._own_last
        own_v = (own - last) / self.dt if last is not None and last.shape == own.shape \
            else np.zeros_like(own)
        self._own_last = own
        s = self.s0 + t
        nxt = self._record_m(s + 1)
        nom_v = np.nan_to_num((nxt - self._record_m(s)) / self.dt)
        self._hist.append(self.fleet.step(self._hist[t], nxt, nom_v, own if len(own) else None,
                                          own_v if len(own) else None, decide=t > 0))

    def _at(self, s: int) -> np.ndarray:
        n = s - self.s0
        return self._hist[n] if 0 <= n < len(self._hist) else self._record_m(s)

    def present(self, s: int) -> tuple[np.ndarray, np.ndarray]:
        """``(track ids, lon/lat)`` of the vessels present at record step ``s``."""
        m = self._at(s)
        here = np.isfinite(m[:, 0])
        return self.ids[here], m[here] / self._k + self._o

    def positions(self, s: int, ids: np.ndarray) -> np.ndarray:
        """Lon/lat at ``s`` of tracks ``ids`` (one absent at ``s``: where it is at ``s + 1``)."""
        rows = np.searchsorted(self.ids, ids)
        m = self._at(s)[rows]
        later = ~np.isfinite(m[:, 0])
        if later.any():
            m[later] = self._at(s + 1)[rows[later]]
        return m / self._k + self._o
