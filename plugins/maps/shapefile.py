"""Maps from land polygons in an ESRI shapefile or a GeoJSON file, in any CRS.

Shapefiles: the CRS comes from the ``.prj`` (WKT, read with pyproj); without one the
coordinates must already be lon/lat (else pass ``crs="EPSG:…"``). GeoJSON: lon/lat
(RFC 7946) unless the file carries an old-style ``"crs"`` member or ``crs`` is given.
Polygons are reprojected to lon/lat and rasterised with outer rings filled and holes
cut out (a hole covered by another polygon stays land).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, configure, hp
from harness.errors import MapError
from harness.maps import DEFAULT_MAX_PIXELS, GeoMap, MapSource, check_bbox, raster_shape

from . import _raster

RASTER_VERSION = 1
DEFAULT_RESOLUTION = 0.0002
_SHAPE_PARTS = (".shp", ".shx", ".dbf", ".prj", ".cpg")

#: one polygon: (exterior ring, [hole rings]); rings are (N, 2) arrays
Polygon = tuple[np.ndarray, list[np.ndarray]]


#: the largest GeoJSON file read (a world coastline at full resolution is ~150 MB)
MAX_GEOJSON_BYTES = 500_000_000


def _ring(points: Any) -> np.ndarray:
    """A ring's (N, 2) lon/lat array; :class:`ValueError` unless it is a list of positions."""
    arr = np.asarray(points, float)
    if arr.ndim != 2 or arr.shape[1] < 2 or not np.isfinite(arr[:, :2]).all():
        raise ValueError(f"a ring must be a list of [lon, lat] positions, got an array of shape "
                         f"{arr.shape}")
    return arr[:, :2]


def _polygons_from_geojson_geometry(geom: Any, out: list[Polygon]) -> None:
    """Append the polygons of a GeoJSON object (geometry, feature or collection) to ``out``.
    Iterative, so nesting depth costs no stack; a member that is not an object (``features:
    [[1, 2]]``) is a :class:`TypeError` naming it."""
    stack = [geom]
    while stack:
        geom = stack.pop()
        if not geom:
            continue
        if not isinstance(geom, dict):
            raise TypeError(f"a geometry or feature must be a JSON object, got {str(geom)[:40]}")
        kind = geom.get("type")
        if kind == "Polygon":
            rings = geom.get("coordinates") or []
            if not isinstance(rings, list):
                raise TypeError(f"Polygon coordinates must be a list of rings, got {str(rings)[:40]}")
            if rings:
                out.append((_ring(rings[0]), [_ring(r) for r in rings[1:]]))
        elif kind == "MultiPolygon":
            polys = geom.get("coordinates") or []
            if not isinstance(polys, list):
                raise TypeError(f"MultiPolygon coordinates must be a list, got {str(polys)[:40]}")
            stack.extend({"type": "Polygon", "coordinates": p} for p in reversed(polys))
        elif kind in ("GeometryCollection", "FeatureCollection"):
            items = geom.get("geometries" if kind == "GeometryCollection" else "features") or []
            if not isinstance(items, list):
                raise TypeError(f"{kind} members must be a list, got {str(items)[:40]}")
            stack.extend(reversed(items))
        elif kind == "Feature":
            stack.append(geom.get("geometry"))


def read_geojson(path: Path) -> tuple[list[Polygon], str | None]:
    """Polygons and the CRS named in the file (``None``: lon/lat)."""
    from harness.errors import HarnessError
    from harness.files import read_json

    try:
        doc = read_json(path, MAX_GEOJSON_BYTES, "GeoJSON file")
    except HarnessError as exc:
        raise MapError(f"cannot read GeoJSON {path}: {exc}") from None
    if not isinstance(doc, dict):
        raise MapError(f"GeoJSON {path} is not a JSON object")
    crs = None
    crs_member = doc.get("crs")
    if isinstance(crs_member, dict):
        props = crs_member.get("properties")
        crs = props.get("name") if isinstance(props, dict) else None
    polys: list[Polygon] = []
    try:
        _polygons_from_geojson_geometry(doc, polys)
    except (TypeError, ValueError, IndexError) as exc:
        raise MapError(f"GeoJSON {path} has malformed polygon coordinates ({exc})") from None
    return polys, crs


