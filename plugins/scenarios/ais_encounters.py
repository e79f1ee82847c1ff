"""``ais-encounters``: close-quarters situations mined from an AIS file.

The AIS reports are read, cleaned against the map and resampled to ``sample_step`` seconds
(:func:`harness.ais.load_traffic`). Every pair of tracks that overlap in time is searched
for its closest approach; a pair whose distance falls below ``dcpa_m`` gives two scenarios,
one with each vessel as the own ship: the own ship starts where it was ``lead_s`` before the
closest approach, its goal is where it was ``after_s`` after it, its plan is the route it
sailed (its AIS positions as waypoints), its speed is its mean speed over that stretch; the other vessel (and, with ``others``, every vessel present in
that time) is replayed from its AIS track and does not react. Scenarios are ordered by the
closest distance (nearest first) and at most ``max_scenarios`` are kept.

Skipped (and counted in :attr:`AisEncounters.report`): pairs where the own ship was slower
than ``min_speed_kn`` (a moored vessel has no passage to sail), where a replayed vessel is
more than ``max_speed_ratio`` times faster than the own ship (on the env's clock it would
jump further than a quarter of the view per step), and pairs whose stretch is not covered
by the own ship's track.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, check_range, configure, hp
from harness.dynamics import KNOT
from harness.errors import ConfigError
from harness.scenarios import MAX_TARGETS, Scenario, ScenarioSet, TargetShip


@dataclass
class AisEncountersConfig(PluginConfig):
    """``ais-encounters``'s parameters: the data, the map and what counts as close."""

    ais: Any = hp(None, "AIS CSV / NMEA file (required)")
    map: str = hp("halifax", "the map the AIS traffic sails on")
    map_params: Any = hp(None, "the map's parameters")
    dcpa_m: float = hp(200.0, "closest distance (metres) below which a pair is an encounter")
    lead_s: float = hp(300.0, "the scenario starts this long before the closest approach, s")
    after_s: float = hp(300.0, "the own ship's goal: where it was this long after it, s")
    sample_step: float = hp(10.0, "seconds between resampled AIS positions")
    time_limit: float = hp(2.0, "time limit, in multiples of the own ship's AIS passage time")
    others: bool = hp(True, "replay every vessel present, not only the pair's other one")
    min_speed_kn: float = hp(3.0, "the own ship's least mean speed, knots")
    max_speed_ratio: float = hp(1.75, "a replayed vessel's largest speed / the own ship's")
    max_scenarios: int = hp(20, "most scenarios kept (nearest encounters first)")

    def __post_init__(self) -> None:
        where = "scenario 'ais-encounters'"
        if self.ais is None:
            raise ConfigError(f"{where} needs an AIS file: params: {{ais: FILE.csv}} (CSV or "
                              "NMEA; `harness ais synth` writes one)")
        from harness.ais import AISData

        if not isinstance(self.ais, (str, Path, AISData)):
            raise ConfigError(f"{where}: ais must be the path of an AIS CSV / NMEA file, got "
                              f"{self.ais!r}")
        check_range(where, "dcpa_m", float(self.dcpa_m), 0.0, 10_000.0, lo_open=True)
        check_range(where, "lead_s", float(self.lead_s), 0.0, 86_400.0, lo_open=True)
        check_range(where, "after_s", float(self.after_s), 0.0, 86_400.0, lo_open=True)
        check_range(where, "sample_step", float(self.sample_step), 0.0, 3600.0, lo_open=True)
        check_range(where, "time_limit", float(self.time_limit), 1.0, 20.0)
        check_range(where, "min_speed_kn", float(self.min_speed_kn), 0.0, 60.0, lo_open=True)
        check_range(where, "max_speed_ratio", float(self.max_speed_ratio), 0.0, 100.0, lo_open=True)
        check_range(where, "max_scenarios", int(self.max_scenarios), 1, 10_000)
        if self.map_params is not None and not isinstance(self.map_params, dict):
            raise ConfigError(f"{where}: map_params must be a mapping, got {self.map_params!r}")


@dataclass
class MiningReport:
    """What :meth:`AisEncounters.build` found and skipped."""

    tracks: int = 0
    pairs: int = 0
    encounters: int = 0
    skipped: dict[str, int] = field(default_factory=dict)

    def skip(self, why: str) -> None:
        self.skipped[why] = self.skipped.get(why, 0) + 1


