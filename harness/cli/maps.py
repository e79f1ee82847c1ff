"""``harness map export|show|list``: write a map plugin's raster to ``.npz``, draw it to
``.png``, or list every map plugin with its box and description."""

from __future__ import annotations

import argparse
import io
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from harness.cache import atomic_write_bytes
from harness.cli.common import add_param_option, check_dpi, parse_params
from harness.errors import ConfigError
from harness.maps import GeoMap, load_map

WATER_COLOUR = "#9ecae1"
LAND_COLOUR = "#d9c89e"


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("map", help="export or draw a map (see `harness list --kind map`)",
                       description="Build a map plugin's land raster and export or draw it.",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness map list\n  harness map show montreal --out montreal.png\n  harness map export halifax --resolution 0.0005 --out h.npz")
    actions = p.add_subparsers(dest="map_command", metavar="ACTION", required=True)
    for action, suffix, text in (
        ("export", ".npz", "write arrays land (bool, H x W, row 0 north), bbox, resolution"),
        ("show", ".png", "draw the map (water, land, axes in degrees) with matplotlib"),
    ):
        a = actions.add_parser(action, help=text, description=text[0].upper() + text[1:] + ".",
                               formatter_class=argparse.RawDescriptionHelpFormatter, epilog=f"examples:\n  harness map {action} halifax --out halifax{suffix}\n"
                                      f"  harness map {action} gshhs --param bbox=[-63.7,44.5,-63.4,44.8] --out h{suffix}")
        a.add_argument("name", metavar="NAME", help="map plugin name, e.g. halifax, montreal, gshhs, toy-horizontal")
        add_param_option(a, "map")
        a.add_argument("--resolution", type=float, metavar="DEG",
                       help="degrees per pixel (same as --param resolution=DEG)")
        a.add_argument("--out", required=True, metavar=f"FILE{suffix}", help="output file")
        if action == "show":
            a.add_argument("--dpi", type=int, default=150, help="image resolution (default 150)")
        a.set_defaults(func=export if action == "export" else show)
    ls = actions.add_parser("list", help="every map plugin: kind, fixed box, distribution, description",
                            description="Every map plugin the registry found (the harbour catalogue "
                                        "included): its kind, its fixed box if it has one, the "
                                        "distribution it came from and its description.",
                            formatter_class=argparse.RawDescriptionHelpFormatter, epilog="examples:\n  harness map list\n  harness map list --json")
    ls.add_argument("--json", action="store_true", help="one JSON object per map")
    ls.set_defaults(func=list_maps)


def _load(args: argparse.Namespace) -> GeoMap:
    params = parse_params(args.param)
    if args.resolution is not None:
        params["resolution"] = args.resolution
    return load_map(args.name, **params)


def _write(path: Path, data: bytes) -> None:
    try:
        atomic_write_bytes(path, data)
    except OSError as exc:
        raise ConfigError(f"cannot write {path}: {exc.strerror or exc}") from None


def _summary(geomap: GeoMap) -> str:
    return (f"{geomap.name}: {geomap.width} x {geomap.height} px (W x H), "
            f"{geomap.resolution:g} deg/px, bbox {list(geomap.bbox)}, "
            f"water {100 * geomap.water_fraction:.1f} %")


def export(args: argparse.Namespace) -> int:
    geomap = _load(args)
    buf = io.BytesIO()
    np.savez_compressed(buf, land=geomap.land, bbox=np.asarray(geomap.bbox, dtype=np.float64),
                        resolution=np.float64(geomap.resolution))
    out = Path(args.out)
    _write(out, buf.getvalue())
    print(f"wrote {out}: {_summary(geomap)}")
    return 0


def map_aspect(geomap: GeoMap, grid: bool = False) -> float:
    """Height / width of a degree on the ground: a degree of longitude is cos(latitude) times a
    degree of latitude (1 for grid maps)."""
    if grid:
        return 1.0
    lat_min, lat_max = geomap.bbox[2:]
    return 1.0 / max(math.cos(math.radians((lat_min + lat_max) / 2)), 0.05)


def draw_map(ax: Any, geomap: GeoMap, grid: bool = False) -> None:
    """Water and land of ``geomap`` on a matplotlib axis, in degrees, row 0 north."""
    from matplotlib.colors import ListedColormap

    lon_min, lon_max, lat_min, lat_max = geomap.bbox
    ax.imshow(geomap.land.astype(np.uint8), cmap=ListedColormap([WATER_COLOUR, LAND_COLOUR]),
              vmin=0, vmax=1, extent=(lon_min, lon_max, lat_min, lat_max), origin="upper",
              interpolation="nearest", aspect=map_aspect(geomap, grid))


def render(geomap: GeoMap, grid: bool = False, dpi: int = 150) -> bytes:
    """PNG bytes of the map: water and land, axes in degrees (geographic aspect unless ``grid``)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    lon_min, lon_max, lat_min, lat_max = geomap.bbox
    width_in = 8.0
    aspect = map_aspect(geomap, grid)
    height_in = min(max(width_in * geomap.height * aspect / geomap.width, 2.5), 16.0) + 0.8
    fig = Figure(figsize=(width_in, height_in))
    ax = fig.add_subplot()
    draw_map(ax, geomap, grid)
    if grid:
        ax.set_xticks(np.arange(lon_min, lon_max + 1e-9, geomap.resolution))
        ax.set_yticks(np.arange(lat_min, lat_max + 1e-9, geomap.resolution))
        ax.grid(color="0.6", linewidth=0.5)
        ax.set_xlabel("x (cells)")
        ax.set_ylabel("y (cells)")
    else:
        ax.set_xlabel("longitude (deg)")
        ax.set_ylabel("latitude (deg)")
        ax.ticklabel_format(useOffset=False, style="plain")
    ax.set_title(f"{geomap.name}  {geomap.width} x {geomap.height} px, {geomap.resolution:g} "
                 f"{'cell' if grid else 'deg'}/px, water {100 * geomap.water_fraction:.1f} %",
                 fontsize=10)
    labels = ("free", "wall") if grid else ("water", "land")
    ax.legend(handles=[Patch(color=WATER_COLOUR, label=labels[0]),
                       Patch(color=LAND_COLOUR, label=labels[1])],
              loc="upper right", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def list_maps(args: argparse.Namespace) -> int:
    import json

    from harness.registry import get_registry

    reg = get_registry()
    rows = []
    for name in reg.names("map"):
        info = reg.info("map", name)
        box = getattr(info.obj, "default_bbox", None)
        rows.append({"name": name, "kind": info.capabilities.get("env_kind", ""),
                     "bbox": list(box) if box is not None else None,
                     "distribution": f"{info.distribution} {info.version}".strip(),
                     "description": info.description})
    if args.json:
        for row in rows:
            print(json.dumps(row))
        return 0
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        box = ",".join(f"{v:g}" for v in r["bbox"]) if r["bbox"] else "-"
        print(f"{r['name']:<{width}}  {r['kind']:<4}  {box:<28}  {r['description']}")
    return 0


def show(args: argparse.Namespace) -> int:
    from harness.registry import get_registry

    check_dpi(args.dpi)
    geomap = _load(args)
    grid = get_registry().info("map", args.name).capabilities.get("env_kind") == "grid"
    out = Path(args.out)
    _write(out, render(geomap, grid=grid, dpi=args.dpi))
    print(f"wrote {out}: {_summary(geomap)}", file=sys.stdout)
    return 0
