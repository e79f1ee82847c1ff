"""AIS position reports: readers, cleaning, resampling to the simulation step, synthetic traffic.

Readers (:func:`read_ais`; every layout needs a header row, column names are
case-insensitive, extra columns are ignored):

* ``mmsi,time,lon,lat[,sog,cog]`` — the harness's own layout (what :func:`write_ais_csv`
  and ``harness ais synth`` write);
* ``mmsi,event_time,x,y,sog,cog`` — the authors' layout (``x`` = longitude, ``y`` = latitude);
* NOAA / MarineCadastre's ``MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,...``;
* raw NMEA ``!AIVDM`` / ``!AIVDO`` sentences (:func:`read_nmea`, needs the optional
  ``pyais`` package: ``pip install 'vessel-harness[ais]'``); position reports (types 1, 2,
  3, 18, 19, 27) are kept. Each line needs a time: a tag block ``\\c:<unix seconds>*hh\\``,
  a leading timestamp (``2019-03-07T14:04:56Z !AIVDM,...`` or ``1551967496 !AIVDM,...``) or a
  trailing ``,<unix seconds>`` after the checksum.

Times are ISO-8601 (read as UTC) or numbers (seconds). Bad rows never stop a load: each
is counted under a reason in the :class:`LoadReport` (``data.report``) and dropped. A
missing or unreadable file, or a file without one usable report, raises
:class:`~harness.errors.ConfigError` (a ``HarnessError``).

Cleaning happens in stages, all counted in the report:

1. reading (:func:`read_ais`): unparseable rows, bad MMSIs (not a positive integer of at
   most 9 digits), bad times, invalid positions (missing, out of range, the AIS
   "not available" values 181/91, and 0,0), duplicates (same MMSI and time: the first wins);
2. against a map (:func:`clean_ais`): reports outside the map or on land, and "jumps"
   (a report implying more than ``max_speed_kn`` from the vessel's previous kept report);
3. resampling (:func:`resample_tracks`): each vessel's reports are split into tracks at
   gaps longer than ``max_gap_s`` and every track is linearly interpolated in time onto the
   simulation grid ``t0 + k * time_step``; tracks too short to cover one grid point are
   dropped.

:func:`load_traffic` runs all three. :func:`synthetic_traffic` makes traffic for maps
without AIS: vessels sailing planner paths between random water points at 5–15 knots
(SYNTHETIC data, never real vessels; MMSIs from 900000001).

Units: one knot is one nautical mile (1852 m) per hour, and one nautical mile is one minute
of latitude, so 1 kn = 1/60 degree of latitude per hour = 1/216,000 degree/s northwards;
eastwards one degree of longitude is ``cos(latitude)`` times shorter, so 1 kn =
1 / (216,000 cos(lat)) degree of longitude per second. Distances in nautical miles are
``60 * hypot(dlon * cos(lat), dlat)`` (an equirectangular approximation, exact to well
under 0.1 % over a harbour).
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from harness.errors import ConfigError

#: canonical column -> accepted header names (lower case), first match wins
COLUMN_ALIASES: dict[str, tuple[str, ...]] = {
    "mmsi": ("mmsi",),
    "time": ("time", "event_time", "timestamp", "basedatetime", "base_date_time", "datetime",
             "date_time"),
    "lon": ("lon", "longitude", "x", "lng"),
    "lat": ("lat", "latitude", "y"),
    "sog": ("sog", "speed"),
    "cog": ("cog", "course"),
}
REQUIRED = ("mmsi", "time", "lon", "lat")

#: degrees of latitude per second at one knot (1 kn = 1 nmi/h = 1 arc-minute of latitude / h)
KNOT_DEG_LAT_PER_S = 1.0 / 216_000.0
#: drop-reason keys of a :class:`LoadReport`, in the order they are applied
DROP_REASONS = ("unparseable", "bad_mmsi", "bad_time", "bad_position", "duplicate", "no_time",
                "bad_checksum", "not_position", "outside_map", "on_land", "jump")
#: first synthetic MMSI (synthetic vessels are numbered from here)
SYNTHETIC_MMSI = 900_000_001
#: the clock of synthetic traffic starts here (2020-01-01T00:00:00Z), so files look like AIS
SYNTHETIC_EPOCH = 1_577_836_800.0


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


def _finish(mmsi: np.ndarray, time: np.ndarray, lon: np.ndarray, lat: np.ndarray,
            sog: np.ndarray, cog: np.ndarray, report: LoadReport, meta: dict[str, Any]) -> AISData:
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
            "expected mmsi,time,lon,lat, the authors' mmsi,event_time,x,y,sog,cog or "
            "MarineCadastre's MMSI,BaseDateTime,LAT,LON,...")
    return found


def _csv_format(cols: dict[str, str]) -> str:
    t, x = cols["time"].strip().lower(), cols["lon"].strip().lower()
    if t in ("basedatetime", "base_date_time"):
        return "marinecadastre"
    if t == "event_time" and x == "x":
        return "authors"
    return "harness" if "sog" in cols or "cog" in cols else "plain"


def _parse_times(values: Any) -> np.ndarray:
    """Seconds (float, NaN where unreadable) of a column of ISO-8601 strings or numbers."""
    import pandas as pd

    present = values.notna() & (values.astype(str).str.strip() != "")
    numeric = pd.to_numeric(values, errors="coerce")
    if bool((numeric.notna() | ~present).all()):
        return numeric.to_numpy(dtype=np.float64, na_value=np.nan)
    stamps = pd.to_datetime(values, utc=True, errors="coerce", format="ISO8601")
    retry = stamps.isna() & present
    if retry.any():  # other date formats, one by one (slow, but only for those rows)
        stamps = stamps.copy()
        stamps[retry] = pd.to_datetime(values[retry], utc=True, errors="coerce", format="mixed")
    secs = (stamps - pd.Timestamp(0, tz="UTC")).dt.total_seconds()
    return secs.to_numpy(dtype=np.float64, na_value=np.nan)


def read_ais_csv(path: str | Path) -> AISData:
    """Read an AIS CSV (the layouts of the module docstring); bad rows are counted in
    ``data.report`` and dropped."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"AIS file {path} not found")
    try:
        frame = pd.read_csv(path, dtype=str, keep_default_na=True, skipinitialspace=True,
                            on_bad_lines="skip", engine="c")
    except pd.errors.EmptyDataError:
        raise ConfigError(f"AIS file {path} is empty; expected a CSV with a header row "
                          "mmsi,time,lon,lat") from None
    except (OSError, ValueError, UnicodeDecodeError, pd.errors.ParserError) as exc:
        raise ConfigError(f"AIS file {path} is not a readable CSV ({exc})") from exc
    cols = _resolve_columns(list(frame.columns), str(path))
    report = LoadReport(source=str(path), format=_csv_format(cols))
    try:  # rows pandas skipped (wrong number of fields) are "unparseable"
        with open(path, "rb") as fh:
            lines = sum(1 for ln in fh if ln.strip())
        report.rows = max(lines - 1, len(frame))
    except OSError:
        report.rows = len(frame)
    report.count("unparseable", report.rows - len(frame))

    def num(c: str) -> np.ndarray:
        if c not in cols:
            return np.full(len(frame), np.nan)
        return pd.to_numeric(frame[cols[c]], errors="coerce").to_numpy(dtype=float, na_value=np.nan)

    time = _parse_times(frame[cols["time"]])
    data = _finish(num("mmsi"), time, num("lon"), num("lat"), num("sog"), num("cog"), report,
                   {"columns": cols, "format": report.format})
    if (data.mmsi >= SYNTHETIC_MMSI).all() and (data.mmsi < SYNTHETIC_MMSI + 999_999).all():
        data.meta["synthetic"] = True  # written by `harness ais synth`
        report.notes.append("SYNTHETIC traffic (MMSIs from 900000001, as `harness ais synth` "
                            "writes them)")
    return data


