"""``harness plan MAP --from LON,LAT --to LON,LAT``: plan a path, simplify it, print or draw it.

``--compare`` draws the README figure instead: Floyd vs Modified-Floyd paths and RDP vs
LARDP kept points for the same query.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from harness.cache import atomic_write_bytes
from harness.cli.common import add_param_option, check_dpi, parse_params
from harness.errors import ConfigError, HarnessError
from harness.maps import GeoMap, load_map
from harness.planning import (
    PathPlanner,
    PlanResult,
    Simplifier,
    land_distance_px,
    path_clearance_deg,
    path_in_water,
    segments_in_water,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plan", help="plan a path on a map and simplify it (see `harness list --kind planner`)",
        description="Plan a shortest water path between two lon/lat points, simplify it and "
                    "print it (--json) or draw it (--out). Negative longitudes work as "
                    "--from=-63.6,44.6 or --from -63.6,44.6.",
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness plan halifax --from -63.57,44.64 --to -63.52,44.62 --json\n  harness plan montreal --from -73.55,45.50 --to -73.50,45.55 --planner floyd --out plan.png")
    p.add_argument("map", help="map plugin name, e.g. halifax, montreal, gshhs")
    add_param_option(p, "map")
    p.add_argument("--resolution", type=float, metavar="DEG",
                   help="map degrees per pixel (same as --param resolution=DEG)")
    p.add_argument("--from", dest="start", required=True, metavar="LON,LAT", help="start point")
    p.add_argument("--to", dest="goal", required=True, metavar="LON,LAT", help="goal point")
    p.add_argument("--planner", default="floyd", help="path planner plugin (default floyd)")
    p.add_argument("--planner-param", action="append", default=[], metavar="KEY=VALUE",
                   help="planner parameter, repeatable, e.g. nodes_x=150 or penalties=[3,1.5]")
    p.add_argument("--simplifier", default="lardp", help="simplifier plugin (default lardp)")
    p.add_argument("--simplifier-param", action="append", default=[], metavar="KEY=VALUE",
                   help="simplifier parameter, repeatable, e.g. tolerance=0.002")
    p.add_argument("--json", action="store_true", help="print a JSON object (path, simplified, ...)")
    p.add_argument("--out", metavar="FILE.png", help="draw the map, the path and the kept points")
    p.add_argument("--compare", action="store_true",
                   help="with --out: draw floyd vs modified-floyd and rdp vs lardp (README figure)")
    p.add_argument("--dpi", type=int, default=150, help="image resolution (default 150)")
    p.set_defaults(func=run)


def parse_point(text: str, what: str) -> tuple[float, float]:
    parts = [t for t in str(text).replace(" ", "").split(",") if t]
    try:
        lon, lat = (float(v) for v in parts)
    except ValueError:
        raise ConfigError(f"--{what} {text!r} is not LON,LAT (e.g. --{what}=-63.6,44.6)") from None
    if not (math.isfinite(lon) and math.isfinite(lat)):
        raise ConfigError(f"--{what} {text!r} must be finite numbers")
    return lon, lat


def _create(kind: str, name: str, params: dict[str, Any]) -> Any:
    from harness.registry import get_registry

    return get_registry().create(kind, name, **params)


def plan_once(geomap: GeoMap, planner: PathPlanner, simplifier: Simplifier,
              start: tuple[float, float], goal: tuple[float, float]) -> tuple[PlanResult, np.ndarray]:
    """Plan and simplify; :class:`HarnessError` (one line) when there is no plan."""
    res = planner.plan(start, goal)
    if not res.reachable:
        raise HarnessError(f"no plan on {geomap.name!r}: {res.reason}")
    return res, simplifier.simplify(res.path, geomap)


def run(args: argparse.Namespace) -> int:
    if args.compare and not args.out:
        raise ConfigError("--compare draws a figure: give --out FILE.png")
    check_dpi(args.dpi)
    start, goal = parse_point(args.start, "from"), parse_point(args.goal, "to")
    map_params = parse_params(args.param)
    if args.resolution is not None:
        map_params["resolution"] = args.resolution
    geomap = load_map(args.map, **map_params)
    planner_params = parse_params(args.planner_param)
    simplifier_params = parse_params(args.simplifier_param)
    if args.compare:
        png, summary = draw_comparison(geomap, start, goal, planner_params, simplifier_params,
                                       dpi=args.dpi)
        _write(Path(args.out), png)
        print(json.dumps(summary, indent=2) if args.json else
              f"wrote {args.out}: " + "; ".join(f"{k} {v}" for k, v in summary["text"].items()))
        return 0
    planner = _create("planner", args.planner, planner_params)
    simplifier = _create("simplifier", args.simplifier, simplifier_params)
    t0 = time.perf_counter()
    planner.prepare(geomap)
    t1 = time.perf_counter()
    res, kept = plan_once(geomap, planner, simplifier, start, goal)
    t2 = time.perf_counter()
    out = {
        "map": geomap.name, "planner": args.planner, "simplifier": args.simplifier,
        "from": list(start), "to": list(goal),
        "path": res.path.tolist(), "simplified": kept.tolist(),
        "length_deg": res.length_deg,
        "simplified_length_deg": float(np.hypot(*np.diff(kept, axis=0).T).sum()),
        "simplified_in_water": path_in_water(geomap, kept),
        "prepare_s": round(t1 - t0, 4), "plan_s": round(t2 - t1, 6),
    }
    describe = getattr(planner, "describe", None)
    if callable(describe):
        out["planner_info"] = describe()
    if args.out:
        _write(Path(args.out), draw_plan(geomap, res.path, kept, f"{args.planner} + {args.simplifier}",
                                         dpi=args.dpi))
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{geomap.name}: {args.planner} path of {len(res.path)} points, "
              f"{res.length_deg:.5f} deg; {args.simplifier} keeps {len(kept)}"
              + ("" if out["simplified_in_water"] else " (the simplified path crosses land)")
              + (f"; wrote {args.out}" if args.out else ""))
        for lon, lat in kept:
            print(f"  {lon:.6f},{lat:.6f}")
    return 0


def _write(path: Path, data: bytes) -> None:
    try:
        atomic_write_bytes(path, data)
    except OSError as exc:
        raise ConfigError(f"cannot write {path}: {exc.strerror or exc}") from None


# -- drawing --------------------------------------------------------------------------------------

def _axes_map(ax: Any, geomap: GeoMap, window: tuple[float, float, float, float] | None) -> None:
    from matplotlib.colors import ListedColormap

    from harness.cli.maps import LAND_COLOUR, WATER_COLOUR

    lon_min, lon_max, lat_min, lat_max = geomap.bbox
    aspect = 1.0 / max(math.cos(math.radians((lat_min + lat_max) / 2)), 0.05)
    ax.imshow(geomap.land.astype(np.uint8), cmap=ListedColormap([WATER_COLOUR, LAND_COLOUR]),
              vmin=0, vmax=1, extent=(lon_min, lon_max, lat_min, lat_max), origin="upper",
              interpolation="nearest", aspect=aspect)
    if window:
        ax.set_xlim(window[0], window[1])
        ax.set_ylim(window[2], window[3])
    ax.set_xlabel("longitude (deg)")
    ax.set_ylabel("latitude (deg)")
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.tick_params(labelsize=7)


def _window(geomap: GeoMap, paths: list[np.ndarray], margin: float = 0.25,
            minimum: float = 0.01) -> tuple[float, float, float, float]:
    pts = np.vstack(paths)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = np.maximum(hi - lo, minimum)
    mid = (lo + hi) / 2
    half = span * (0.5 + margin)
    b = geomap.bbox
    return (max(b[0], mid[0] - half[0]), min(b[1], mid[0] + half[0]),
            max(b[2], mid[1] - half[1]), min(b[3], mid[1] + half[1]))


def _png(fig: Any, dpi: int) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def draw_plan(geomap: GeoMap, path: np.ndarray, kept: np.ndarray, label: str, dpi: int = 150) -> bytes:
    """PNG of the map, the planned path and the simplified (kept) points."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6.5))
    ax = fig.add_subplot()
    _axes_map(ax, geomap, None)
    ax.plot(path[:, 0], path[:, 1], "-", color="tab:red", lw=1.2, label=f"path ({len(path)} points)")
    ax.plot(kept[:, 0], kept[:, 1], "o--", color="black", ms=4, lw=0.8,
            label=f"kept ({len(kept)} points)")
    ax.plot(*path[0], "s", color="tab:green", ms=7, label="start")
    ax.plot(*path[-1], "*", color="tab:purple", ms=11, label="goal")
    ax.set_title(f"{geomap.name}: {label}", fontsize=10)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    return _png(fig, dpi)


