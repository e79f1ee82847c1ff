"""Simplifiers: rdp, lardp (paper Algorithm 2) and none; property tests with hypothesis."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from _planners_support import blob_map, reference_segment_clear
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from harness.errors import ConfigError
from harness.maps import GeoMap
from harness.planning import Simplifier, path_in_water, segments_in_water
from harness.registry import get_registry

SIMPLIFIERS = get_registry().names("simplifier")  # incl. any installed third-party ones
BUILTIN = ["lardp", "none", "rdp"]


def make(name: str, **params) -> Simplifier:
    return get_registry().create("simplifier", name, **params)


# -- an independent, textbook recursive reference ------------------------------------------------

def _seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    L = float(ab @ ab)
    ap = p - a  # the same arithmetic as the implementation (tolerance 0 compares exactly)
    t = np.zeros(len(p)) if L == 0 else np.clip((ap * ab).sum(axis=1) / L, 0, 1)
    return np.hypot(*(ap - t[:, None] * ab).T)


def reference_rdp(path: np.ndarray, tol: float, on_land=None) -> list[int]:
    """The paper's recursion literally (returns kept indices)."""

    def rec(lo: int, hi: int) -> list[int]:
        if hi - lo < 2:
            return [lo, hi] if hi > lo else [lo]
        d = _seg_dist(path[lo + 1:hi], path[lo], path[hi])
        imax = lo + 1 + int(np.argmax(d))
        crosses = on_land is not None and on_land(path[lo], path[hi])
        if d.max() > tol or crosses:
            return rec(lo, imax)[:-1] + rec(imax, hi)
        return [lo, hi]

    return rec(0, len(path) - 1)


def _ref_on_land(gm: GeoMap):
    def on_land(a, b):
        r0, c0 = gm.lonlat_to_pixel(a[0], a[1])
        r1, c1 = gm.lonlat_to_pixel(b[0], b[1])
        return not reference_segment_clear(gm.land, float(r0), float(c0), float(r1), float(c1),
                                           tol=1e-8)
    return on_land


# -- water paths for the properties ---------------------------------------------------------------

_MAPS = [GeoMap(blob_map(seed=s, shape=(40, 60), sigma=3.0, land_fraction=f).land, (0, 60, 0, 40), 1.0)
         for s, f in ((0, 0.3), (1, 0.45), (2, 0.2))]


_step = st.integers(-256, 256).map(lambda k: k / 64)  # up to 4 px, exact binary values


@st.composite
def water_paths(draw):
    """A map and a random walk whose every segment stays in water (reference check)."""
    gm = _MAPS[draw(st.integers(0, len(_MAPS) - 1))]
    r, c = np.nonzero(gm.water)
    i = draw(st.integers(0, r.size - 1))
    lon, lat = (float(v) for v in gm.index_to_lonlat(r[i], c[i]))
    path = [(lon, lat)]
    for dlon, dlat in draw(st.lists(st.tuples(_step, _step), min_size=30, max_size=150)):
        r0, c0 = gm.lonlat_to_pixel(lon, lat)
        r1, c1 = gm.lonlat_to_pixel(lon + dlon, lat + dlat)
        if reference_segment_clear(gm.land, float(r0), float(c0), float(r1), float(c1), tol=1e-8):
            lon, lat = lon + dlon, lat + dlat
            path.append((lon, lat))
    assume(len(path) >= 2)
    return gm, np.asarray(path)


_tolerances = st.sampled_from([0.0, 0.3, 1.0, 3.0, 10.0, 100.0])


@settings(max_examples=150, deadline=None)
@given(water_paths(), _tolerances)
def test_lardp_output_stays_in_water_and_is_a_subsequence(case, tol):
    gm, path = case
    keep = make("lardp", tolerance=tol).keep_indices(path, gm)
    assert keep[0] == 0 and keep[-1] == len(path) - 1
    assert (np.diff(keep) > 0).all()
    out = make("lardp", tolerance=tol).simplify(path, gm)
    np.testing.assert_array_equal(out, path[keep])
    for a, b in zip(out[:-1], out[1:]):
        r0, c0 = gm.lonlat_to_pixel(*a)
        r1, c1 = gm.lonlat_to_pixel(*b)
        assert reference_segment_clear(gm.land, float(r0), float(c0), float(r1), float(c1), tol=1e-8)


@settings(max_examples=150, deadline=None)
@given(water_paths(), _tolerances)
def test_rdp_and_lardp_equal_the_recursive_reference(case, tol):
    gm, path = case
    rdp = make("rdp", tolerance=tol).keep_indices(path)
    lardp = make("lardp", tolerance=tol).keep_indices(path, gm)
    assert rdp.tolist() == reference_rdp(path, tol)
    assert lardp.tolist() == reference_rdp(path, tol, _ref_on_land(gm))
    assert set(rdp.tolist()) <= set(lardp.tolist())  # LARDP only adds splits


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=1, max_size=80),
       _tolerances)
def test_rdp_drops_only_points_within_tolerance(raw, tol):
    path = np.asarray(raw, dtype=float)
    keep = make("rdp", tolerance=tol).keep_indices(path)
    assert keep[0] == 0 and keep[-1] == len(path) - 1 and (np.diff(keep) > 0).all()
    for lo, hi in zip(keep[:-1], keep[1:]):
        if hi - lo > 1:
            assert _seg_dist(path[lo + 1:hi], path[lo], path[hi]).max() <= tol + 1e-12