def read_shapefile(path: Path) -> tuple[list[Polygon], str | None]:
    """Polygons and the ``.prj`` WKT (``None`` when there is no ``.prj``)."""
    import shapefile as pyshp

    try:
        with path.open("rb") as fh:
            magic = fh.read(4)
    except OSError as exc:
        raise MapError(f"cannot read shapefile {path}: {exc.strerror or exc}") from None
    if magic != b"\x00\x00\x27\x0a":  # file code 9994, big-endian
        raise MapError(f"cannot read shapefile {path}: not an ESRI shapefile (bad header)")
    try:
        with pyshp.Reader(str(path)) as reader:
            if reader.shapeType not in (pyshp.POLYGON, pyshp.POLYGONZ, pyshp.POLYGONM):
                raise MapError(f"shapefile {path} holds {reader.shapeTypeName} shapes, not polygons")
            polys: list[Polygon] = []
            for shape in reader.iterShapes():
                if shape.shapeType == pyshp.NULL or not shape.points:
                    continue
                # pyshp sorts rings into exteriors (clockwise) and their holes
                _polygons_from_geojson_geometry(shape.__geo_interface__, polys)
    except MapError:
        raise
    except Exception as exc:  # pyshp raises several types for broken files
        raise MapError(f"cannot read shapefile {path}: {type(exc).__name__}: {exc}") from None
    prj = path.with_suffix(".prj")
    wkt = None
    if prj.is_file():
        try:
            wkt = prj.read_text(encoding="utf-8", errors="replace").strip() or None
        except OSError as exc:
            raise MapError(f"cannot read {prj}: {exc}") from None
    return polys, wkt


def to_lonlat(polys: list[Polygon], crs: str | None, path: Path) -> list[Polygon]:
    """Reproject polygons from ``crs`` (``None``: already lon/lat) to lon/lat."""
    if crs is None:
        return polys
    from pyproj import CRS, Transformer
    from pyproj.exceptions import CRSError

    try:
        src = CRS.from_user_input(crs)
    except CRSError as exc:
        raise MapError(f"{path}: cannot understand the CRS {crs[:80]!r} ({exc})") from None
    if src.is_geographic and src.equals(CRS.from_epsg(4326), ignore_axis_order=True):
        return polys
    transformer = Transformer.from_crs(src, "EPSG:4326", always_xy=True)
    rings = [r for ext, holes in polys for r in (ext, *holes)]
    if not rings:
        return polys
    pts = np.concatenate(rings)
    lon, lat = transformer.transform(pts[:, 0], pts[:, 1])
    ll = np.column_stack((lon, lat))
    if not np.isfinite(ll).all():
        raise MapError(f"{path}: some coordinates cannot be projected from {src.name} to lon/lat")
    out: list[Polygon] = []
    i = 0
    for ext, holes in polys:
        parts = []
        for r in (ext, *holes):
            parts.append(ll[i:i + len(r)])
            i += len(r)
        out.append((parts[0], parts[1:]))
    return out


def load_polygons(path: Path, crs: str | None = None) -> list[Polygon]:
    """Lon/lat land polygons of a shapefile (``.shp``) or GeoJSON (``.geojson``/``.json``)."""
    if not path.is_file():
        raise MapError(f"map file {path} not found; pass --param path=FILE.shp (or .geojson)")
    suffix = path.suffix.lower()
    if suffix in (".geojson", ".json"):
        polys, file_crs = read_geojson(path)
    elif suffix == ".shp":
        polys, file_crs = read_shapefile(path)
    else:
        raise MapError(f"map file {path} is neither a shapefile (.shp) nor GeoJSON (.geojson, .json)")
    if not polys:
        raise MapError(f"{path} contains no polygons")
    polys = to_lonlat(polys, crs or file_crs, path)
    if crs is None and file_crs is None:
        lo = np.min([p[0].min(axis=0) for p in polys], axis=0)
        hi = np.max([p[0].max(axis=0) for p in polys], axis=0)
        if lo[0] < -180 or hi[0] > 180 or lo[1] < -90 or hi[1] > 90:
            raise MapError(f"{path} names no CRS and its coordinates are not lon/lat; "
                           "add a .prj file or pass --param crs=EPSG:<code>")
    return polys


