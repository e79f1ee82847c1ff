"""``harness ais synth|show|check``: synthetic traffic, track plots and load reports.

``synth`` writes SYNTHETIC traffic (planner paths between random water points at 5–15
knots) in the harness CSV layout ``mmsi,time,lon,lat,sog,cog``, so it can be looked at and
replaced with real AIS data; ``show`` draws the cleaned tracks of an AIS file (CSV or
NMEA) on a map; ``check`` prints the load report (rows kept, dropped and why).
"""

from __future__ import annotations

import argparse
import io
import math
from pathlib import Path
from typing import Any

import numpy as np

from harness.cli.common import add_param_option, check_dpi, parse_params
from harness.errors import ConfigError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ais", help="AIS traffic: synthetic traffic, track plots, load reports",
                       description="Read, clean, draw and synthesise AIS vessel traffic "
                                   "(see docs/multi-vessel.md).",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness ais check track.csv --map halifax\n  harness ais synth --map halifax --vessels 20 --out synth.csv")
    actions = p.add_subparsers(dest="ais_command", metavar="ACTION", required=True)

    s = actions.add_parser("synth", help="write SYNTHETIC traffic as an AIS CSV",
                           description="Vessels sailing planner paths between random water "
                                       "points of a map at 5-15 knots, written as "
                                       "mmsi,time,lon,lat,sog,cog (synthetic, not real AIS).",
                           formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness ais synth --map halifax --vessels 20 --out synth.csv")
    _map_options(s)
    s.add_argument("--vessels", type=int, default=50, help="number of vessels (default 50)")
    s.add_argument("--duration", type=float, default=3600.0, metavar="S",
                   help="seconds of traffic (default 3600)")
    s.add_argument("--interval", type=float, default=10.0, metavar="S",
                   help="seconds between reports (default 10)")
    s.add_argument("--speed", default="5,15", metavar="MIN,MAX",
                   help="speed range in knots (default 5,15)")
    s.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    s.add_argument("--planner", default="floyd", help="path planner plugin (default floyd)")
    s.add_argument("--pattern", default="random",
                   choices=["random", "lanes", "head-on", "crossing"],
                   help="random destinations (default), or two-way flows on fixed lanes: "
                        "lanes (3), head-on (one lane), crossing (two at right angles)")
    s.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV")
    s.set_defaults(func=synth)

    for name, text in (("show", "draw the cleaned tracks of an AIS file on a map (PNG)"),
                       ("check", "print the load report of an AIS file")):
        a = actions.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".",
                               formatter_class=argparse.RawDescriptionHelpFormatter, epilog=f"examples:\n  harness ais {name} track.csv --map halifax"
                                      + (" --out tracks.png" if name == "show" else ""))
        a.add_argument("file", metavar="FILE", help="AIS CSV or NMEA (!AIVDM) file")
        _map_options(a)
        a.add_argument("--format", default="auto", choices=("auto", "csv", "nmea"),
                       help="file format (default: detect)")
        a.add_argument("--time-step", type=float, default=20.0, metavar="S",
                       help="resampling step in seconds (default 20, the env's)")
        a.add_argument("--max-gap", type=float, default=900.0, metavar="S",
                       help="split tracks at gaps longer than this (default 900 s)")
        a.add_argument("--max-speed", type=float, default=50.0, metavar="KN",
                       help="drop reports implying more than this speed (default 50 kn)")
        if name == "show":
            a.add_argument("--out", required=True, metavar="FILE.png", help="output PNG")
            a.add_argument("--dpi", type=int, default=150, help="image resolution (default 150)")
            a.add_argument("--raw", action="store_true",
                           help="also draw the raw reports that were dropped (grey crosses)")
        a.set_defaults(func=show if name == "show" else check)


def _map_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--map", default="halifax", help="map plugin (default halifax)")
    add_param_option(p, "map")


def _geomap(args: argparse.Namespace) -> Any:
    from harness.maps import load_map
    from harness.registry import get_registry

    info = get_registry().info("map", args.map)
    if info.capabilities.get("env_kind", "nav") != "nav":
        raise ConfigError(f"map {args.map!r} is a grid-world map; AIS traffic needs a real map "
                          "(e.g. halifax, montreal)")
    return load_map(args.map, **parse_params(args.param))


def synth(args: argparse.Namespace) -> int:
    from harness.ais.data import MAX_SPEED_KN
    from harness.ais.readers import write_ais_csv
    from harness.ais.synth import synthetic_traffic

    try:
        lo, hi = (float(v) for v in str(args.speed).split(","))
    except ValueError:
        raise ConfigError(f"--speed must be MIN,MAX knots (e.g. 5,15), got {args.speed!r}") from None
    if not 0 < lo <= hi <= MAX_SPEED_KN:  # faster, a vessel would plan a leg per report
        raise ConfigError(f"--speed must be MIN,MAX knots with 0 < MIN <= MAX <= {MAX_SPEED_KN:g}, "
                          f"got {args.speed!r}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be a non-negative integer, got {args.seed}")
    geomap = _geomap(args)
    data = synthetic_traffic(geomap, args.vessels, args.duration, seed=args.seed,
                             speed_kn=(lo, hi), report_interval=args.interval,
                             planner=args.planner, pattern=args.pattern)
    out = write_ais_csv(data, args.out)
    print(f"wrote {out}: SYNTHETIC traffic, {len(data.vessels)} vessels, {len(data)} reports "
          f"every {args.interval:g} s over {args.duration:g} s on {geomap.name} "
          f"({lo:g}-{hi:g} kn; MMSIs from {int(data.mmsi.min())})")
    return 0


