"""AIS readers and writers: CSV layouts (:func:`read_ais_csv`), raw NMEA sentences
(:func:`read_nmea`, optional ``pyais``), :func:`read_ais` (either, by sniffing),
:func:`load_ais`, :func:`write_ais_csv` and :func:`iter_sentences`. Layouts and time formats:
see :mod:`harness.ais`."""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from harness.ais.data import SYNTHETIC_MMSI, AISData, LoadReport, finish_reports
from harness.errors import ConfigError
from harness.files import check_input_file, env_limit

#: largest AIS file any reader opens (CSV or NMEA; a day of a busy port is tens of MB, and
#: 100 MB of NMEA takes about half a minute to decode); HARNESS_MAX_AIS_BYTES raises it
MAX_AIS_BYTES = 100_000_000


def check_ais_file(path: str | Path) -> int:
    """The size of AIS file ``path``: a regular file of at most :data:`MAX_AIS_BYTES`
    (HARNESS_MAX_AIS_BYTES); :class:`ConfigError` otherwise (missing, a FIFO or device, too
    large)."""
    return check_input_file(path, "AIS file", env_limit("HARNESS_MAX_AIS_BYTES", MAX_AIS_BYTES),
                            "HARNESS_MAX_AIS_BYTES=N")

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
    check_ais_file(path)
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
    data = finish_reports(num("mmsi"), time, num("lon"), num("lat"), num("sog"), num("cog"), report,
                   {"columns": cols, "format": report.format})
    if (data.mmsi >= SYNTHETIC_MMSI).all() and (data.mmsi < SYNTHETIC_MMSI + 999_999).all():
        data.meta["synthetic"] = True  # written by `harness ais synth`
        report.notes.append("SYNTHETIC traffic (MMSIs from 900000001, as `harness ais synth` "
                            "writes them)")
    return data



#: lines read to tell NMEA from CSV
SNIFF_LINES = 20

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
    check_ais_file(path)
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
    return finish_reports(arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 5], report,
                   {"format": "nmea"})


def read_ais(path: str | Path, format: str = "auto") -> AISData:
    """Read an AIS file: ``format`` ``"csv"``, ``"nmea"`` or ``"auto"`` (NMEA when the first
    non-empty line holds an ``!AIVDM``/``!AIVDO`` sentence, else CSV)."""
    if format not in ("auto", "csv", "nmea"):
        raise ConfigError(f"AIS format must be auto, csv or nmea, got {format!r}")
    path = Path(path)
    check_ais_file(path)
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
