"""The map, planner and simplifier conformance checks (:func:`check_map`,
:func:`check_planner`, :func:`check_simplifier`; see :mod:`harness.testing`)."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from harness.maps import GeoMap
from harness.testing.base import (
    SYNTHETIC_POINTS,
    Failer,
    check_metadata,
    instantiate,
    plugin_name,
    resolve_plugin,
    synthetic_map,
    synthetic_point,
)

# -- maps ---------------------------------------------------------------------------------

def check_map(map_plugin: Any, *, expect_land: Iterable[tuple[float, float]] = (),
              expect_water: Iterable[tuple[float, float]] = (), seed: int = 0,
              **params: Any) -> GeoMap:
    """Check a map class (or registry name, or instance) against
    :class:`harness.maps.MapSource`; returns the loaded map.

    ``expect_land`` / ``expect_water``: lon/lat points known to be land / water, to check
    orientation against the real world (row 0 must be north, column 0 west). A composite map
    (``capabilities["composite"]``, :meth:`~harness.maps.MapSource.components`) has every part
    checked and returns the first part's map.
    """
    obj = resolve_plugin("map", map_plugin)
    fail = Failer("map", plugin_name(obj))
    caps = check_metadata("map", obj, fail)
    source = instantiate("map", obj, params, fail)
    fail.check(callable(getattr(source, "load", None)), "protocol",
               "load() is missing; subclass harness.maps.MapSource")
    parts = source.components() if callable(getattr(source, "components", None)) else None
    if parts is not None:  # a composite (``mix``): no raster of its own; check every part
        fail.check(caps.get("composite") is True, "metadata",
                   "components() returned parts but capabilities lack composite=True")
        fail.check(len(parts) >= 1, "components", "components() returned no maps")
        maps = [check_map(name, seed=seed, **p) for name, p in parts]
        return maps[0]
    m = source.load()
    fail.check(isinstance(m, GeoMap), "load", f"load() returned {type(m).__name__}, not a GeoMap")
    land = m.land
    fail.check(land.dtype == bool and land.ndim == 2 and land.size > 0, "raster",
               f"land must be a non-empty 2-D bool array, got {land.dtype} {land.shape}")
    lon_min, lon_max, lat_min, lat_max = m.bbox
    res = m.resolution
    fail.check(all(math.isfinite(v) for v in (*m.bbox, res)) and res > 0, "bounding box",
               f"bbox {m.bbox} and resolution {res} must be finite, resolution > 0")
    fail.check(lon_min < lon_max and lat_min < lat_max, "bounding box",
               f"bbox {m.bbox} is inverted or empty (lon_min, lon_max, lat_min, lat_max)")
    if caps["env_kind"] == "nav":
        fail.check(-180 <= lon_min and lon_max <= 180 and -90 <= lat_min and lat_max <= 90,
                   "bounding box", f"bbox {m.bbox} is outside lon [-180, 180] / lat [-90, 90]")
    h, w = m.shape
    exp_h = max(1, round((lat_max - lat_min) / res))
    exp_w = max(1, round((lon_max - lon_min) / res))
    fail.check((h, w) == (exp_h, exp_w), "raster shape",
               f"raster is {h} x {w} (rows x cols) but bbox {m.bbox} at {res} deg/px gives "
               f"{exp_h} x {exp_w}")
    # orientation: the north-west corner is pixel (0, 0), the south-east corner (h, w)
    r, c = m.lonlat_to_pixel(lon_min, lat_max)
    fail.check(abs(float(r)) < 1e-6 and abs(float(c)) < 1e-6, "orientation",
               f"lonlat_to_pixel of the north-west corner ({lon_min}, {lat_max}) is "
               f"({float(r)}, {float(c)}), not (0, 0): row 0 must be north, column 0 west")
    r, c = m.lonlat_to_pixel(lon_max, lat_min)
    fail.check(abs(float(r) - h) <= 0.5 + 1e-6 and abs(float(c) - w) <= 0.5 + 1e-6,
               "orientation", f"lonlat_to_pixel of the south-east corner ({lon_max}, {lat_min}) "
               f"is ({float(r):.3f}, {float(c):.3f}), not about ({h}, {w})")
    fail.check(m.water.any(), "water", f"the map has no water in {m.bbox}")
    # conversions round-trip and agree with the raster
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, h, 64)
    cols = rng.integers(0, w, 64)
    lon, lat = m.index_to_lonlat(rows, cols)
    r2, c2 = m.lonlat_to_index(lon, lat)
    fail.check(np.array_equal(r2, rows) and np.array_equal(c2, cols), "conversions",
               "lonlat_to_index(index_to_lonlat(row, col)) does not give (row, col) back")
    pr, pc = rng.uniform(0, h, 64), rng.uniform(0, w, 64)
    lon2, lat2 = m.pixel_to_lonlat(pr, pc)
    pr2, pc2 = m.lonlat_to_pixel(lon2, lat2)
    fail.check(np.allclose(pr2, pr) and np.allclose(pc2, pc), "conversions",
               "lonlat_to_pixel(pixel_to_lonlat(row, col)) does not give (row, col) back")
    fail.check(np.array_equal(m.is_land(lon, lat), land[rows, cols]), "conversions",
               "is_land() at pixel centres disagrees with the land raster")
    outside = [(lon_min - res, lat_max - res / 2), (lon_max + res, lat_min + res / 2),
               (lon_min + res / 2, lat_max + res), (lon_max - res / 2, lat_min - res)]
    for p in outside:
        fail.check(bool(m.is_land(*p)) and not bool(m.contains(*p)), "conversions",
                   f"point {p} outside the box must count as land and not be contained")
    for kind_word, points, want in (("land", expect_land, True), ("water", expect_water, False)):
        for p in points:
            lo, la = float(p[0]), float(p[1])
            fail.check(bool(m.contains(lo, la)), "expected points",
                       f"expected {kind_word} point {p} is outside the map {m.bbox}")
            fail.check(bool(m.is_land(lo, la)) == want, "orientation",
                       f"({lo}, {la}) should be {kind_word} but the map says "
                       f"{'land' if not want else 'water'} (raster flipped or shifted?)")
    key = source.cache_key() if callable(getattr(source, "cache_key", None)) else None
    if key is not None:
        fail.check(isinstance(key, Mapping), "cache key", f"cache_key() returned {key!r}, not a dict")
        try:
            json.dumps(key, sort_keys=True)
        except (TypeError, ValueError) as exc:
            raise fail("cache key", f"cache_key() is not JSON-serialisable: {exc}") from exc
    again = (instantiate("map", obj, params, fail) if isinstance(obj, type) else source).load()
    fail.check(isinstance(again, GeoMap) and np.array_equal(again.land, land)
               and again.bbox == m.bbox and again.resolution == m.resolution, "determinism",
               "a second load() (from the cache where there is one) gives a different map")
    return m


# -- planners -----------------------------------------------------------------------------

def _first_bad_segment(geomap: GeoMap, path: np.ndarray) -> int | None:
    from harness.planning import segments_in_water

    if len(path) == 1:
        return None if not bool(geomap.is_land(*path[0])) else 0
    ok = segments_in_water(geomap, path[:-1], path[1:])
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else None


def _check_path(fail: Failer, prop_prefix: str, geomap: GeoMap, result: Any,
                start: tuple[float, float], goal: tuple[float, float], tol: float) -> np.ndarray:
    path = np.asarray(result.path, dtype=float)
    fail.check(path.ndim == 2 and path.shape[1] == 2 and len(path) >= 2, "path",
               f"{prop_prefix}: path must be an (N >= 2, 2) lon/lat array, got shape {path.shape}")
    fail.check(np.isfinite(path).all(), "path", f"{prop_prefix}: path has non-finite points")
    d0 = math.hypot(path[0, 0] - start[0], path[0, 1] - start[1])
    d1 = math.hypot(path[-1, 0] - goal[0], path[-1, 1] - goal[1])
    fail.check(d0 <= tol, "starts at start",
               f"{prop_prefix}: path starts at {tuple(path[0])}, {d0:.2e} deg from the start "
               f"{start} (tolerance {tol:.1e})")
    fail.check(d1 <= tol, "ends at goal",
               f"{prop_prefix}: path ends at {tuple(path[-1])}, {d1:.2e} deg from the goal "
               f"{goal} (tolerance {tol:.1e})")
    bad = _first_bad_segment(geomap, path)
    fail.check(bad is None, "stays in water",
               f"{prop_prefix}: segment {bad} {tuple(path[bad]) if bad is not None else ''} -> "
               f"{tuple(path[bad + 1]) if bad is not None and bad + 1 < len(path) else ''} "
               "crosses land (harness.planning.segments_in_water)")
    length = float(getattr(result, "length_deg", float("nan")))
    if math.isfinite(length):
        poly = float(np.hypot(*np.diff(path, axis=0).T).sum())
        fail.check(abs(length - poly) <= 1e-6 * max(1.0, poly) + 1e-9, "length",
                   f"{prop_prefix}: length_deg {length} is not the path's length {poly}")
    return path


def check_planner(planner: Any, geomap: GeoMap | None = None, *,
                  queries: Sequence[tuple[tuple[float, float], tuple[float, float]]] = (),
                  n_random: int = 12, seed: int = 0, tolerance: float | None = None,
                  **params: Any) -> None:
    """Check a path planner class (or registry name, or instance) against
    :class:`harness.planning.PathPlanner`.

    By default it plans on :func:`synthetic_map` (designed reachable and unreachable
    queries plus ``n_random`` random water pairs). With ``geomap`` it plans the given
    ``queries`` (which must be reachable) and random pairs on that map, plus the
    land / outside-the-map / non-finite queries. ``tolerance`` (degrees, default one pixel)
    is how far the path's ends may be from start and goal.
    """
    from harness.planning import PlanResult

    obj = resolve_plugin("planner", planner)
    fail = Failer("planner", plugin_name(obj))
    check_metadata("planner", obj, fail)
    inst = instantiate("planner", obj, params, fail)
    synthetic = geomap is None
    m = synthetic_map() if synthetic else geomap
    tol = m.resolution if tolerance is None else float(tolerance)
    prepared = inst.prepare(m)
    if prepared is None:
        prepared = inst
    fail.check(callable(getattr(prepared, "plan", None)), "prepare",
               f"prepare() returned {type(prepared).__name__} without plan()")

    def plan(start: Any, goal: Any, what: str) -> Any:
        try:
            res = prepared.plan(start, goal)
        except Exception as exc:
            raise fail("no exceptions", f"plan({start}, {goal}) [{what}] raised "
                       f"{type(exc).__name__}: {exc}; return PlanResult.unreachable(reason) "
                       "for points it cannot plan") from exc
        fail.check(isinstance(res, PlanResult), "returns PlanResult",
                   f"plan() [{what}] returned {type(res).__name__}, not a PlanResult")
        return res

    must_reach = list(queries)
    unreachable: list[tuple[str, Any, Any]] = []
    if synthetic:
        p = {k: synthetic_point(m, k) for k in SYNTHETIC_POINTS}
        must_reach += [(p["west"], p["east"]), (p["island_west"], p["island_east"]),
                       (p["east"], p["south_east"]), (p["south_west"], p["west"])]
        unreachable += [("start in an enclosed lake", p["lake"], p["east"]),
                        ("goal in an enclosed lake", p["west"], p["lake"])]
    water = np.flatnonzero(~m.land.ravel())
    fail.check(water.size, "map", "the test map has no water")
    w0 = m.index_to_lonlat(*np.divmod(int(water[water.size // 2]), m.width))
    w0 = (float(w0[0]), float(w0[1]))
    land_px = np.flatnonzero(m.land.ravel())
    if land_px.size:
        l0 = m.index_to_lonlat(*np.divmod(int(land_px[land_px.size // 2]), m.width))
        unreachable.append(("start on land", (float(l0[0]), float(l0[1])), w0))
        unreachable.append(("goal on land", w0, (float(l0[0]), float(l0[1]))))
    lon_min, lon_max, lat_min, lat_max = m.bbox
    span = max(lon_max - lon_min, lat_max - lat_min)
    unreachable.append(("start outside the map", (lon_max + span, lat_min - span), w0))
    unreachable.append(("goal outside the map", w0, (lon_min - span, lat_max + span)))
    unreachable.append(("non-finite start", (float("nan"), float("nan")), w0))

    for i, (s, g) in enumerate(must_reach):
        s, g = (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        res = plan(s, g, f"query {i}")
        fail.check(res.reachable, "reachable",
                   f"query {i} {s} -> {g} through open water is unreachable: {res.reason!r}")
        path = _check_path(fail, f"query {i} {s} -> {g}", m, res, s, g, tol)
        again = np.asarray(plan(s, g, f"query {i} again").path, dtype=float)
        fail.check(again.shape == path.shape and np.allclose(again, path), "deterministic",
                   f"query {i} {s} -> {g} planned twice gives different paths")
    for what, s, g in unreachable:
        res = plan(s, g, what)
        fail.check(not res.reachable, "unreachable handled",
                   f"[{what}] plan({s}, {g}) says reachable")
        fail.check(isinstance(res.reason, str) and res.reason.strip(), "unreachable handled",
                   f"[{what}] an unreachable PlanResult needs a non-empty reason")
        fail.check(len(np.asarray(res.path).reshape(-1, 2)) == 0, "unreachable handled",
                   f"[{what}] an unreachable PlanResult must have an empty path")
    rng = np.random.default_rng(seed)
    picks = water[rng.integers(0, water.size, size=(n_random, 2))]
    for i, (a, b) in enumerate(picks):
        s = tuple(float(v) for v in m.index_to_lonlat(*np.divmod(int(a), m.width)))
        g = tuple(float(v) for v in m.index_to_lonlat(*np.divmod(int(b), m.width)))
        res = plan(s, g, f"random pair {i}")
        if res.reachable:
            _check_path(fail, f"random pair {i} {s} -> {g}", m, res, s, g, tol)
        else:
            fail.check(isinstance(res.reason, str) and res.reason.strip(), "unreachable handled",
                       f"random pair {i}: an unreachable PlanResult needs a non-empty reason")


# -- simplifiers --------------------------------------------------------------------------

def _subsequence(path: np.ndarray, out: np.ndarray) -> bool:
    j = 0
    for q in out:
        while j < len(path) and not np.array_equal(path[j], q):
            j += 1
        if j == len(path):
            return False
        j += 1
    return True


def _resample(poly: Sequence[tuple[float, float]], step: float) -> np.ndarray:
    pts = [np.asarray(poly[0], dtype=float)]
    for a, b in zip(poly[:-1], poly[1:]):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(1, math.ceil(np.hypot(*(b - a)) / step))
        for t in np.arange(1, n + 1) / n:
            pts.append(a + t * (b - a))
    return np.array(pts)


def _test_paths(m: GeoMap, seed: int) -> list[tuple[str, np.ndarray, bool]]:
    """(label, path, path is in water on ``m``)."""
    rng = np.random.default_rng(seed)
    p = {k: np.array(synthetic_point(m, k)) for k in SYNTHETIC_POINTS}
    res = m.resolution
    around_wall = _resample([p["west"], p["south_west"], p["south_west"] + (30 * res, 0),
                             p["east"]], 0.7 * res)
    noisy = around_wall.copy()
    noisy[1:-1] += rng.normal(0, 0.4 * res, noisy[1:-1].shape)
    line = np.linspace(p["west"], p["west"] + (0, -40 * res), 25)
    zig = np.array([p["south_west"] + (i * 2 * res, (i % 2) * 3 * res) for i in range(30)])
    back = np.vstack([line, line[::-1][1:], line[1:8]])
    dup = np.repeat(zig[:8], 2, axis=0)
    paths = [("around the wall", around_wall, True), ("noisy around the wall", noisy, True),
             ("collinear points", line, True), ("zig-zag", zig, True),
             ("doubling back", back, True), ("repeated points", dup, True),
             ("2 points", line[[0, -1]], True), ("1 point", line[:1], True)]
    out = []
    for label, path, _ in paths:
        out.append((label, path, _first_bad_segment(m, path) is None))
    return out


def check_simplifier(simplifier: Any, geomap: GeoMap | None = None, *,
                     paths: Sequence[np.ndarray] = (), seed: int = 0, **params: Any) -> None:
    """Check a simplifier class (or registry name, or instance) against
    :class:`harness.planning.Simplifier` on built-in test paths over :func:`synthetic_map`
    (with ``geomap``: also on ``paths``, lon/lat arrays on that map)."""
    obj = resolve_plugin("simplifier", simplifier)
    fail = Failer("simplifier", plugin_name(obj))
    caps = check_metadata("simplifier", obj, fail)
    inst = instantiate("simplifier", obj, params, fail)
    fail.check(callable(getattr(inst, "simplify", None)), "protocol",
               "simplify(path, geomap=None) is missing; subclass harness.planning.Simplifier")
    needs_map = bool(caps.get("needs_map", False))
    cases = _test_paths(synthetic_map(), seed)
    cases = [(label, path, ok, synthetic_map()) for label, path, ok in cases]
    if geomap is not None:
        cases += [(f"given path {i}", np.asarray(pth, dtype=float), _first_bad_segment(
            geomap, np.asarray(pth, dtype=float)) is None, geomap) for i, pth in enumerate(paths)]
    for label, path, in_water, m in cases:
        original = path.copy()
        try:
            out = inst.simplify(path, m)
        except Exception as exc:
            raise fail("no crash", f"simplify() on the {label} path ({len(path)} points) raised "
                       f"{type(exc).__name__}: {exc}") from exc
        out = np.asarray(out, dtype=float)
        fail.check(np.array_equal(path, original), "input unchanged",
                   f"simplify() modified its input ({label} path)")
        n = len(path)
        fail.check(out.ndim == 2 and out.shape[1] == 2, "output shape",
                   f"{label}: output must be an (N, 2) array, got shape {out.shape}")
        fail.check(len(out) >= min(n, 2), "output shape",
                   f"{label}: a {n}-point path gave {len(out)} points (at least {min(n, 2)} needed)")
        fail.check(np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1]),
                   "same first and last point",
                   f"{label}: output runs {tuple(out[0])} .. {tuple(out[-1])}, input "
                   f"{tuple(path[0])} .. {tuple(path[-1])}")
        fail.check(_subsequence(path, out), "subsequence",
                   f"{label}: the output is not a subsequence of the input (points added, "
                   "moved or reordered)")
        if n <= 2:
            fail.check(len(out) == n, "short paths",
                       f"{label}: a {n}-point path must come back unchanged, got {len(out)} points")
        if callable(getattr(inst, "keep_indices", None)):
            try:
                idx = np.asarray(inst.keep_indices(path, m))
            except NotImplementedError:
                idx = None
            if idx is not None:
                fail.check(idx.ndim == 1 and (len(idx) == 0 or (idx[0] == 0 and idx[-1] == n - 1
                                                               and (np.diff(idx) > 0).all())),
                           "keep_indices", f"{label}: keep_indices must be increasing from 0 to "
                           f"{n - 1}, got {idx[:10].tolist()}...")
                fail.check(np.array_equal(path[idx], out), "keep_indices",
                           f"{label}: path[keep_indices(path)] differs from simplify(path)")
        if needs_map and in_water:
            bad = _first_bad_segment(m, out)
            fail.check(bad is None, "stays in water",
                       f"{label}: needs_map=True but output segment {bad} crosses land although "
                       "the input path stays in water")
        if not needs_map and n > 2:
            try:
                inst.simplify(path)
            except Exception as exc:
                raise fail("capabilities", f"needs_map=False but simplify(path) without a map "
                           f"raised {type(exc).__name__}: {exc}") from exc