def test_rdp_basic_cases():
    rdp = make("rdp")
    assert rdp.tolerance == 0.001
    line = np.column_stack([np.linspace(0, 0.1, 50), np.linspace(0, 0.05, 50)])
    assert rdp.keep_indices(line).tolist() == [0, 49]
    corner = np.array([[0, 0], [0.01, 0], [0.02, 0], [0.02, 0.01], [0.02, 0.02]])
    assert rdp.keep_indices(corner).tolist() == [0, 2, 4]
    bump = np.array([[0, 0], [0.01, 0.0009], [0.02, 0]])
    assert rdp.keep_indices(bump).tolist() == [0, 2]
    assert make("rdp", tolerance=0.0005).keep_indices(bump).tolist() == [0, 1, 2]
    assert rdp.keep_indices(np.zeros((1, 2))).tolist() == [0]
    assert rdp.keep_indices(np.zeros((0, 2))).tolist() == []
    loop = np.array([[0, 0], [0.01, 0], [0.01, 0.01], [0, 0]])  # closed: degenerate chord
    assert rdp.keep_indices(loop).tolist() == [0, 1, 2, 3]


def test_lardp_keeps_the_point_that_rdp_cuts_across_land():
    land = np.zeros((50, 50), dtype=bool)
    land[20:30, 24:26] = True  # a thin pier
    gm = GeoMap(land, (0, 0.05, 0, 0.05), 0.001)
    # the pier's tip is at lat 0.020; the middle point passes below it, 0.0008 deg off
    # the chord (less than the tolerance), and the chord crosses the pier
    path = np.array([[0.0105, 0.0205], [0.025, 0.0197], [0.0395, 0.0205]])
    assert path_in_water(gm, path)
    rdp = make("rdp").simplify(path, gm)
    lardp = make("lardp").simplify(path, gm)
    assert len(rdp) == 2 and not path_in_water(gm, rdp)
    assert len(lardp) == 3 and path_in_water(gm, lardp)


def test_none_keeps_everything_and_lardp_needs_the_map():
    path = np.random.default_rng(0).random((30, 2))
    np.testing.assert_array_equal(make("none").simplify(path), path)
    with pytest.raises(ConfigError, match="needs the map"):
        make("lardp").simplify(path)


@pytest.mark.parametrize("bad", [-1, "x", float("nan")])
def test_bad_tolerance(bad):
    for name in ("rdp", "lardp"):
        with pytest.raises(ConfigError):
            make(name, tolerance=bad)


@pytest.mark.parametrize("name", BUILTIN)
def test_bad_paths_are_clear_errors(name):
    gm = _MAPS[0]
    for bad in (np.zeros((3, 3)), np.array([[0, 0], [np.nan, 1]])):
        with pytest.raises(ConfigError):
            make(name).simplify(bad, gm)


@pytest.mark.parametrize("name", SIMPLIFIERS)
def test_every_simplifier_keeps_ends_and_order(name):
    gm = blob_map(seed=4)
    from harness.registry import get_registry as reg

    planner = reg().create("planner", "floyd", nodes_x=60, cache=False).prepare(gm)
    rng = np.random.default_rng(0)
    r, c = np.nonzero(gm.water)
    done = 0
    for a, b in rng.integers(0, r.size, (40, 2)):
        s = tuple(float(v) for v in gm.index_to_lonlat(r[a], c[a]))
        g = tuple(float(v) for v in gm.index_to_lonlat(r[b], c[b]))
        res = planner.plan(s, g)
        if not res.reachable:
            continue
        keep = make(name).keep_indices(res.path, gm)
        assert keep[0] == 0 and keep[-1] == len(res.path) - 1 and (np.diff(keep) > 0).all()
        if name in ("lardp", "none"):
            assert segments_in_water(gm, res.path[keep][:-1], res.path[keep][1:]).all()
        done += 1
    assert done > 10


def _deep_path(n: int = 100_000, zigzag: int = 3000) -> np.ndarray:
    """A long straight run then a fine zigzag: the recursion peels one zigzag point per
    level, so recursive RDP needs ~3000 nested calls."""
    line = np.column_stack([np.linspace(0, 1, n - zigzag, endpoint=False), np.zeros(n - zigzag)])
    i = np.arange(zigzag, dtype=float)
    return np.vstack([line, np.column_stack([1 + i * 1e-4, (i % 2) * 1e-4])])


def test_100k_point_path_needs_no_recursion():
    path = _deep_path()
    assert len(path) == 100_000
    with pytest.raises(RecursionError):  # the textbook recursion fails on this path
        reference_rdp(path, 1e-5)
    limit = sys.getrecursionlimit()
    keep = make("rdp", tolerance=1e-5).keep_indices(path)
    assert sys.getrecursionlimit() == limit
    assert keep[0] == 0 and keep[-1] == len(path) - 1 and len(keep) == 3001
    gm = GeoMap(np.zeros((20, 1320), dtype=bool), (-0.01, 1.31, -0.01, 0.01), 0.001)
    lkeep = make("lardp", tolerance=1e-5).keep_indices(path, gm)
    np.testing.assert_array_equal(lkeep, keep)  # all water: lardp = rdp
