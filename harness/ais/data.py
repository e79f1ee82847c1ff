"""AIS data types: :class:`AISData` (position reports as arrays), :class:`LoadReport` (what a
load kept and dropped), the unit helpers and the row checks every reader shares
(:func:`finish_reports`). Units: see :mod:`harness.ais`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from harness.errors import ConfigError

#: vessel speeds in knots that traffic may have (the fastest ships sail ~50 kn; synthetic
#: traffic plans a leg per report at most, so a bound keeps its work bounded)
MAX_SPEED_KN = 100.0


def check_speed_range(name: str, value: Any) -> tuple[float, float]:
    """``[min, max]`` knots with ``0 < min <= max <= MAX_SPEED_KN``; :class:`ConfigError`."""
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        crossed = ("; in a suite's env, write [[min, max]] (a list there crosses the suite)"
                   if isinstance(value, (int, float)) else "")
        raise ConfigError(f"{name} must be [min, max] knots, got {value!r}{crossed}") from None
    if not (0 < lo <= hi <= MAX_SPEED_KN):
        raise ConfigError(f"{name} must be [min, max] knots with 0 < min <= max <= "
                          f"{MAX_SPEED_KN:g}, got {value!r}")
    return lo, hi


#: degrees of latitude per second at one knot (1 kn = 1 nmi/h = 1 arc-minute of latitude / h)
KNOT_DEG_LAT_PER_S = 1.0 / 216_000.0
#: drop-reason keys of a :class:`LoadReport`, in the order they are applied
DROP_REASONS = ("unparseable", "bad_mmsi", "bad_time", "bad_position", "duplicate", "no_time",
                "bad_checksum", "not_position", "outside_map", "on_land", "jump")
#: first synthetic MMSI (synthetic vessels are numbered from here)
SYNTHETIC_MMSI = 900_000_001
#: the clock of synthetic traffic starts here (2020-01-01T00:00:00Z), so files look like AIS
SYNTHETIC_EPOCH = 1_577_836_800.0

#: most resampled / synthetic track points one call makes
MAX_RESAMPLED_POINTS = 20_000_000


def knots_to_deg_per_s(knots: Any, lat: Any) -> tuple[np.ndarray, np.ndarray]:
    """Degrees per second ``(east, north)`` of a speed in knots at latitude ``lat``:
    ``knots / 216000`` northwards, divided by ``cos(lat)`` eastwards."""
    north = np.asarray(knots, dtype=float) * KNOT_DEG_LAT_PER_S
    return north / np.cos(np.radians(np.asarray(lat, dtype=float))), north


def distance_nm(lon0: Any, lat0: Any, lon1: Any, lat1: Any) -> np.ndarray:
    """Nautical miles between points (equirectangular, at the mean latitude)."""
    lat_m = np.radians(0.5 * (np.asarray(lat0, float) + np.asarray(lat1, float)))
    dx = (np.asarray(lon1, float) - np.asarray(lon0, float)) * np.cos(lat_m)
    dy = np.asarray(lat1, float) - np.asarray(lat0, float)
    return 60.0 * np.hypot(dx, dy)


# ----------------------------------------------------------------------------- report


@dataclass
class LoadReport:
    """What a load kept and dropped, and why (``str(report)`` is a readable summary).

    ``rows``: data rows (CSV) or sentences (NMEA) read; ``kept``: reports left after every
    stage so far; ``dropped``: reason -> count (see :data:`DROP_REASONS`); ``gaps``: track
    splits at gaps longer than the gap limit; ``short_tracks``: tracks dropped because
    they cover no simulation step; ``vessels`` / ``tracks``: distinct MMSIs / resampled
    tracks at the end.
    """

    source: str = ""
    format: str = ""
    rows: int = 0
    kept: int = 0
    dropped: dict[str, int] = field(default_factory=dict)
    vessels: int = 0
    tracks: int = 0
    gaps: int = 0
    short_tracks: int = 0
    time_span: tuple[float, float] | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def dropped_total(self) -> int:
        return int(sum(self.dropped.values()))

    def count(self, reason: str, n: int) -> None:
        if n:
            self.dropped[reason] = self.dropped.get(reason, 0) + int(n)

    def as_dict(self) -> dict[str, Any]:
        return {"source": self.source, "format": self.format, "rows": self.rows, "kept": self.kept,
                "dropped": dict(self.dropped), "dropped_total": self.dropped_total,
                "vessels": self.vessels, "tracks": self.tracks, "gaps": self.gaps,
                "short_tracks": self.short_tracks, "time_span": self.time_span,
                "notes": list(self.notes)}

    def summary(self) -> str:
        drops = ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in self.dropped.items()) or "none"
        text = (f"{self.source} ({self.format}): {self.rows} rows, {self.kept} kept, "
                f"{self.dropped_total} dropped ({drops}); {self.vessels} vessels")
        if self.tracks:
            text += f", {self.tracks} tracks ({self.gaps} gap splits, {self.short_tracks} too short)"
        return text

    def __str__(self) -> str:
        return self.summary()


# ----------------------------------------------------------------------------- reports


@dataclass(frozen=True, eq=False)
class AISData:
    """Position reports as parallel arrays, sorted by ``(mmsi, time)``.

    ``time`` is float seconds since the Unix epoch (UTC) for date-time input, else the
    numbers as given. ``dropped`` counts the rows dropped so far; ``report`` says why.
    """

    mmsi: np.ndarray  # int64
    time: np.ndarray  # float64 seconds
    lon: np.ndarray  # float64 degrees
    lat: np.ndarray  # float64 degrees
    sog: np.ndarray  # float64 knots, NaN when missing
    cog: np.ndarray  # float64 degrees, NaN when missing
    source: str = ""
    dropped: int = 0
    meta: dict[str, Any] = field(default_factory=dict)
    report: LoadReport = field(default_factory=LoadReport)

    def __len__(self) -> int:
        return int(self.lon.shape[0])

    @property
    def positions(self) -> np.ndarray:
        """``(N, 2)`` array of ``[lon, lat]``."""
        return np.column_stack([self.lon, self.lat])

    @property
    def vessels(self) -> np.ndarray:
        """The distinct MMSIs, sorted."""
        return np.unique(self.mmsi)

    def track(self, mmsi: int) -> AISData:
        """The reports of one vessel (time-sorted)."""
        return self.select(self.mmsi == int(mmsi))

    def select(self, mask: np.ndarray) -> AISData:
        """The reports where the boolean ``mask`` is true (the report is shared)."""
        mask = np.asarray(mask, dtype=bool)
        return AISData(self.mmsi[mask], self.time[mask], self.lon[mask], self.lat[mask],
                       self.sog[mask], self.cog[mask], self.source, self.dropped, dict(self.meta),
                       self.report)

    def in_bbox(self, bbox: tuple[float, float, float, float]) -> AISData:
        """The reports inside ``lon_min, lon_max, lat_min, lat_max`` (edges included)."""
        lon_min, lon_max, lat_min, lat_max = bbox
        return self.select((self.lon >= lon_min) & (self.lon <= lon_max)
                           & (self.lat >= lat_min) & (self.lat <= lat_max))



def finish_reports(mmsi: np.ndarray, time: np.ndarray, lon: np.ndarray, lat: np.ndarray,
                               sog: np.ndarray, cog: np.ndarray, report: LoadReport,
                   meta: dict[str, Any]) -> AISData:
    """Row checks shared by the readers (bad MMSI / time / position, duplicates), then sort."""
    ok_mmsi = np.isfinite(mmsi) & (mmsi >= 1) & (mmsi <= 999_999_999) & (mmsi == np.floor(mmsi))
    report.count("bad_mmsi", int((~ok_mmsi).sum()))
    ok_time = ok_mmsi & np.isfinite(time)
    report.count("bad_time", int((ok_mmsi & ~np.isfinite(time)).sum()))
    ok_pos = (np.isfinite(lon) & np.isfinite(lat) & (np.abs(lon) <= 180) & (np.abs(lat) <= 90)
              & ~((lon == 0) & (lat == 0)))
    report.count("bad_position", int((ok_time & ~ok_pos).sum()))
    ok = ok_time & ok_pos
    m, t = mmsi[ok].astype(np.int64), time[ok]
    order = np.lexsort((t, m))  # stable: the first of equal (mmsi, time) stays first
    m, t = m[order], t[order]
    first = np.ones(len(m), bool)
    first[1:] = (m[1:] != m[:-1]) | (t[1:] != t[:-1])
    report.count("duplicate", int((~first).sum()))
    sel = np.flatnonzero(ok)[order][first]
    report.kept = int(sel.size)
    if sel.size:
        report.vessels = int(np.unique(mmsi[sel]).size)
        report.time_span = (float(time[sel].min()), float(time[sel].max()))
    data = AISData(mmsi=mmsi[sel].astype(np.int64), time=time[sel].astype(np.float64),
                   lon=lon[sel].astype(np.float64), lat=lat[sel].astype(np.float64),
                   sog=sog[sel].astype(np.float64), cog=cog[sel].astype(np.float64),
                   source=report.source, dropped=report.dropped_total, meta=meta, report=report)
    if not len(data):
        raise ConfigError(f"AIS file {report.source}: no usable position reports "
                          f"({report.summary()}); check the file's columns and values")
    return data