def _load(args: argparse.Namespace) -> tuple[Any, Any, Any]:
    from harness.ais.readers import read_ais
    from harness.ais.tracks import clean_ais, resample_tracks

    geomap = _geomap(args)
    raw = read_ais(args.file, format=args.format)
    clean = clean_ais(raw, geomap, max_speed_kn=args.max_speed)
    tracks = resample_tracks(clean, args.time_step, max_gap_s=args.max_gap)
    return geomap, raw, tracks


def _report_lines(tracks: Any) -> list[str]:
    r = tracks.report
    lines = [r.summary()]
    for reason, n in r.dropped.items():
        lines.append(f"  dropped {n:>7d}  {reason.replace('_', ' ')}")
    if r.time_span:
        import pandas as pd

        a, b = (pd.Timestamp(round(t, 3), unit="s", tz="UTC").isoformat() for t in r.time_span)
        lines.append(f"  time span {a} .. {b}")
    lines.append(f"  resampled to {tracks.time_step:g} s: {len(tracks)} tracks, "
                 f"{tracks.n_steps} steps, at most {int(tracks.counts().max())} vessels at once")
    lines.extend(f"  note: {n}" for n in r.notes)
    return lines


def check(args: argparse.Namespace) -> int:
    _, _, tracks = _load(args)
    print("\n".join(_report_lines(tracks)))
    return 0


def render_tracks(geomap: Any, tracks: Any, raw: Any = None, dpi: int = 150,
                  title: str | None = None) -> bytes:
    """PNG bytes: the map with every resampled track (one colour per vessel, a dot at its
    start, an arrow at its end) and, when ``raw`` is given, the raw reports as crosses."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    from harness.cli.maps import LAND_COLOUR, WATER_COLOUR

    lon_min, lon_max, lat_min, lat_max = geomap.bbox
    aspect = 1.0 / max(math.cos(math.radians((lat_min + lat_max) / 2)), 0.05)
    width_in = 8.0
    height_in = min(max(width_in * geomap.height * aspect / geomap.width, 2.5), 16.0) + 0.8
    fig = Figure(figsize=(width_in, height_in))
    ax = fig.add_subplot()
    ax.imshow(geomap.land.astype(np.uint8), cmap=ListedColormap([WATER_COLOUR, LAND_COLOUR]),
              vmin=0, vmax=1, extent=(lon_min, lon_max, lat_min, lat_max), origin="upper",
              interpolation="nearest", aspect=aspect)
    if raw is not None and len(raw):
        ax.plot(raw.lon, raw.lat, "x", color="0.45", markersize=3, linewidth=0.5,
                label="raw reports")
    cmap = matplotlib.colormaps["tab20"]
    vessels = {int(m): k for k, m in enumerate(np.unique(tracks.mmsi))}
    for i in range(len(tracks)):
        p = tracks.track(i)
        col = cmap(vessels[int(tracks.mmsi[i])] % 20)
        ax.plot(p[:, 0], p[:, 1], "-", color=col, linewidth=1.0, alpha=0.9)
        ax.plot(p[0, 0], p[0, 1], "o", color=col, markersize=2.5)
        if len(p) >= 2:
            ax.annotate("", xy=(p[-1, 0], p[-1, 1]), xytext=(p[-2, 0], p[-2, 1]),
                        arrowprops={"arrowstyle": "-|>", "color": col, "lw": 1.0})
    ax.set_xlim(lon_min, lon_max)
    ax.set_ylim(lat_min, lat_max)
    ax.set_xlabel("longitude (deg)")
    ax.set_ylabel("latitude (deg)")
    ax.ticklabel_format(useOffset=False, style="plain")
    r = tracks.report
    kind = "SYNTHETIC traffic" if tracks.synthetic else "AIS"
    ax.set_title(title or f"{kind}: {Path(r.source).name}\n"
                 f"{len(vessels)} vessels, {len(tracks)} tracks, {r.kept} of {r.rows} reports kept "
                 f"on {geomap.name}", fontsize=9)
    if raw is not None and len(raw):
        ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def show(args: argparse.Namespace) -> int:
    from harness.cache import atomic_write_bytes

    check_dpi(args.dpi)
    geomap, raw, tracks = _load(args)
    png = render_tracks(geomap, tracks, raw=raw if args.raw else None, dpi=args.dpi)
    out = Path(args.out)
    try:
        atomic_write_bytes(out, png)
    except OSError as exc:
        raise ConfigError(f"cannot write {out}: {exc.strerror or exc}") from None
    print(f"wrote {out}")
    print("\n".join(_report_lines(tracks)))
    return 0
