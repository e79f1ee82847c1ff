"""Map plugins: GeoMap conversions, GSHHG / shapefile / image / toy maps, the disk cache."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import shapefile as pyshp
from pyproj import CRS, Transformer

from harness import cache
from harness.errors import ConfigError, HarnessError, MapError
from harness.maps import GeoMap, load_map, raster_shape
from harness.registry import get_registry
from harness_plugins.maps import _raster, gshhs
from harness_plugins.maps.gshhs import HALIFAX_BBOX, MONTREAL_BBOX, GshhsData, rasterize_gshhs
from harness_plugins.maps.shapefile import load_polygons, rasterize_polygons
from harness_plugins.maps.toy import (
    ToyDiagonal,
    ToyHorizontal,
    ToyVertical,
    free_cells_connected,
)

COARSE = 0.001  # deg/px: fast builds for generic checks
BOX = (-63.60, -63.50, 44.60, 44.70)  # inside Halifax harbour: land and water


# -- helpers that write small map files ------------------------------------------------
def square(lon0: float, lon1: float, lat0: float, lat1: float, clockwise: bool = False) -> list:
    ring = [[lon0, lat0], [lon1, lat0], [lon1, lat1], [lon0, lat1], [lon0, lat0]]
    return ring[::-1] if clockwise else ring


def write_geojson(path: Path, polygons: list[list], crs: str | None = None) -> Path:
    doc: dict = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": rings}}
        for rings in polygons]}
    if crs:
        doc["crs"] = {"type": "name", "properties": {"name": crs}}
    path.write_text(json.dumps(doc))
    return path


def write_shapefile(path: Path, polygons: list[list], epsg: int | None = 26920) -> Path:
    """Polygons (lists of rings, the first one exterior) given in lon/lat, stored projected
    to ``epsg`` (None: lon/lat, no .prj)."""
    tr = Transformer.from_crs("EPSG:4326", f"EPSG:{epsg}", always_xy=True) if epsg else None
    with pyshp.Writer(str(path), shapeType=pyshp.POLYGON) as w:
        w.field("id", "N")
        for i, rings in enumerate(polygons):
            out = []
            for j, ring in enumerate(rings):
                pts = np.asarray(ring, float)
                # ESRI: exterior rings clockwise, holes counter-clockwise
                if (_raster.signed_area(pts) > 0) == (j == 0):
                    pts = pts[::-1]
                if tr is not None:
                    pts = np.column_stack(tr.transform(pts[:, 0], pts[:, 1]))
                out.append(pts.tolist())
            w.poly(out)
            w.record(i)
    if epsg:
        path.with_suffix(".prj").write_text(CRS.from_epsg(epsg).to_wkt("WKT1_ESRI"))
    return path


def map_params(name: str, tmp_path: Path) -> dict:
    """Parameters that make each built-in map quick to build; third-party maps get none."""
    if name in ("halifax", "montreal"):
        return {"resolution": COARSE}
    if name == "gshhs":
        return {"bbox": ",".join(map(str, BOX)), "resolution": COARSE}
    if name == "shapefile":
        # land in the north half, sea in the south half
        path = write_geojson(tmp_path / "land.geojson", [[square(0.0, 1.0, 0.5, 1.0)]])
        return {"path": str(path), "bbox": [0.0, 1.0, 0.0, 1.0], "resolution": 0.01}
    if name == "image":
        mask = np.zeros((20, 40), dtype=bool)
        mask[:10] = True
        np.save(tmp_path / "mask.npy", mask)
        return {"path": str(tmp_path / "mask.npy"), "bbox": "10,12,50,51"}
    return {}


MAP_NAMES = get_registry().names("map")
#: maps with a raster of their own (a composite such as ``mix`` is checked part by part)
RASTER_MAPS = [n for n in MAP_NAMES if not get_registry().info("map", n).capabilities.get("composite")]


# -- generic checks over every registered map ------------------------------------------
@pytest.mark.parametrize("name", RASTER_MAPS)
def test_every_map_builds_a_valid_raster(name: str, tmp_path: Path) -> None:
    m = load_map(name, **map_params(name, tmp_path))
    assert isinstance(m, GeoMap)
    assert m.land.dtype == bool and m.land.ndim == 2
    lon_min, lon_max, lat_min, lat_max = m.bbox
    assert lon_min < lon_max and lat_min < lat_max
    assert m.shape == raster_shape(m.bbox, m.resolution)
    caps = get_registry().info("map", name).capabilities
    if caps.get("land", True):
        assert 0.0 < m.water_fraction < 1.0, "a map needs water and something to avoid"
    else:  # a map that declares it has no land (open-water: encounter scenarios)
        assert m.water_fraction == 1.0
    env_kind = caps["env_kind"]
    if env_kind == "nav":
        assert -180 <= lon_min and lon_max <= 180 and -90 <= lat_min and lat_max <= 90
    # pixel <-> lon/lat conversions agree with the raster, both ways
    rows, cols = np.nonzero(np.ones(m.shape, bool))
    lon, lat = m.index_to_lonlat(rows, cols)
    r2, c2 = m.lonlat_to_index(lon, lat)
    assert (r2 == rows).all() and (c2 == cols).all()
    assert (m.is_land(lon, lat) == m.land[rows, cols]).all()


@pytest.mark.parametrize("name", [n for n in MAP_NAMES if n in ("shapefile", "image")])
def test_file_maps_put_row_0_north(name: str, tmp_path: Path) -> None:
    m = load_map(name, **map_params(name, tmp_path))
    h = m.height
    assert m.land[: h // 2 - 1].all() and not m.land[h // 2 + 1:].any()


# -- GeoMap ---------------------------------------------------------------------------
def test_geomap_conversions_are_vectorised_and_inverse() -> None:
    m = GeoMap(np.zeros((3, 4), bool), (10.0, 14.0, 20.0, 23.0), 1.0, "t")
    row, col = m.lonlat_to_pixel([10.0, 14.0, 12.5], [23.0, 20.0, 21.5])
    assert np.allclose(row, [0, 3, 1.5]) and np.allclose(col, [0, 4, 2.5])
    lon, lat = m.pixel_to_lonlat(row, col)
    assert np.allclose(lon, [10, 14, 12.5]) and np.allclose(lat, [23, 20, 21.5])
    assert np.allclose(m.index_to_lonlat(0, 0), (10.5, 22.5))
    assert m.is_land(9.0, 21.0), "outside the map counts as land"


# -- GSHHG ------------------------------------------------------------------------------
def test_halifax_and_montreal_default_rasters() -> None:
    h = load_map("halifax")
    assert h.shape == (750, 1000) and h.resolution == 0.0002 and h.bbox == HALIFAX_BBOX
    m = load_map("montreal")
    assert m.shape == (1000, 2000) and m.bbox == MONTREAL_BBOX
    # orientation: the harbour mouth is in the south-east, the north-west corner is land
    assert not h.land[-1, -1] and h.land[0, 0]
    assert not h.is_land(-63.64, 44.69), "Bedford Basin is water"
    assert h.is_land(-63.55, 44.68), "Dartmouth is land"
    assert 0.80 < h.land.mean() < 0.86


def test_montreal_st_lawrence_is_water() -> None:
    m = load_map("montreal", resolution=0.0005)
    assert m.water_fraction >= 0.25
    assert not m.is_land(-73.80, 45.38), "the St. Lawrence (a GSHHG level-2 polygon) is water"
    assert m.is_land(-73.93, 45.39), "Ile Perrot (level 3, island in the river) is land"


def test_gshhs_paints_the_level_hierarchy(monkeypatch: pytest.MonkeyPatch) -> None:
    def sq(a: float, b: float) -> np.ndarray:
        return np.array(square(a, b, a, b), float)

    class Fake:
        def polygons(self, bbox):  # levels 1..4 nested, listed out of order
            return [(3, sq(3, 7)), (1, sq(1, 9)), (4, sq(4, 6)), (2, sq(2, 8))]

    monkeypatch.setattr(gshhs, "gshhs_data", lambda: Fake())
    m = rasterize_gshhs((0.0, 10.0, 0.0, 10.0), 0.5)
    lon = np.array([0.5, 1.5, 2.5, 3.5, 5.0])
    got = m.is_land(lon, lon)
    assert got.tolist() == [False, True, False, True, False]


def test_gshhs_polygon_larger_than_box_fills_it(monkeypatch: pytest.MonkeyPatch) -> None:
    class Fake:
        def polygons(self, bbox):
            return [(1, np.array(square(-170, 170, -80, 80), float))]

    monkeypatch.setattr(gshhs, "gshhs_data", lambda: Fake())
    assert rasterize_gshhs((0.0, 1.0, 0.0, 1.0), 0.01).land.all()


def _fake_gshhs_folder(folder: Path, truncate: bool = False) -> Path:
    polys = [("1", np.array(square(0, 4, 0, 4), np.float32), "0-E"),
             ("2", np.array(square(1, 2, 1, 2), np.float32), "5")]
    meta, blob, off = [], b"", 0
    for level, pts, pid in polys:
        data = pts.astype("<f4").tobytes()
        meta.append(f"{level} 1.0 {len(pts)} {pts[:, 1].min():.5f} {pts[:, 1].max():.5f} "
                    f"{off} {len(data)} {pid}")
        blob += data
        off += len(data)
    (folder / "gshhsmeta_f.dat").write_text("\n".join(meta) + "\n")
    (folder / "gshhs_f.dat").write_bytes(blob[:-8] if truncate else blob)
    return folder


def test_gshhs_reader_parses_split_ids_and_filters_by_box(tmp_path: Path) -> None:
    data = GshhsData(_fake_gshhs_folder(tmp_path))
    assert [lv for lv, _ in data.polygons((0.5, 3.5, 0.5, 3.5))] == [1, 2]
    assert [lv for lv, _ in data.polygons((2.5, 3.5, 2.5, 3.5))] == [1]
    assert data.polygons((10, 11, 10, 11)) == []
    assert np.allclose(data.polygons((0.5, 3.5, 0.5, 3.5))[1][1][0], [1, 1])


def test_gshhs_reader_rejects_truncated_data(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="truncated"):
        GshhsData(_fake_gshhs_folder(tmp_path, truncate=True))


def test_real_data_uses_minus_180_180_longitudes() -> None:
    data = gshhs.gshhs_data()
    pts = data.polygon(0)
    assert pts[:, 0].min() >= -180 and pts[:, 0].max() <= 180
    assert "gshhs_f.dat" in data.stamp()


@pytest.mark.parametrize("params, match", [
    ({"bbox": "-63.5,-63.6,44.6,44.7"}, "inverted"),
    ({"bbox": "-190,-63.6,44.6,44.7"}, "out of range"),
    ({"bbox": "1,2,3"}, "four"),
    ({"bbox": BOX, "resolution": 0}, "positive"),
    ({"bbox": BOX, "resolution": -0.001}, "positive"),
    ({"bbox": BOX, "resolution": 1e-6}, "exceeds the limit"),
    ({}, "needs a bounding box"),
])
def test_gshhs_rejects_bad_parameters(params: dict, match: str) -> None:
    with pytest.raises(HarnessError, match=match):
        load_map("gshhs", **params)


def test_box_without_water_is_rejected() -> None:
    with pytest.raises(MapError, match="no water"):
        load_map("gshhs", bbox="-63.3,-63.2,45.0,45.1", resolution=COARSE)


def test_unknown_parameter_is_rejected() -> None:
    with pytest.raises(ConfigError, match="no parameter 'colour'"):
        load_map("halifax", colour="red")


@pytest.mark.reference
def test_halifax_agrees_with_authors_shapefile(reference_data: Path) -> None:
    ours = load_map("halifax", resolution=0.0005)
    theirs = load_map("shapefile", path=str(reference_data / "halifax" / "HalifaxBuffer50m2.shp"),
                      bbox=list(HALIFAX_BBOX), resolution=0.0005)
    assert ours.shape == theirs.shape == (300, 400)
    agree = float((ours.land == theirs.land).mean())
    assert agree >= 0.95, f"only {agree:.1%} of pixels agree"
    assert abs(ours.land.mean() - theirs.land.mean()) < 0.02


# -- the disk cache ---------------------------------------------------------------------
def _cache_files(name: str) -> list[Path]:
    return sorted(cache.cache_dir("maps").glob(f"{name}-*.npz"))


@pytest.mark.parametrize("damage", ["truncate", "flip", "garbage", "empty"])
def test_corrupt_cache_file_is_rebuilt(damage: str, monkeypatch: pytest.MonkeyPatch) -> None:
    bbox = "-63.58,-63.52,44.62,44.66"
    first = load_map("gshhs", bbox=bbox, resolution=0.0004)
    files = [f for f in _cache_files("gshhs")
             if cache.load_arrays(f)[1].get("resolution") == 0.0004]
    assert len(files) == 1
    path = files[0]
    raw = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(raw[: len(raw) // 2])
    elif damage == "flip":  # change one byte of the land raster: zip CRC or our checksum fails
        arrays, meta = cache.load_arrays(path)
        land = arrays["land"].copy()
        land[0, 0] = ~land[0, 0]
        import io

        buf = io.BytesIO()
        header = np.load(path)["__header__"]
        np.savez(buf, __header__=header, land=land, bbox=arrays["bbox"],
                 resolution=arrays["resolution"])
        path.write_bytes(buf.getvalue())
    elif damage == "garbage":
        path.write_bytes(b"not a zip file at all" * 10)
    else:
        path.write_bytes(b"")
    calls = []
    real_build = gshhs.Gshhs.build
    monkeypatch.setattr(gshhs.Gshhs, "build", lambda self: calls.append(1) or real_build(self))
    again = load_map("gshhs", bbox=bbox, resolution=0.0004)
    assert calls == [1], "a damaged cache file must be rebuilt, not trusted"
    assert np.array_equal(again.land, first.land)
    cache.load_arrays(path)  # the rewritten file is valid again
    load_map("gshhs", bbox=bbox, resolution=0.0004)
    assert calls == [1], "a valid cache file is used"


def test_cache_key_names_the_data_version() -> None:
    key = get_registry().create("map", "halifax", resolution=0.0005).cache_key()
    assert key["resolution"] == 0.0005 and key["bbox"] == list(HALIFAX_BBOX)
    assert key["data"]["gshhs_f.dat"][0] > 1_000_000 and "version" in key


# -- rasteriser -------------------------------------------------------------------------
def test_rasteriser_samples_pixel_centres_and_handles_holes() -> None:
    def sq(a: float, b: float, cw: bool = False) -> np.ndarray:
        return np.array(square(a, b, a, b, cw), float)

    assert _raster.fill([(sq(0, 10), 1)], (20, 20)).sum() == 100
    assert _raster.fill([(sq(0, 10, cw=True), 1)], (20, 20)).sum() == 100
    assert _raster.fill([(sq(0.6, 9.4), 1)], (20, 20)).sum() == 64
    for cw in (False, True):  # a hole, stored either way round
        assert _raster.fill([(sq(0, 15), 1), (sq(3, 8, cw), -1)], (20, 20)).sum() == 225 - 25
    assert _raster.fill([(sq(0, 10), 1), (sq(5, 15), 1)], (20, 20)).sum() == 175  # union


# -- shapefile / GeoJSON ----------------------------------------------------------------
HOLEY = [[square(-63.60, -63.50, 44.60, 44.70), square(-63.58, -63.52, 44.62, 44.68)],
         [square(-63.56, -63.54, 44.64, 44.66)]]  # an island inside the hole


def _expected_holey(m: GeoMap) -> None:
    assert m.is_land(-63.59, 44.61) and not m.is_land(-63.57, 44.63)
    assert m.is_land(-63.55, 44.65), "the island in the hole is land"
    assert not m.is_land(-63.45, 44.65), "outside every polygon is water"
    # areas: 0.1^2 - 0.06^2 + 0.02^2 of the 0.2 x 0.12 degree box
    assert m.land.mean() == pytest.approx((0.01 - 0.0036 + 0.0004) / 0.024, abs=0.005)


def test_shapefile_in_utm_with_hole_is_reprojected(tmp_path: Path) -> None:
    path = write_shapefile(tmp_path / "land.shp", HOLEY, epsg=26920)
    m = load_map("shapefile", path=str(path), bbox="-63.62,-63.42,44.59,44.71", resolution=0.0005)
    _expected_holey(m)


def test_geojson_with_hole(tmp_path: Path) -> None:
    path = write_geojson(tmp_path / "land.geojson", HOLEY)
    m = load_map("shapefile", path=str(path), bbox=[-63.62, -63.42, 44.59, 44.71], resolution=0.0005)
    _expected_holey(m)


def test_geojson_with_projected_crs_member(tmp_path: Path) -> None:
    tr = Transformer.from_crs("EPSG:4326", "EPSG:26920", always_xy=True)
    rings = [[list(tr.transform(x, y)) for x, y in ring] for ring in HOLEY[0]]
    path = write_geojson(tmp_path / "utm.geojson", [rings, [[list(tr.transform(x, y))
                                                           for x, y in HOLEY[1][0]]]],
                         crs="urn:ogc:def:crs:EPSG::26920")
    m = load_map("shapefile", path=str(path), bbox=[-63.62, -63.42, 44.59, 44.71], resolution=0.0005)
    _expected_holey(m)


def test_shapefile_without_bbox_uses_the_file_extent(tmp_path: Path) -> None:
    path = write_geojson(tmp_path / "l.geojson", [[square(1.0, 2.0, 1.0, 1.5)], [square(2.5, 3.0, 1.5, 2.0)]])
    m = load_map("shapefile", path=str(path), resolution=0.01)
    assert m.bbox == pytest.approx((1.0, 3.0, 1.0, 2.0)) and m.shape == (100, 200)


def test_overlapping_polygons_are_unioned(tmp_path: Path) -> None:
    polys = load_polygons(write_geojson(tmp_path / "o.geojson",
                                        [[square(0, 2, 0, 2)], [square(1, 3, 0, 2, clockwise=True)]]))
    m = rasterize_polygons(polys, (0.0, 4.0, 0.0, 2.0), 0.05)
    assert m.land[:, :60].all() and not m.land[:, 60:].any()


@pytest.mark.parametrize("case", ["missing", "garbage", "points", "noprj-projected", "suffix",
                                  "bad-json", "no-polygons"])
def test_shapefile_bad_files(case: str, tmp_path: Path) -> None:
    path = tmp_path / "x.shp"
    if case == "garbage":
        path.write_bytes(b"\x00" * 50)
        path.with_suffix(".shx").write_bytes(b"\x00" * 50)
    elif case == "points":
        with pyshp.Writer(str(path), shapeType=pyshp.POINT) as w:
            w.field("id", "N")
            w.point(1.0, 2.0)
            w.record(1)
    elif case == "noprj-projected":
        write_shapefile(path, HOLEY, epsg=26920)
        path.with_suffix(".prj").unlink()
    elif case == "suffix":
        path = tmp_path / "x.txt"
        path.write_text("hello")
    elif case == "bad-json":
        path = tmp_path / "x.geojson"
        path.write_text("{not json")
    elif case == "no-polygons":
        path = tmp_path / "x.geojson"
        path.write_text(json.dumps({"type": "Point", "coordinates": [1, 2]}))
    with pytest.raises(MapError):
        load_map("shapefile", path=str(path), bbox="0,1,0,1", resolution=0.01)


# -- image ------------------------------------------------------------------------------
def test_png_land_is_light_or_dark(tmp_path: Path) -> None:
    img = np.zeros((50, 100), np.uint8)
    img[:, :30] = 255  # west 30 %: white
    cv2.imwrite(str(tmp_path / "m.png"), img)
    light = load_map("image", path=str(tmp_path / "m.png"), bbox="0,2,0,1")
    assert light.resolution == pytest.approx(0.02) and light.land[:, :30].all()
    assert light.land.mean() == pytest.approx(0.3)
    dark = load_map("image", path=str(tmp_path / "m.png"), bbox="0,2,0,1", land_is="dark")
    assert np.array_equal(dark.land, ~light.land)


def test_colour_png_and_threshold(tmp_path: Path) -> None:
    img = np.zeros((10, 10, 3), np.uint8)
    img[:5] = (0, 200, 0)  # green (grey ~117) north half
    cv2.imwrite(str(tmp_path / "c.png"), img)
    m = load_map("image", path=str(tmp_path / "c.png"), bbox="0,1,0,1", threshold=0.3)
    assert m.land[:5].all() and not m.land[5:].any()
    m = load_map("image", path=str(tmp_path / "c.png"), bbox="0,1,0,1", threshold=0.6)
    assert not m.land.any()


def test_image_resampled_to_a_resolution(tmp_path: Path) -> None:
    mask = np.zeros((10, 20), bool)
    mask[:, :5] = True
    np.save(tmp_path / "m.npy", mask)
    m = load_map("image", path=str(tmp_path / "m.npy"), bbox="0,2,0,2", resolution=0.05)
    assert m.shape == (40, 40) and m.land[:, :10].all() and not m.land[:, 10:].any()


@pytest.mark.parametrize("case", ["missing", "garbage", "3d", "non-square", "strings"])
def test_image_bad_inputs(case: str, tmp_path: Path) -> None:
    path = tmp_path / "m.npy"
    if case == "garbage":
        path = tmp_path / "m.png"
        path.write_bytes(b"\x89PNG garbage")
    elif case == "3d":
        np.save(path, np.zeros((2, 3, 4)))
    elif case == "non-square":
        np.save(path, np.eye(10, dtype=bool))
    elif case == "strings":
        np.save(path, np.array([["a", "b"], ["c", "d"]]))
    bbox = "0,5,0,1" if case == "non-square" else "0,1,0,1"
    with pytest.raises(MapError):
        load_map("image", path=str(path), bbox=bbox)


def test_image_needs_bbox_and_valid_land_is(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="bounding box"):
        load_map("image", path="x.npy")
    with pytest.raises(MapError, match="land_is"):
        load_map("image", path="x.npy", bbox="0,1,0,1", land_is="green")


# -- toy grid maps ----------------------------------------------------------------------
@pytest.mark.parametrize("cls", [ToyHorizontal, ToyVertical, ToyDiagonal])
def test_toy_maps_are_10x10_grids_with_connected_free_cells(cls: type) -> None:
    m = load_map(cls.name)
    assert m.shape == (10, 10) and m.bbox == (0, 10, 0, 10) and m.resolution == 1.0
    assert get_registry().info("map", cls.name).capabilities["env_kind"] == "grid"
    rng = np.random.default_rng(123)
    layouts = [cls.generate(rng) for _ in range(200)]
    for walls in layouts:
        assert walls.shape == (10, 10) and walls.dtype == bool
        assert walls.any() and free_cells_connected(walls)
    assert len({w.tobytes() for w in layouts}) > 50, "generate draws varied layouts"
    assert np.array_equal(cls(seed=5).build().land, cls(seed=5).build().land)


def test_toy_vertical_is_horizontal_rotated() -> None:
    for seed in range(20):
        h = load_map("toy-horizontal", seed=seed).land
        assert np.array_equal(load_map("toy-vertical", seed=seed).land, np.rot90(h))
    rng_a, rng_b = np.random.default_rng(7), np.random.default_rng(7)
    assert np.array_equal(ToyVertical.generate(rng_a), np.rot90(ToyHorizontal.generate(rng_b)))


def test_toy_families_have_their_wall_direction() -> None:
    rng = np.random.default_rng(0)
    for _ in range(100):
        h = ToyHorizontal.generate(rng)
        assert not (h[1:] & h[:-1]).any(), "horizontal walls never touch vertically"
        assert (h[:, 1:] & h[:, :-1]).any()
        d = ToyDiagonal.generate(rng)
        diag = (d[1:, 1:] & d[:-1, :-1]) | (d[1:, :-1] & d[:-1, 1:])
        assert diag.any()


def test_connectivity_check_detects_enclosed_cells() -> None:
    walls = np.zeros((10, 10), bool)
    walls[0, 2] = walls[1, 1] = walls[2, 0] = True  # cuts off the corner (4-moves)
    assert not free_cells_connected(walls)
    walls[1, 1] = False
    assert free_cells_connected(walls)


def test_toy_rejects_bad_seed() -> None:
    with pytest.raises(ConfigError):
        load_map("toy-horizontal", seed="abc")
    with pytest.raises(ConfigError):
        load_map("toy-diagonal", seed=-1)