class AisEncounters(ScenarioSet):
    """Close-quarters situations mined from an AIS file (each vessel of a close pair as own)."""

    name: ClassVar[str] = "ais-encounters"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}
    Config: ClassVar[type] = AisEncountersConfig

    def __init__(self, *args: Any, **params: Any):
        self.config = configure(self, "scenario", args, params)
        self.report = MiningReport()

    def build(self) -> list[Scenario]:
        from harness.ais import load_traffic
        from harness.colregs import to_local
        from harness.maps import load_map

        c = self.config
        geomap = load_map(c.map, **(c.map_params or {}))
        dt = float(c.sample_step)
        tr = load_traffic(c.ais, geomap, dt)
        rep = self.report = MiningReport(tracks=len(tr))
        ends = tr.start + tr.length
        close: list[tuple[float, int, int, int]] = []
        for i in range(len(tr)):
            for j in range(i + 1, len(tr)):
                a, b = max(tr.start[i], tr.start[j]), min(ends[i], ends[j])
                if b - a < 2:
                    continue
                rep.pairs += 1
                steps = np.arange(a, b)
                pi = _at(tr, i, steps)
                pj = _at(tr, j, steps)
                d = np.linalg.norm(to_local(pj, tuple(pi[0])) - to_local(pi, tuple(pi[0])), axis=1)
                k = int(np.argmin(d))
                if d[k] < float(c.dcpa_m):
                    close.append((float(d[k]), i, j, int(a + k)))
        rep.encounters = len(close)
        lead = int(round(float(c.lead_s) / dt))
        after = int(round(float(c.after_s) / dt))
        out: list[Scenario] = []
        for dist, i, j, s_cpa in sorted(close):
            for own, tgt in ((i, j), (j, i)):
                if len(out) >= int(c.max_scenarios):
                    break
                sc = self._scenario(tr, own, tgt, s_cpa, lead, after, dist, geomap)
                if sc is not None:
                    out.append(sc)
        if not out:
            why = ", ".join(f"{n} {k}" for k, n in sorted(rep.skipped.items())) or "none closer"
            raise ConfigError(
                f"scenario 'ais-encounters': no encounter in {c.ais} on map {c.map!r} "
                f"({rep.tracks} tracks, {rep.pairs} overlapping pairs, {rep.encounters} closer "
                f"than {c.dcpa_m:g} m; skipped: {why}); raise dcpa_m or use a busier AIS file")
        return out

    def _scenario(self, tr: Any, own: int, tgt: int, s_cpa: int, lead: int, after: int,
                  dist: float, geomap: Any) -> Scenario | None:
        from harness.colregs import classify_encounter, to_local

        c = self.config
        dt = float(c.sample_step)
        s0, s1 = s_cpa - lead, s_cpa + after
        if s0 < tr.start[own] or s1 >= tr.start[own] + tr.length[own] or s0 < tr.start[tgt]:
            self.report.skip("not covered by the tracks")
            return None
        path = _at(tr, own, np.arange(s0, s1 + 1))
        local = to_local(path, tuple(path[0]))
        length = float(np.linalg.norm(np.diff(local, axis=0), axis=1).sum())
        speed_kn = length / ((s1 - s0) * dt) / KNOT
        if speed_kn < float(c.min_speed_kn):
            self.report.skip("own ship too slow")
            return None
        limit_s = float(c.time_limit) * (s1 - s0) * dt
        n_lim = s0 + int(math.ceil(limit_s / dt)) + 1
        ends = tr.start + tr.length
        if c.others:
            live = [k for k in range(len(tr)) if k != own and tr.start[k] <= s1 and ends[k] > s0]
        else:
            live = [tgt]
        # nearest at the closest approach first; the pair's other vessel always kept
        here = path[min(lead, len(path) - 1)]

        def gap(k: int) -> float:
            s = int(np.clip(s_cpa, tr.start[k], ends[k] - 1))
            return float(np.linalg.norm(to_local(_at(tr, k, np.array([s])), tuple(here))))

        live = [tgt] + sorted((k for k in live if k != tgt), key=gap)[: MAX_TARGETS - 1]
        targets = []
        for k in live:
            a, b = max(s0, int(tr.start[k])), min(n_lim, int(ends[k]))
            steps = np.arange(a, b)
            if len(steps) < 2:
                continue
            pts = _at(tr, k, steps)
            v = np.linalg.norm(np.diff(to_local(pts, tuple(pts[0])), axis=0), axis=1).max() / dt
            if v > float(c.max_speed_ratio) * speed_kn * KNOT:
                if k == tgt:
                    self.report.skip("other vessel too fast")
                    return None
                continue
            targets.append(TargetShip(start=tuple(pts[0]), behaviour="track", track=pts,
                                      track_times=(steps - s0) * dt, mmsi=int(tr.mmsi[k])))
        t_own = local[1] - local[0]
        q = to_local(_at(tr, tgt, np.array([s0, s0 + 1])), tuple(path[0]))
        enc = classify_encounter(local[0], t_own / dt, q[0], (q[1] - q[0]) / dt,
                                 domain=max(float(c.dcpa_m), 1.0) * 2, horizon=float(c.lead_s) * 2)
        kind = f"{enc.kind} ({enc.role})" if enc.kind != "none" else "close quarters"
        t_cpa = float(tr.t0 + s_cpa * dt)
        return Scenario(name=f"ais-{int(tr.mmsi[own])}-{int(tr.mmsi[tgt])}-{int(t_cpa)}",
                        origin=(float(path[0, 0]), float(path[0, 1])),
                        goal=(float(path[-1, 0]), float(path[-1, 1])),
                        targets=tuple(targets), time_limit_s=limit_s, own_speed_kn=speed_kn,
                        path=_route(path),
                        map=c.map, map_params=dict(c.map_params or {}),
                        kind=f"{kind}, closest {dist:.0f} m")


def _route(path: np.ndarray, most: int = 30) -> tuple[tuple[float, float], ...]:
    """The own ship's AIS positions as plan waypoints (at most ``most``, ends kept)."""
    idx = np.unique(np.linspace(0, len(path) - 1, min(most, len(path))).round().astype(int))
    return tuple((float(path[i, 0]), float(path[i, 1])) for i in idx)


def _at(tr: Any, k: int, steps: np.ndarray) -> np.ndarray:
    """Positions of track ``k`` at record ``steps`` (all inside the track)."""
    return tr.track(k)[np.asarray(steps) - int(tr.start[k])]