#: lines read to tell NMEA from CSV; most resampled / synthetic track points one call makes
SNIFF_LINES = 20
MAX_RESAMPLED_POINTS = 20_000_000

# -- NMEA ---------------------------------------------------------------------------

_TAG_BLOCK = re.compile(r"\\([^\\]*)\\")
_SENTENCE = re.compile(r"[!$][A-Z]{2}VD[MO],[^\s]*?\*[0-9A-Fa-f]{2}")
#: AIS message types that carry a position report
POSITION_TYPES = frozenset({1, 2, 3, 18, 19, 27})


def _seconds(text: str) -> float | None:
    text = text.strip().strip(",;").strip()
    if not text:
        return None
    try:
        v = float(text)
    except ValueError:
        import pandas as pd

        try:
            ts = pd.Timestamp(text)
        except (ValueError, TypeError):
            return None
        if ts is pd.NaT:
            return None
        ts = ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")
        return float((ts - pd.Timestamp(0, tz="UTC")).total_seconds())
    if not math.isfinite(v):
        return None
    return v / 1000.0 if v > 1e11 else v  # milliseconds


def _line_time(line: str, match: re.Match) -> float | None:
    """The time of an NMEA line: tag block ``c:``, else a leading, else a trailing stamp."""
    for block in _TAG_BLOCK.findall(line[:match.start()]):
        for part in block.split("*")[0].split(","):
            if part.startswith("c:"):
                t = _seconds(part[2:])
                if t is not None:
                    return t
    head = _TAG_BLOCK.sub("", line[:match.start()])
    if head.strip():
        t = _seconds(head)
        if t is not None:
            return t
    tail = line[match.end():]
    return _seconds(tail) if tail.strip() else None