def draw_comparison(geomap: GeoMap, start: tuple[float, float], goal: tuple[float, float],
                    planner_params: dict[str, Any] | None = None,
                    simplifier_params: dict[str, Any] | None = None,
                    dpi: int = 150) -> tuple[bytes, dict[str, Any]]:
    """The README figure: (a) floyd vs modified-floyd paths, (b) rdp vs lardp kept points
    (on the floyd path). Returns the PNG and a summary of the numbers drawn."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    planner_params = planner_params or {}
    simplifier_params = simplifier_params or {}
    dist = land_distance_px(geomap)
    paths: dict[str, PlanResult] = {}
    for name in ("floyd", "modified-floyd"):
        planner = _create("planner", name, planner_params).prepare(geomap)
        res = planner.plan(start, goal)
        if not res.reachable:
            raise HarnessError(f"no plan on {geomap.name!r}: {res.reason}")
        paths[name] = res
    base = paths["floyd"].path
    kept = {name: _create("simplifier", name, simplifier_params).simplify(base, geomap)
            for name in ("rdp", "lardp")}
    clear = {k: path_clearance_deg(geomap, v.path, distance_px=dist) for k, v in paths.items()}
    summary: dict[str, Any] = {
        "map": geomap.name, "from": list(start), "to": list(goal),
        "length_deg": {k: v.length_deg for k, v in paths.items()},
        "min_clearance_deg": clear,
        "kept_points": {k: len(v) for k, v in kept.items()},
        "simplified_in_water": {k: path_in_water(geomap, v) for k, v in kept.items()},
    }
    summary["text"] = {
        "floyd": f"{clear['floyd']:.5f} deg clearance",
        "modified-floyd": f"{clear['modified-floyd']:.5f} deg clearance",
        "rdp": f"{len(kept['rdp'])} points" + ("" if summary["simplified_in_water"]["rdp"]
                                               else " (crosses land)"),
        "lardp": f"{len(kept['lardp'])} points",
    }
    window = _window(geomap, [p.path for p in paths.values()])
    fig = Figure(figsize=(11, 6.4))
    ax1, ax2 = fig.subplots(1, 2)
    _axes_map(ax1, geomap, window)
    for (name, res), colour in zip(paths.items(), ("tab:red", "tab:blue")):
        ax1.plot(res.path[:, 0], res.path[:, 1], "-", color=colour, lw=1.6,
                 label=f"{name}: {res.length_deg:.4f} deg long, min clearance {clear[name]:.5f} deg")
    ax1.set_title("(a) Floyd vs Modified Floyd", fontsize=10)
    _axes_map(ax2, geomap, window)
    ax2.plot(base[:, 0], base[:, 1], "-", color="0.45", lw=1.0, label="floyd path")
    for (name, pts), (colour, style, ms, lw) in zip(
            kept.items(), (("tab:orange", "o-", 7, 2.6), ("tab:green", "s-", 3.5, 1.1))):
        crosses = "" if summary["simplified_in_water"][name] else ", crosses land"
        ax2.plot(pts[:, 0], pts[:, 1], style, color=colour, ms=ms, lw=lw,
                 label=f"{name}: {len(pts)} points kept{crosses}")
    bad = ~segments_in_water(geomap, kept["rdp"][:-1], kept["rdp"][1:])
    for i in np.flatnonzero(bad):
        seg = kept["rdp"][i:i + 2]
        ax2.plot(seg[:, 0], seg[:, 1], "-", color="crimson", lw=3.2,
                 label="rdp segment over land" if i == np.flatnonzero(bad)[0] else None)
        t = np.linspace(0, 1, 4000)[:, None]
        pts = seg[0] + t * (seg[1] - seg[0])
        on_land = geomap.is_land(pts[:, 0], pts[:, 1])
        centre = pts[on_land].mean(axis=0) if on_land.any() else seg.mean(axis=0)
        ax2.plot(*centre, "o", ms=18, mfc="none", mec="crimson", mew=1.5)
    ax2.set_title("(b) RDP vs Land-Attended RDP", fontsize=10)
    for ax in (ax1, ax2):
        ax.plot(*start, "s", color="black", ms=6)
        ax.plot(*goal, "*", color="black", ms=10)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), fontsize=8, frameon=False)
    fig.suptitle(f"{geomap.name}: planners from {start[0]:.4f},{start[1]:.4f} "
                 f"to {goal[0]:.4f},{goal[1]:.4f}", fontsize=11)
    fig.tight_layout()
    return _png(fig, dpi), summary
