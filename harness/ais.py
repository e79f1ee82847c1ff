"""AIS position reports: a CSV reader and the positions the environments draw obstacles from.

Accepted CSV layouts (header row required, column names case-insensitive):

* ``mmsi,time,lon,lat[,sog,cog]`` — the harness's own layout;
* ``mmsi,event_time,x,y,sog,cog`` — the authors' layout (``x`` = longitude, ``y`` = latitude);
* the usual aliases: ``timestamp`` / ``basedatetime`` for time, ``longitude`` for lon,
  ``latitude`` for lat.

Times are ISO-8601 strings (``2019-03-07T14:04:56.467Z``; read as UTC) or numbers
(seconds). Rows whose position is missing or out of range are dropped (their count is in
:attr:`AISData.dropped`); empty ``sog`` / ``cog`` cells read as NaN. Reports are sorted by
``(mmsi, time)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import ConfigError

#: canonical column -> accepted header names (lower case), first match wins
COLUMN_ALIASES: dict[str, tuple[str, ...]] = {
    "mmsi": ("mmsi",),
    "time": ("time", "event_time", "timestamp", "basedatetime", "datetime"),
    "lon": ("lon", "longitude", "x"),
    "lat": ("lat", "latitude", "y"),
    "sog": ("sog", "speed"),
    "cog": ("cog", "course"),
}
REQUIRED = ("mmsi", "time", "lon", "lat")


@dataclass(frozen=True, eq=False)
class AISData:
    """Position reports as parallel arrays, sorted by ``(mmsi, time)``.

    ``time`` is float seconds since the Unix epoch (UTC) for date-time input, else the
    numbers as given.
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
        """The reports where the boolean ``mask`` is true."""
        mask = np.asarray(mask, dtype=bool)
        return AISData(self.mmsi[mask], self.time[mask], self.lon[mask], self.lat[mask],
                       self.sog[mask], self.cog[mask], self.source, self.dropped, dict(self.meta))

    def in_bbox(self, bbox: tuple[float, float, float, float]) -> AISData:
        """The reports inside ``lon_min, lon_max, lat_min, lat_max`` (edges included)."""
        lon_min, lon_max, lat_min, lat_max = bbox
        return self.select((self.lon >= lon_min) & (self.lon <= lon_max)
                           & (self.lat >= lat_min) & (self.lat <= lat_max))


def _resolve_columns(header: list[str], path: str) -> dict[str, str]:
    lower = {h.strip().lower(): h for h in header}
    found: dict[str, str] = {}
    for canon, aliases in COLUMN_ALIASES.items():
        for alias in aliases:
            if alias in lower:
                found[canon] = lower[alias]
                break
    missing = [c for c in REQUIRED if c not in found]
    if missing:
        raise ConfigError(
            f"AIS file {path}: no column for {', '.join(missing)} (columns: {', '.join(header)}); "
            "expected mmsi,time,lon,lat (or the authors' mmsi,event_time,x,y,sog,cog)")
    return found


def _parse_time(values: Any, path: str) -> np.ndarray:
    import pandas as pd

    numeric = pd.to_numeric(values, errors="coerce")
    if numeric.notna().all():
        return numeric.to_numpy(dtype=np.float64)
    stamps = pd.to_datetime(values, utc=True, errors="coerce", format="mixed")
    bad = stamps.isna() & values.notna()
    if bad.any():
        first = values[bad].iloc[0]
        raise ConfigError(f"AIS file {path}: unreadable time {first!r} "
                          "(use ISO-8601 like 2019-03-07T14:04:56Z or seconds)")
    secs = (stamps - pd.Timestamp(0, tz="UTC")).dt.total_seconds()
    return secs.to_numpy(dtype=np.float64, na_value=np.nan)


def read_ais_csv(path: str | Path) -> AISData:
    """Read an AIS CSV (see the module docstring for the accepted layouts)."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"AIS file {path} not found")
    try:
        frame = pd.read_csv(path, dtype=str, keep_default_na=True, skipinitialspace=True)
    except (OSError, ValueError, UnicodeDecodeError, pd.errors.ParserError) as exc:
        raise ConfigError(f"AIS file {path} is not a readable CSV ({exc})") from exc
    cols = _resolve_columns(list(frame.columns), str(path))
    num = {c: pd.to_numeric(frame[cols[c]], errors="coerce") for c in ("lon", "lat", "mmsi")}
    for c in ("sog", "cog"):
        num[c] = (pd.to_numeric(frame[cols[c]], errors="coerce") if c in cols
                  else pd.Series(np.nan, index=frame.index))
    time = _parse_time(frame[cols["time"]], str(path))
    lon, lat = num["lon"].to_numpy(float), num["lat"].to_numpy(float)
    mmsi = num["mmsi"].to_numpy(float)
    ok = (np.isfinite(lon) & np.isfinite(lat) & np.isfinite(mmsi) & np.isfinite(time)
          & (np.abs(lon) <= 180) & (np.abs(lat) <= 90))
    dropped = int((~ok).sum())
    order = np.lexsort((time[ok], mmsi[ok]))
    return AISData(
        mmsi=mmsi[ok].astype(np.int64)[order], time=time[ok][order], lon=lon[ok][order],
        lat=lat[ok][order], sog=num["sog"].to_numpy(float)[ok][order],
        cog=num["cog"].to_numpy(float)[ok][order], source=str(path), dropped=dropped,
        meta={"columns": cols})


def load_ais(source: str | Path | AISData | Any) -> AISData:
    """An :class:`AISData` from a CSV path, an ``AISData`` or an ``(N, 2)`` lon/lat array."""
    if isinstance(source, AISData):
        return source
    if isinstance(source, (str, Path)):
        return read_ais_csv(source)
    arr = np.asarray(source, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.isfinite(arr).all():
        raise ConfigError("AIS positions must be a CSV path, an AISData or an (N, 2) array of "
                          f"finite lon/lat, got an array of shape {arr.shape}")
    n = arr.shape[0]
    nan = np.full(n, np.nan)
    return AISData(np.zeros(n, np.int64), np.arange(n, dtype=float), arr[:, 0].copy(),
                   arr[:, 1].copy(), nan, nan.copy(), source="<array>")