def read_nmea(path: str | Path) -> AISData:
    """Read raw ``!AIVDM``/``!AIVDO`` sentences with ``pyais`` (optional extra ``[ais]``).

    Position reports (types 1, 2, 3, 18, 19, 27) are kept; other messages are counted as
    ``not_position``, lines without a time as ``no_time``, bad checksums as
    ``bad_checksum``, undecodable sentences as ``unparseable``. Multi-sentence messages
    are assembled per sequence id and channel.
    """
    try:
        import pyais
        from pyais.exceptions import AISBaseException, InvalidNMEAChecksum
    except ImportError:
        raise ConfigError("reading NMEA (!AIVDM) needs the optional package pyais: "
                          "pip install 'vessel-harness[ais]' (or pip install pyais)") from None
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"AIS file {path} not found")
    try:
        text = path.read_text(errors="replace")
    except OSError as exc:
        raise ConfigError(f"AIS file {path} is not readable ({exc.strerror or exc})") from None
    report = LoadReport(source=str(path), format="nmea")
    rows: list[tuple[float, float, float, float, float, float]] = []
    pending: dict[tuple[str, str], tuple[list[bytes], float | None]] = {}
    for line in text.splitlines():
        if not line.strip():
            continue
        report.rows += 1
        match = _SENTENCE.search(line)
        if match is None:
            report.count("unparseable", 1)
            continue
        sentence = match.group(0)
        t = _line_time(line, match)
        fields = sentence.split(",")
        try:
            total, number = int(fields[1]), int(fields[2])
        except (IndexError, ValueError):
            report.count("unparseable", 1)
            continue
        parts = [sentence.encode()]
        if total > 1:
            key = (fields[3], fields[4] if len(fields) > 4 else "")
            got, t0 = pending.get(key, ([], t))
            if number == 1:
                got, t0 = [], t
            got = got + parts
            if len(got) < total:
                pending[key] = (got, t0)
                continue
            pending.pop(key, None)
            parts, t = got, (t0 if t0 is not None else t)
        try:
            msg = pyais.decode(*parts, error_if_checksum_invalid=True)
        except InvalidNMEAChecksum:
            report.count("bad_checksum", 1)
            continue
        except (AISBaseException, ValueError, IndexError, TypeError):
            report.count("unparseable", 1)
            continue
        if int(getattr(msg, "msg_type", 0)) not in POSITION_TYPES:
            report.count("not_position", 1)
            continue
        if t is None:
            report.count("no_time", 1)
            continue
        d = msg.asdict()
        sog = d.get("speed")
        cog = d.get("course")
        sog = float(sog) if sog is not None and float(sog) < 102.2 else np.nan  # 102.3: n/a
        cog = float(cog) if cog is not None and float(cog) < 360.0 else np.nan  # 360: n/a
        rows.append((float(d.get("mmsi", np.nan)), t, float(d.get("lon", np.nan)),
                     float(d.get("lat", np.nan)), sog, cog))
    report.count("unparseable", sum(len(p) for p, _ in pending.values()))  # incomplete
    if report.dropped.get("no_time") and not rows:
        raise ConfigError(f"AIS file {path}: its sentences carry no time; prefix each line with "
                          "a timestamp (2019-03-07T14:04:56Z !AIVDM,...) or a tag block "
                          "\\c:<unix seconds>*hh\\")
    arr = np.asarray(rows, dtype=float).reshape(-1, 6)
    return _finish(arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 5], report,
                   {"format": "nmea"})


