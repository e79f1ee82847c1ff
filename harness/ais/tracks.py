"""AIS tracks: cleaning against a map (:func:`clean_ais`), resampling onto the simulation
time grid (:func:`resample_tracks` -> :class:`Tracks`) and both after reading
(:func:`load_traffic`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from harness.ais.data import MAX_RESAMPLED_POINTS, AISData, LoadReport, distance_nm
from harness.ais.readers import read_ais
from harness.errors import ConfigError


def clean_ais(data: AISData, geomap: Any = None, *, max_speed_kn: float = 50.0) -> AISData:
    """Drop reports outside ``geomap`` or on its land (when given) and *jumps*: a report
    that implies more than ``max_speed_kn`` knots from the vessel's previous kept report
    (an outlier is dropped, the vessel's next report is compared with the last good one).
    Counts go to a copy of ``data.report``. ``max_speed_kn`` is a finite number of knots > 0
    (a negative, zero, NaN or infinite limit would turn the filter off silently)."""
    try:
        ok_speed = math.isfinite(max_speed_kn) and max_speed_kn > 0
    except TypeError:
        ok_speed = False
    if not ok_speed:
        raise ConfigError(f"the AIS speed limit (--max-speed, ais_max_speed) must be a finite "
                          f"number of knots > 0, got {max_speed_kn!r}")
    report = replace(data.report, dropped=dict(data.report.dropped), notes=list(data.report.notes))
    keep = np.ones(len(data), bool)
    if geomap is not None:
        inside = np.asarray(geomap.contains(data.lon, data.lat), bool)
        report.count("outside_map", int((~inside).sum()))
        land = np.zeros(len(data), bool)
        land[inside] = np.asarray(geomap.is_land(data.lon[inside], data.lat[inside]), bool)
        report.count("on_land", int(land.sum()))
        keep = inside & ~land
    d = data.select(keep)
    keep = np.ones(len(d), bool)
    if len(d) > 1:
        same = d.mmsi[1:] == d.mmsi[:-1]
        dt = np.diff(d.time)
        dist = distance_nm(d.lon[:-1], d.lat[:-1], d.lon[1:], d.lat[1:])
        fast = same & (dist > max_speed_kn * np.maximum(dt, 1e-9) / 3600.0)
        if fast.any():  # sequential pass only over vessels with a suspicious step

            def ok(a: int, b: int) -> bool:
                dd = float(distance_nm(d.lon[a], d.lat[a], d.lon[b], d.lat[b]))
                return dd <= max_speed_kn * max(d.time[b] - d.time[a], 1e-9) / 3600.0

            for m in np.unique(d.mmsi[1:][fast]):
                idx = np.flatnonzero(d.mmsi == m).tolist()
                last = idx[0]
                for n, j in enumerate(idx[1:], start=1):
                    if ok(last, j):
                        last = j
                        continue
                    nxt = idx[n + 1] if n + 1 < len(idx) else None
                    # the outlier is the kept report when the new one agrees with the next
                    if nxt is not None and ok(j, nxt) and not ok(last, nxt):
                        keep[last] = False
                        last = j
                    else:
                        keep[j] = False
        report.count("jump", int((~keep).sum()))
    out = d.select(keep)
    report.kept = len(out)
    report.vessels = int(np.unique(out.mmsi).size)
    out = replace(out, dropped=report.dropped_total, report=report)
    if not len(out):
        where = f" on map {getattr(geomap, 'name', '')!r} {getattr(geomap, 'bbox', '')}" if geomap else ""
        raise ConfigError(f"AIS data {data.source}: no usable position reports{where} "
                          f"({report.summary()}); use AIS data of this area or synthetic traffic")
    return out


@dataclass(frozen=True, eq=False)
class Tracks:
    """Vessel tracks resampled onto the time grid ``t0 + k * time_step`` (k = 0, 1, ...).

    Track ``i`` covers steps ``start[i] .. start[i] + length[i] - 1``; its positions are
    ``lonlat[offset[i]:offset[i] + length[i]]``. A vessel whose reports have gaps longer
    than the gap limit has several tracks (same ``mmsi``).
    """

    time_step: float
    t0: float
    mmsi: np.ndarray  # (V,) int64
    start: np.ndarray  # (V,) int64 first step
    length: np.ndarray  # (V,) int64 samples
    offset: np.ndarray  # (V,) int64 into lonlat
    lonlat: np.ndarray  # (S, 2) float64
    source: str = ""
    report: LoadReport = field(default_factory=LoadReport)
    synthetic: bool = False

    def __len__(self) -> int:
        return int(self.mmsi.shape[0])

    @property
    def n_steps(self) -> int:
        """Steps from the first sample of any track to the last."""
        return int((self.start + self.length).max()) if len(self) else 0

    def track(self, i: int) -> np.ndarray:
        """``(length, 2)`` lon/lat of track ``i`` (step ``start[i]`` first)."""
        o = int(self.offset[i])
        return self.lonlat[o:o + int(self.length[i])]

    def present(self, step: int, idx: np.ndarray | None = None) -> np.ndarray:
        """Indices (among ``idx``, default all) of the tracks with a sample at ``step``."""
        idx = np.arange(len(self)) if idx is None else np.asarray(idx, dtype=np.int64)
        s = self.start[idx]
        return idx[(s <= step) & (step < s + self.length[idx])]

    def positions(self, step: int, idx: np.ndarray) -> np.ndarray:
        """``(n, 2)`` positions at ``step`` of tracks ``idx`` (all must be present)."""
        return self.lonlat[self.offset[idx] + (step - self.start[idx])]

    def counts(self) -> np.ndarray:
        """Tracks present at each step, ``(n_steps,)``."""
        n = self.n_steps
        delta = np.zeros(n + 1, np.int64)
        np.add.at(delta, self.start, 1)
        np.add.at(delta, self.start + self.length, -1)
        return np.cumsum(delta[:-1])

    def times(self, i: int) -> np.ndarray:
        """Clock times (seconds) of track ``i``'s samples."""
        return self.t0 + (self.start[i] + np.arange(self.length[i])) * self.time_step


def resample_tracks(data: AISData, time_step: float, *, max_gap_s: float = 900.0,
                    t0: float | None = None) -> Tracks:
    """Split each vessel's reports at gaps longer than ``max_gap_s`` and interpolate every
    piece linearly in time (pandas) onto ``t0 + k * time_step`` (``t0``: the first report's
    time rounded down to a multiple of ``time_step``). Pieces that cover no grid time are
    dropped (``report.short_tracks``)."""
    import pandas as pd

    if not (time_step > 0 and math.isfinite(time_step)):
        raise ConfigError(f"time_step must be a positive number of seconds, got {time_step!r}")
    if not max_gap_s > 0:
        raise ConfigError(f"the gap limit must be > 0 seconds, got {max_gap_s!r}")
    report = replace(data.report, dropped=dict(data.report.dropped), notes=list(data.report.notes))
    if not len(data):
        raise ConfigError(f"AIS data {data.source}: no reports to resample")
    # the work: at most one grid point per time step per vessel over the record
    span = float(data.time.max() - data.time.min())
    points = (span / time_step + 1) * len(np.unique(data.mmsi))
    if points > MAX_RESAMPLED_POINTS:
        raise ConfigError(f"resampling {data.source} every {time_step:g} s makes up to "
                          f"{points:,.0f} track points (limit {MAX_RESAMPLED_POINTS:,}); use a "
                          f"time step of at least {span * len(np.unique(data.mmsi)) / MAX_RESAMPLED_POINTS:.3g} s")
    if t0 is None:
        t0 = math.floor(float(data.time.min()) / time_step) * time_step
    new_piece = np.ones(len(data), bool)
    new_piece[1:] = (data.mmsi[1:] != data.mmsi[:-1]) | (np.diff(data.time) > max_gap_s)
    same_vessel = np.zeros(len(data), bool)
    same_vessel[1:] = data.mmsi[1:] == data.mmsi[:-1]
    report.gaps = int((new_piece & same_vessel).sum())
    piece = np.cumsum(new_piece) - 1
    frame = pd.DataFrame({"piece": piece, "t": data.time, "lon": data.lon, "lat": data.lat})
    mmsi, start, length, chunks = [], [], [], []
    short = 0
    for p, g in frame.groupby("piece", sort=True):
        k0 = math.ceil((g["t"].iloc[0] - t0) / time_step - 1e-9)
        k1 = math.floor((g["t"].iloc[-1] - t0) / time_step + 1e-9)
        if k1 < k0:
            short += 1
            continue
        grid = t0 + np.arange(k0, k1 + 1) * time_step
        s = g.set_index("t")[["lon", "lat"]]
        s = s[~s.index.duplicated()]
        both = s.reindex(s.index.union(pd.Index(grid))).interpolate(method="index")
        vals = both.loc[grid].ffill().bfill().to_numpy(dtype=float)
        mmsi.append(int(data.mmsi[np.flatnonzero(piece == p)[0]]))
        start.append(k0)
        length.append(len(grid))
        chunks.append(vals)
    report.short_tracks = short
    report.tracks = len(mmsi)
    if not mmsi:
        raise ConfigError(f"AIS data {data.source}: no track covers a whole time step of "
                          f"{time_step:g} s ({report.summary()}); use a smaller time_step or "
                          "a larger gap limit")
    length_a = np.asarray(length, np.int64)
    offset = np.concatenate([[0], np.cumsum(length_a)[:-1]]).astype(np.int64)
    return Tracks(time_step=float(time_step), t0=float(t0), mmsi=np.asarray(mmsi, np.int64),
                  start=np.asarray(start, np.int64), length=length_a, offset=offset,
                  lonlat=np.concatenate(chunks), source=data.source, report=report,
                  synthetic=bool(data.meta.get("synthetic", False)))


def load_traffic(source: str | Path | AISData, geomap: Any, time_step: float, *,
                 max_gap_s: float = 900.0, max_speed_kn: float = 50.0) -> Tracks:
    """Read (:func:`read_ais`), clean against ``geomap`` (:func:`clean_ais`) and resample
    (:func:`resample_tracks`) AIS traffic; ``tracks.report`` has every count."""
    data = source if isinstance(source, AISData) else read_ais(source)
    return resample_tracks(clean_ais(data, geomap, max_speed_kn=max_speed_kn), time_step,
                           max_gap_s=max_gap_s)