def rasterize_polygons(polys: list[Polygon], bbox: tuple[float, float, float, float],
                       resolution: float, max_pixels: int = DEFAULT_MAX_PIXELS,
                       name: str = "") -> GeoMap:
    """Land raster of lon/lat polygons over ``bbox`` (outer rings filled, holes cleared)."""
    shape = raster_shape(bbox, resolution, max_pixels)
    rings = []
    for ext, holes in polys:
        rings.append((_raster.lonlat_to_xy(ext, bbox, resolution), 1))
        rings.extend((_raster.lonlat_to_xy(h, bbox, resolution), -1) for h in holes)
    return GeoMap(_raster.fill(rings, shape), bbox, float(resolution), name)


def polygons_bbox(polys: list[Polygon]) -> tuple[float, float, float, float]:
    lo = np.min([p[0].min(axis=0) for p in polys], axis=0)
    hi = np.max([p[0].max(axis=0) for p in polys], axis=0)
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


@dataclass
class ShapefileConfig(PluginConfig):
    """``shapefile``'s parameters: the file, its CRS and the raster."""

    path: str | None = hp(None, "the ESRI shapefile (.shp) or GeoJSON file of land polygons "
                                "(required)")
    bbox: Any = hp(None, "lon_min,lon_max,lat_min,lat_max to rasterise (default: the "
                         "polygons' extent)")
    resolution: float = hp(DEFAULT_RESOLUTION, "degrees per pixel (> 0)")
    crs: str | None = hp(None, "the file's CRS when it names none (e.g. EPSG:32620)")
    max_pixels: int = hp(DEFAULT_MAX_PIXELS, "largest raster, in pixels")

    def __post_init__(self) -> None:
        if not self.path:
            raise MapError("map 'shapefile' needs a file: --param path=FILE.shp (or .geojson)")
        self.bbox = None if self.bbox is None else check_bbox(self.bbox)
        self.crs = None if self.crs is None else str(self.crs)
        if self.bbox is not None:
            raster_shape(self.bbox, self.resolution, int(self.max_pixels))
        else:
            raster_shape((0.0, 1.0, 0.0, 1.0), self.resolution, 2**62)  # checks the number only


class ShapefileMap(MapSource):
    """Land polygons from an ESRI shapefile or GeoJSON file (any CRS), rasterised over a box."""

    name: ClassVar[str] = "shapefile"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}
    Config: ClassVar[type] = ShapefileConfig

    def __init__(self, *args: Any, **params: Any):
        c = self.config = configure(self, "map", args, params)
        self.path = Path(str(c.path)).expanduser()
        self.bbox = c.bbox
        self.crs = c.crs
        self.max_pixels = int(c.max_pixels)
        self.resolution = float(c.resolution)

    def build(self) -> GeoMap:
        polys = load_polygons(self.path, self.crs)
        bbox = self.bbox if self.bbox is not None else check_bbox(polygons_bbox(polys))
        return rasterize_polygons(polys, bbox, self.resolution, self.max_pixels, self.name)

    def cache_key(self) -> dict[str, Any]:
        if not self.path.is_file():
            raise MapError(f"map file {self.path} not found; pass --param path=FILE.shp (or .geojson)")
        files = {}
        for p in [self.path, *(self.path.with_suffix(s) for s in _SHAPE_PARTS)]:
            if p.is_file():
                st = p.stat()
                files[p.suffix] = [st.st_size, st.st_mtime_ns]
        return {"path": str(self.path.resolve()), "files": files, "crs": self.crs,
                "bbox": None if self.bbox is None else list(self.bbox),
                "resolution": self.resolution, "version": RASTER_VERSION}