def read_ais(path: str | Path, format: str = "auto") -> AISData:
    """Read an AIS file: ``format`` ``"csv"``, ``"nmea"`` or ``"auto"`` (NMEA when the first
    non-empty line holds an ``!AIVDM``/``!AIVDO`` sentence, else CSV)."""
    if format not in ("auto", "csv", "nmea"):
        raise ConfigError(f"AIS format must be auto, csv or nmea, got {format!r}")
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"AIS file {path} not found")
    if format == "auto":
        try:
            with open(path, errors="replace") as fh:
                head = [ln for ln in itertools.islice(fh, SNIFF_LINES) if ln.strip()]
        except OSError as exc:
            raise ConfigError(f"AIS file {path} is not readable ({exc.strerror or exc})") from None
        # NMEA when most of the first non-empty lines hold a sentence: one junk line (a title,
        # a stray header) must not send a log of sentences to the CSV reader
        hits = sum(bool(_SENTENCE.search(ln)) for ln in head)
        format = "nmea" if head and hits * 2 >= len(head) else "csv"
    return read_nmea(path) if format == "nmea" else read_ais_csv(path)


def load_ais(source: str | Path | AISData | Any) -> AISData:
    """An :class:`AISData` from a file path (CSV or NMEA), an ``AISData`` or an ``(N, 2)``
    lon/lat array."""
    if isinstance(source, AISData):
        return source
    if isinstance(source, (str, Path)):
        return read_ais(source)
    arr = np.asarray(source, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.isfinite(arr).all():
        raise ConfigError("AIS positions must be a CSV path, an AISData or an (N, 2) array of "
                          f"finite lon/lat, got an array of shape {arr.shape}")
    n = arr.shape[0]
    nan = np.full(n, np.nan)
    return AISData(np.zeros(n, np.int64), np.arange(n, dtype=float), arr[:, 0].copy(),
                   arr[:, 1].copy(), nan, nan.copy(), source="<array>",
                   report=LoadReport("<array>", "array", n, n, vessels=1))


def write_ais_csv(data: AISData, path: str | Path, *, iso_times: bool = True) -> Path:
    """Write ``data`` in the harness layout ``mmsi,time,lon,lat,sog,cog`` (atomically);
    times as ISO-8601 UTC (``iso_times``) or seconds."""
    import pandas as pd

    from harness.cache import atomic_write_text

    if iso_times:
        t = pd.to_datetime(np.round(data.time, 3), unit="s", utc=True)
        times = t.strftime("%Y-%m-%dT%H:%M:%S.%f").str[:-3] + "Z"
    else:
        times = pd.Series(data.time).map(lambda v: f"{v:.3f}")
    frame = pd.DataFrame({"mmsi": data.mmsi, "time": np.asarray(times), "lon": np.round(data.lon, 7),
                          "lat": np.round(data.lat, 7), "sog": np.round(data.sog, 2),
                          "cog": np.round(data.cog, 1)})
    path = Path(path)
    try:
        atomic_write_text(path, frame.to_csv(index=False))
    except OSError as exc:
        raise ConfigError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


# ----------------------------------------------------------------------------- cleaning


def clean_ais(data: AISData, geomap: Any = None, *, max_speed_kn: float = 50.0) -> AISData:
    """Drop reports outside ``geomap`` or on its land (when given) and *jumps*: a report
    that implies more than ``max_speed_kn`` knots from the vessel's previous kept report
    (an outlier is dropped, the vessel's next report is compared with the last good one).
    Counts go to a copy of ``data.report``."""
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
    if len(d) > 1 and max_speed_kn > 0:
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


# ----------------------------------------------------------------------------- tracks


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


# ----------------------------------------------------------------------------- synthetic


def _polyline_at(path: np.ndarray, cum_nm: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and segment indices at distances ``s`` (nm) along a polyline."""
    seg = np.clip(np.searchsorted(cum_nm, s, side="right") - 1, 0, len(path) - 2)
    span = cum_nm[seg + 1] - cum_nm[seg]
    f = np.where(span > 0, (s - cum_nm[seg]) / np.where(span > 0, span, 1.0), 0.0)
    f = np.clip(f, 0.0, 1.0)[:, None]
    return path[seg] + f * (path[seg + 1] - path[seg]), seg


def synthetic_traffic(geomap: Any, vessels: int = 50, duration: float = 3600.0, *, seed: int = 0,
                      speed_kn: tuple[float, float] = (5.0, 15.0), report_interval: float = 10.0,
                      planner: Any = "floyd", planner_params: dict[str, Any] | None = None,
                      max_tries: int = 200) -> AISData:
    """SYNTHETIC traffic: ``vessels`` vessels that sail planner paths between random water
    points of ``geomap`` for ``duration`` seconds, reporting every ``report_interval`` s.

    Each vessel starts at a random water point; per leg it draws a destination on water
    that the planner connects and a speed uniform in ``speed_kn`` knots, sails the path at
    that speed (distances in nautical miles, see the module docstring) and starts the next
    leg where it arrived. ``sog`` is the leg's speed, ``cog`` the course (degrees clockwise
    from north). MMSIs are ``900000001, ...``; the clock starts at 2020-01-01T00:00:00Z.
    ``planner`` is a planner plugin name or a prepared :class:`~harness.planning.PathPlanner`.
    """
    from harness.planning import PathPlanner

    vessels = int(vessels)
    if vessels < 1:
        raise ConfigError(f"synthetic traffic needs at least one vessel, got {vessels}")
    if not (duration > 0 and report_interval > 0 and math.isfinite(duration)
            and math.isfinite(report_interval)):
        raise ConfigError(f"duration and report_interval must be finite numbers > 0 seconds, got "
                          f"{duration!r} and {report_interval!r}")
    reports = vessels * (duration / report_interval + 1)
    if reports > MAX_RESAMPLED_POINTS:
        raise ConfigError(f"{vessels} vessels for {duration:g} s, reporting every "
                          f"{report_interval:g} s, make {reports:,.0f} reports (limit "
                          f"{MAX_RESAMPLED_POINTS:,}); shorten the duration or report less often")
    lo, hi = (float(v) for v in speed_kn)
    if not 0 < lo <= hi:
        raise ConfigError(f"speed_kn must be (min, max) knots with 0 < min <= max, got {speed_kn!r}")
    if isinstance(planner, PathPlanner):
        plan = planner
    else:
        from harness.registry import get_registry

        plan = get_registry().create("planner", planner, **(planner_params or {}))
        plan = plan.prepare(geomap) or plan
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(0x5A15,)))
    water = np.flatnonzero(~geomap.land)
    if not water.size:
        raise ConfigError(f"map {geomap.name!r} has no water for synthetic traffic")
    lon_min, _, _, lat_max = geomap.bbox
    res, w = geomap.resolution, geomap.width

    def water_point() -> np.ndarray:
        r, c = divmod(int(water[rng.integers(water.size)]), w)
        u = rng.random(2)
        return np.array([lon_min + (c + u[0]) * res, lat_max - (r + u[1]) * res])

    times = np.arange(0.0, float(duration) + 1e-9, float(report_interval))
    cols: list[np.ndarray] = []
    for v in range(vessels):
        pos = water_point()
        t_leg, out_pos, out_sog, out_cog, filled = 0.0, [], [], [], 0
        tries = 0
        while filled < len(times) and tries < max_tries:
            dest = water_point()
            res_plan = plan.plan((float(pos[0]), float(pos[1])), (float(dest[0]), float(dest[1])))
            path = np.asarray(res_plan.path, dtype=float).reshape(-1, 2)
            if not res_plan.reachable or len(path) < 2:
                tries += 1
                if tries % 20 == 0:  # stuck in a tiny basin: start somewhere else
                    pos = water_point()
                continue
            tries = 0
            seg_nm = distance_nm(path[:-1, 0], path[:-1, 1], path[1:, 0], path[1:, 1])
            cum = np.concatenate([[0.0], np.cumsum(seg_nm)])
            if cum[-1] <= 0:
                continue
            speed = float(rng.uniform(lo, hi))
            t_end = t_leg + cum[-1] / speed * 3600.0
            sel = times[filled:]
            sel = sel[sel < t_end] if t_end < times[-1] else sel
            if sel.size:
                p, seg = _polyline_at(path, cum, (sel - t_leg) * speed / 3600.0)
                d = path[seg + 1] - path[seg]
                course = np.degrees(np.arctan2(d[:, 0] * np.cos(np.radians(p[:, 1])), d[:, 1])) % 360
                out_pos.append(p)
                out_sog.append(np.full(sel.size, speed))
                out_cog.append(course)
                filled += sel.size
            pos, t_leg = path[-1].copy(), t_end
        if not filled:
            continue
        p = np.concatenate(out_pos)
        n = len(p)
        cols.append(np.column_stack([np.full(n, SYNTHETIC_MMSI + v, dtype=float),
                                     SYNTHETIC_EPOCH + times[:n], p, np.concatenate(out_sog),
                                     np.concatenate(out_cog)]))
    if not cols:
        raise ConfigError(f"no synthetic vessel could sail on map {geomap.name!r}: the planner "
                          "connects no two water points")
    a = np.concatenate(cols)
    name = f"synthetic:{geomap.name or 'map'}:{vessels}x{duration:g}s:seed{seed}"
    report = LoadReport(source=name, format="synthetic", rows=len(a), kept=len(a),
                        vessels=len(cols), time_span=(float(a[:, 1].min()), float(a[:, 1].max())),
                        notes=["SYNTHETIC traffic (planner paths between random water points)"])
    return AISData(mmsi=a[:, 0].astype(np.int64), time=a[:, 1], lon=a[:, 2], lat=a[:, 3],
                   sog=a[:, 4], cog=a[:, 5], source=name, dropped=0,
                   meta={"synthetic": True, "format": "synthetic"}, report=report)


def iter_sentences(data: AISData, *, tag_blocks: bool = True) -> Iterable[str]:
    """NMEA ``!AIVDM`` type-1 sentences for ``data`` (needs ``pyais``), with a tag block
    ``\\c:<unix seconds>*hh\\`` per line when ``tag_blocks`` (for tests and round trips)."""
    from pyais.encode import encode_dict

    for m, t, lon, lat, sog, cog in zip(data.mmsi, data.time, data.lon, data.lat, data.sog,
                                        data.cog):
        msg = {"type": 1, "mmsi": int(m), "lon": float(lon), "lat": float(lat),
               "speed": 0.0 if not np.isfinite(sog) else float(sog),
               "course": 0.0 if not np.isfinite(cog) else float(cog)}
        for s in encode_dict(msg, talker_id="AI", sentence_type="VDM"):
            if tag_blocks:
                body = f"c:{int(t)}"
                cs = 0
                for ch in body:
                    cs ^= ord(ch)
                yield f"\\{body}*{cs:02X}\\{s}"
            else:
                yield s
