"""Path planners: the segment check, the planning graph, floyd / modified-floyd / astar
against reference Dijkstra, the disk cache, unreachable results and intermediate goals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _planners_support import blob_map, reference_segment_clear, water_points
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

from harness.errors import ConfigError, HarnessError
from harness.maps import GeoMap, load_map
from harness.planning import (
    IntermediateGoal,
    PathPlanner,
    PlanResult,
    intermediate_goal,
    land_distance_px,
    land_raster,
    path_clearance_deg,
    path_in_water,
    segment_in_water,
    segments_clear_px,
    segments_in_water,
    view_half_box_deg,
)
from harness.registry import get_registry
from harness_plugins.planners.graph import PlanningGraph, grid_shape

#: the grid-graph planners built in here (they all take nodes_x etc.)
PLANNERS = ["astar", "floyd", "modified-floyd"]


def make(name: str, **params) -> PathPlanner:
    return get_registry().create("planner", name, **params)


@pytest.fixture(scope="module")
def blobs() -> GeoMap:
    return blob_map(seed=3)


@pytest.fixture(scope="module")
def halifax() -> GeoMap:
    return load_map("halifax")


# -- segment-in-water -------------------------------------------------------------------------

_RASTERS = [np.random.default_rng(s).random((9, 11)) < f for s, f in ((0, 0.15), (1, 0.3), (2, 0.05))]
# binary lattices: 1/8 hits pixel edges and corners exactly; with 1/1024 every true
# distance is 0 or far above the checkers' tolerances, so "touching" is unambiguous
_coord = st.one_of(st.integers(-1536, 12800).map(lambda k: k / 1024),
                   st.integers(-12, 100).map(lambda k: k / 8))


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(range(len(_RASTERS))), _coord, _coord, _coord, _coord)
def test_segment_check_matches_reference(k, r0, c0, r1, c1):
    land = _RASTERS[k]
    gm = GeoMap(land, (0, 11, 0, 9), 1.0)
    raster = land_raster(gm)
    want = reference_segment_clear(land, r0, c0, r1, c1, tol=1e-8)
    assert raster.segment_clear(r0, c0, r1, c1) == want
    assert bool(segments_clear_px(raster, [r0], [c0], [r1], [c1])[0]) == want


def test_segment_check_vectorised_batch_matches_scalar(blobs):
    rng = np.random.default_rng(0)
    h, w = blobs.shape
    pts = rng.uniform([0, 0, 0, 0], [h, w, h, w], size=(3000, 4))
    pts[:, 2:] = pts[:, :2] + rng.normal(scale=15, size=(3000, 2))  # mostly short segments
    raster = land_raster(blobs)
    batch = segments_clear_px(raster, *pts.T, chunk_points=500)  # forces chunking
    single = [raster.segment_clear(*p) for p in pts]
    assert batch.tolist() == single
    assert 0.1 < batch.mean() < 0.9  # the sample has both answers


def test_segment_cannot_slip_between_diagonal_land_pixels():
    land = np.zeros((4, 4), dtype=bool)
    land[1, 2] = land[2, 1] = True  # an 8-connected diagonal "coastline"
    gm = GeoMap(land, (0, 4, 0, 4), 1.0)
    # pixel centres (0.5 + i) -> lon i + 0.5, lat 3.5 - i
    assert not segment_in_water(gm, (0.5, 0.5), (3.5, 3.5))  # through the corner (2, 2)
    assert segment_in_water(gm, (0.5, 3.5), (1.5, 2.5))  # diagonal in open water
    assert not segment_in_water(gm, (0.5, 3.5), (4.5, 3.5))  # leaves the map
    assert segment_in_water(gm, (0.5, 0.5), (3.5, 0.5))
    out = segments_in_water(gm, [(0.5, 0.5), (0.5, 3.5)], [(3.5, 3.5), (1.5, 2.5)])
    assert out.tolist() == [False, True]


def test_path_in_water_and_clearance():
    land = np.zeros((20, 20), dtype=bool)
    land[:, 10:] = True
    gm = GeoMap(land, (0, 20, 0, 20), 1.0)
    assert path_in_water(gm, [(1.5, 10.5), (5.5, 10.5), (5.5, 2.5)])
    assert not path_in_water(gm, [(1.5, 10.5), (12.5, 10.5)])
    # a path at column 5.5 is 4.5 px from the land pixel edge, 5 from its centre
    assert path_clearance_deg(gm, [(5.5, 10.5), (5.5, 2.5)]) == pytest.approx(5.0)
    assert path_clearance_deg(gm, [(1.5, 10.5), (8.5, 10.5)]) == pytest.approx(2.0)
    assert land_distance_px(gm)[0, 9] == pytest.approx(1.0)


# -- the planning graph ------------------------------------------------------------------------

@pytest.mark.parametrize(("name", "expected"), [("halifax", (75, 100)), ("montreal", (50, 100))])
def test_default_grid_matches_the_original(name, expected):
    gm = load_map(name)
    assert grid_shape(gm) == expected
    assert grid_shape(gm, spacing_deg=0.002) == ((75, 100) if name == "halifax" else (100, 200))


def test_grid_parameters_are_validated(blobs):
    for bad in ({"nodes_x": 1}, {"nodes_x": 10_000}, {"nodes_x": "a"}, {"spacing_deg": -1}):
        with pytest.raises(ConfigError):
            grid_shape(blobs, **bad)


def test_graph_edges_are_exactly_the_clear_neighbour_segments(blobs):
    g = PlanningGraph.build(blobs, nodes_x=40)
    assert (g.ny, g.nx) == (27, 40)
    land = blobs.land
    edges = set(zip(g.src.tolist(), g.dst.tolist()))
    for a in range(g.n_nodes):
        assert not land[g.grid_rows[g.node_iy[a]], g.grid_cols[g.node_ix[a]]]
        for diy in (-1, 0, 1):
            for dix in (-1, 0, 1):
                iy, ix = g.node_iy[a] + diy, g.node_ix[a] + dix
                if (diy, dix) == (0, 0) or not (0 <= iy < g.ny and 0 <= ix < g.nx):
                    continue
                b = g.grid_to_node[iy, ix]
                if b < 0:
                    continue
                clear = reference_segment_clear(
                    land, g.grid_rows[g.node_iy[a]] + 0.5, g.grid_cols[g.node_ix[a]] + 0.5,
                    g.grid_rows[iy] + 0.5, g.grid_cols[ix] + 0.5)
                assert ((a, int(b)) in edges) == clear
    assert len(edges) == 2 * g.n_edges
    np.testing.assert_allclose(g.length, np.hypot(*(g.lonlat[g.src] - g.lonlat[g.dst]).T))


def test_modified_weights_follow_the_documented_formula(blobs):
    g = PlanningGraph.build(blobs, nodes_x=40)
    f = g.land_factors((3.0, 1.5))
    assert set(np.unique(f)) <= {1.0, 1.5, 3.0}
    for b in range(g.n_nodes):
        iy, ix = g.node_iy[b], g.node_ix[b]
        ring = 99
        for k in (1, 2):
            win = [(iy + dy, ix + dx) for dy in range(-k, k + 1) for dx in range(-k, k + 1)]
            if any(not (0 <= y < g.ny and 0 <= x < g.nx) or g.grid_to_node[y, x] < 0 for y, x in win):
                ring = k
                break
        assert f[b] == {1: 3.0, 2: 1.5}.get(ring, 1.0)
    w = g.weights((3.0, 1.5))
    np.testing.assert_allclose(w, g.length * f[g.dst])


# -- shortest paths against a reference Dijkstra ---------------------------------------------------

def _check_table_against_reference(planner, penalties):
    g = planner.graph
    ref = dijkstra(g.matrix(penalties), directed=True)  # ref[i, j]: i -> j
    dist = planner.dist_to.T
    np.testing.assert_allclose(dist, ref, rtol=1e-12, atol=0)
    # every next hop is an edge whose weight plus the remaining distance is the distance:
    # so following next hops from any i reaches j with exactly length dist[i, j]
    nxt = planner.next_hop.T  # nxt[i, j]: the node after i towards j
    w = g.matrix(penalties).toarray()
    i, j = np.nonzero(np.isfinite(ref) & ~np.eye(g.n_nodes, dtype=bool))
    k = nxt[i, j]
    assert (k >= 0).all() and (w[i, k] > 0).all()
    np.testing.assert_allclose(w[i, k] + ref[k, j], ref[i, j], rtol=1e-12)
    assert ((nxt < 0) == (~np.isfinite(ref) | np.eye(g.n_nodes, dtype=bool))).all()


@pytest.mark.parametrize("name", ["floyd", "modified-floyd"])
def test_all_pairs_equal_reference_dijkstra_on_every_pair(blobs, name):
    p = make(name, nodes_x=60, cache=False).prepare(blobs)
    assert 1000 < p.graph.n_nodes <= 2000 and p.mode == "all-pairs"
    _check_table_against_reference(p, p.penalties)
    # and a sample of reconstructed paths: consecutive nodes are edges, the sum is the length
    w = p.graph.matrix(p.penalties).toarray()
    rng = np.random.default_rng(0)
    for s, t in rng.integers(0, p.graph.n_nodes, (200, 2)):
        nodes = p.node_path(int(s), int(t))
        if nodes is None:
            assert not np.isfinite(p.distance(int(s), int(t)))
            continue
        assert nodes[0] == s and nodes[-1] == t
        assert w[nodes[:-1], nodes[1:]].sum() == pytest.approx(p.distance(int(s), int(t)), rel=1e-12)


def test_floyd_warshall_method_gives_the_same_lengths():
    gm = blob_map(seed=5, shape=(100, 150))
    a = make("modified-floyd", nodes_x=30, cache=False).prepare(gm)
    b = make("modified-floyd", nodes_x=30, cache=False, method="floyd-warshall").prepare(gm)
    assert 150 < a.graph.n_nodes < 600
    np.testing.assert_allclose(a.dist_to, b.dist_to, rtol=1e-12)
    _check_table_against_reference(b, b.penalties)


@pytest.mark.parametrize("name", ["floyd", "modified-floyd"])
def test_single_source_fallback_gives_the_same_paths(blobs, name):
    full = make(name, nodes_x=40, cache=False).prepare(blobs)
    lite = make(name, nodes_x=40, cache=False, max_table_mb=0, goal_cache=4).prepare(blobs)
    assert lite.mode == "single-source" and lite.next_hop is None
    for s, g in water_points(blobs, 120, seed=1).reshape(-1, 2, 2):
        a, b = full.plan(tuple(s), tuple(g)), lite.plan(tuple(s), tuple(g))
        assert a.reachable == b.reachable
        if a.reachable:
            np.testing.assert_array_equal(a.path, b.path)
    assert len(lite._rows) <= 4


@pytest.mark.parametrize("penalties", [(), (3.0, 1.5)])
def test_astar_lengths_equal_floyd(blobs, penalties):
    ref = make("modified-floyd" if penalties else "floyd", nodes_x=60, cache=False).prepare(blobs)
    astar = make("astar", nodes_x=60, penalties=list(penalties)).prepare(blobs)
    rng = np.random.default_rng(1)
    n = ref.graph.n_nodes
    checked = 0
    for s, t in rng.integers(0, n, (300, 2)).tolist():
        path = astar.node_path(s, t)
        want = ref.distance(s, t)
        if path is None:
            assert not math.isfinite(want)
            continue
        m = astar.graph.matrix(astar.penalties)
        got = float(np.asarray(m[path[:-1], path[1:]]).sum())
        assert got == pytest.approx(want, rel=1e-9)
        checked += 1
    assert checked > 100


# -- the disk cache -------------------------------------------------------------------------------

def test_tables_are_cached_and_a_corrupt_cache_is_rebuilt(blobs):
    a = make("floyd", nodes_x=40).prepare(blobs)
    assert not a.loaded_from_cache and a.cache_path.exists()
    b = make("floyd", nodes_x=40).prepare(blobs)
    assert b.loaded_from_cache
    np.testing.assert_array_equal(a.next_hop, b.next_hop)
    # another grid or other weights never reuse that file
    c = make("modified-floyd", nodes_x=40).prepare(blobs)
    assert not c.loaded_from_cache and c.cache_path != a.cache_path
    # truncated file -> rebuilt, still right, and rewritten
    data = a.cache_path.read_bytes()
    a.cache_path.write_bytes(data[: len(data) // 2])
    d = make("floyd", nodes_x=40).prepare(blobs)
    assert not d.loaded_from_cache
    np.testing.assert_array_equal(d.next_hop, a.next_hop)
    assert make("floyd", nodes_x=40).prepare(blobs).loaded_from_cache
    # flipped bytes inside the payload -> checksum fails -> rebuilt
    raw = bytearray(a.cache_path.read_bytes())
    mid = len(raw) // 2
    raw[mid:mid + 64] = bytes(64)
    a.cache_path.write_bytes(bytes(raw))
    e = make("floyd", nodes_x=40).prepare(blobs)
    assert not e.loaded_from_cache
    np.testing.assert_array_equal(e.next_hop, a.next_hop)


def test_cache_key_follows_the_raster(blobs):
    a = make("floyd", nodes_x=40).prepare(blobs)
    land = blobs.land.copy()
    land[0, 0] = not land[0, 0]
    other = GeoMap(land, blobs.bbox, blobs.resolution, blobs.name)  # same name, other raster
    b = make("floyd", nodes_x=40).prepare(other)
    assert b.cache_path != a.cache_path


# -- queries on every registered planner -----------------------------------------------------------

def _params(name: str) -> dict:
    return {"nodes_x": 60, **({"cache": False} if "cache" in _accepts(name) else {})}


def _accepts(name: str) -> set[str]:
    from harness.config import plugin_param_names

    return set(plugin_param_names(get_registry().get("planner", name)))


@pytest.mark.parametrize("name", PLANNERS)
def test_plans_stay_in_water_and_join_start_to_goal(blobs, name):
    p = make(name, **_params(name)).prepare(blobs)
    pts = water_points(blobs, 160, seed=7)
    reachable = 0
    for s, g in zip(pts[:80], pts[80:]):
        res = p.plan(tuple(s), tuple(g))
        assert isinstance(res, PlanResult)
        if not res.reachable:
            assert res.reason and res.path.shape == (0, 2)
            continue
        reachable += 1
        np.testing.assert_array_equal(res.path[0], s)
        np.testing.assert_array_equal(res.path[-1], g)
        assert path_in_water(blobs, res.path)
        assert res.length_deg == pytest.approx(np.hypot(*np.diff(res.path, axis=0).T).sum())
    assert reachable > 40


@pytest.mark.parametrize("name", PLANNERS)
def test_unreachable_is_a_result_not_an_exception(name):
    land = np.zeros((60, 90), dtype=bool)
    land[:, 40:50] = True  # a wall: two separate lakes
    land[5, 5] = True
    gm = GeoMap(land, (0, 0.09, 0, 0.06), 0.001, "two-lakes")
    p = make(name, nodes_x=30, **({"cache": False} if "cache" in _accepts(name) else {})).prepare(gm)
    west, east = (0.01, 0.03), (0.08, 0.03)
    assert p.plan(west, (0.02, 0.05)).reachable
    cases = {
        "different water bodies": p.plan(west, east),
        "on land": p.plan((0.045, 0.03), west),
        "outside": p.plan(west, (0.5, 0.03)),
        "goal on land": p.plan(west, (0.0055, 0.0545)),
        "not a point": p.plan("x", west),
        "nan": p.plan((math.nan, 0.0), west),
    }
    for what, res in cases.items():
        assert not res.reachable, what
        assert isinstance(res.reason, str) and res.reason, what
    assert "on land" in cases["on land"].reason
    assert "outside the map" in cases["outside"].reason
    assert "goal" in cases["goal on land"].reason
    assert "water bodies" in cases["different water bodies"].reason


@pytest.mark.parametrize("name", PLANNERS)
def test_narrow_water_that_the_grid_misses_is_unreachable(name):
    land = np.ones((60, 90), dtype=bool)
    land[20:40, 10:80] = False  # open water
    land[2:4, 2:6] = False  # a tiny pond between grid nodes
    gm = GeoMap(land, (0, 0.09, 0, 0.06), 0.001)
    p = make(name, nodes_x=9, **({"cache": False} if "cache" in _accepts(name) else {})).prepare(gm)
    res = p.plan((0.0035, 0.0575), (0.05, 0.03))
    assert not res.reachable and "sees no water node" in res.reason


def test_plan_before_prepare_is_a_clear_error():
    with pytest.raises(HarnessError, match="prepare"):
        make("floyd").plan((0, 0), (1, 1))


@pytest.mark.parametrize("bad", [{"method": "bellman"}, {"penalties": [0.5]},
                                 {"penalties": "x"}, {"connect_cells": 0}])
def test_bad_parameters(bad):
    with pytest.raises(ConfigError):
        make("modified-floyd", **bad)


def test_same_node_in_sight_goes_straight(blobs):
    p = make("floyd", nodes_x=40, cache=False).prepare(blobs)
    s = p.graph.lonlat[100]
    res = p.plan((s[0] + 0.0003, s[1]), (s[0] - 0.0003, s[1]))
    assert res.reachable and len(res.path) == 2
    same = p.plan(tuple(s), tuple(s))
    assert same.reachable and len(same.path) == 2 and same.length_deg == 0


def test_plan_on_halifax_is_fast_enough_to_call_often(halifax):
    p = make("floyd").prepare(halifax)
    assert p.graph.n_nodes > 1000
    pts = water_points(halifax, 40, seed=2)
    res = [p.plan(tuple(s), tuple(g)) for s, g in zip(pts[:20], pts[20:])]
    assert sum(r.reachable for r in res) >= 15
    assert all(path_in_water(halifax, r.path) for r in res if r.reachable)


def test_modified_floyd_keeps_more_clearance_on_halifax(halifax):
    """100 fixed random Halifax pairs in open water: mean minimum clearance to land."""
    dist = land_distance_px(halifax)
    rng = np.random.default_rng(1234)
    r, c = np.nonzero(dist * halifax.resolution >= 0.001)
    floyd = make("floyd").prepare(halifax)
    modified = make("modified-floyd").prepare(halifax)
    clear = {"floyd": [], "modified": []}
    lengths = {"floyd": [], "modified": []}
    for a, b in rng.integers(0, r.size, (400, 2)):
        s = tuple(float(v) for v in halifax.index_to_lonlat(r[a], c[a]))
        g = tuple(float(v) for v in halifax.index_to_lonlat(r[b], c[b]))
        pf, pm = floyd.plan(s, g), modified.plan(s, g)
        if not (pf.reachable and pm.reachable):
            continue
        for key, res in (("floyd", pf), ("modified", pm)):
            clear[key].append(path_clearance_deg(halifax, res.path, distance_px=dist))
            lengths[key].append(res.length_deg)
        if len(clear["floyd"]) == 100:
            break
    assert len(clear["floyd"]) == 100
    assert np.mean(clear["modified"]) > 1.15 * np.mean(clear["floyd"])
    assert np.mean(lengths["modified"]) >= np.mean(lengths["floyd"])  # floyd is the shortest


# -- intermediate goals -----------------------------------------------------------------------------

H = view_half_box_deg(0.0002)  # the original: 24 px of 0.0002 deg


def test_view_half_box_is_24_pixels():
    assert H == pytest.approx(0.0048)


def test_intermediate_goal_one_point_inside():
    pos = (0.0, 0.0)
    pts = [(0.003, 0.001), (0.02, 0.0), (0.04, 0.0)]
    ig = intermediate_goal(pos, pts, H)
    assert isinstance(ig, IntermediateGoal)
    assert ig.inside and ig.index == 0 and ig.n_reached == 1 and not ig.final
    np.testing.assert_array_equal(ig.point, pts[0])


def test_intermediate_goal_several_inside_takes_the_furthest_along_the_path():
    pos = (0.0, 0.0)
    # point 1 is nearer to the agent than point 0 but further along the path
    pts = [(0.004, 0.004), (0.001, -0.001), (0.0047, -0.0047), (0.01, 0.0)]
    ig = intermediate_goal(pos, pts, H)
    assert ig.inside and ig.index == 2 and ig.n_reached == 3
    np.testing.assert_array_equal(ig.point, pts[2])
    last = intermediate_goal(pos, pts[:3], H)
    assert last.final and last.index == 2


def test_intermediate_goal_none_inside_uses_the_box_crossing():
    pos = (-63.6, 44.6)
    pts = [(-63.6 + 0.02, 44.6 + 0.01), (-63.5, 44.7)]
    ig = intermediate_goal(pos, pts, H)
    assert not ig.inside and ig.index == -1 and ig.n_reached == 0
    # on the box edge (east side: |dlon| = H), on the line towards the next point
    np.testing.assert_allclose(ig.point, (-63.6 + H, 44.6 + H / 2), rtol=0, atol=1e-12)
    south = intermediate_goal((0.0, 0.0), [(0.001, -0.05)], H)
    np.testing.assert_allclose(south.point, (0.001 * H / 0.05, -H), atol=1e-12)


def test_intermediate_goal_box_edge_counts_as_inside_and_contiguous_option():
    pts = [(H, 0.0), (0.05, 0.0), (0.0, -H / 2)]
    assert intermediate_goal((0, 0), pts, H).index == 2  # the path comes back into the box
    assert intermediate_goal((0, 0), pts, H, contiguous=True).index == 0
    assert intermediate_goal((0, 0), pts[1:], H, contiguous=True).index == -1


def test_intermediate_goal_bad_input():
    with pytest.raises(ValueError):
        intermediate_goal((0, 0), np.zeros((0, 2)), H)
    with pytest.raises(ValueError):
        intermediate_goal((0, 0), [(1, 1)], 0)


def test_builtin_planners_and_simplifiers_are_listed(capsys):
    reg = get_registry()
    assert set(PLANNERS) <= set(reg.names("planner"))
    assert {"rdp", "lardp", "none"} <= set(reg.names("simplifier"))
    from harness.cli import main

    assert main(["list", "--json"]) == 0
    import json

    rows = {(r["kind"], r["name"]): r for r in json.loads(capsys.readouterr().out)}
    for key in [("planner", n) for n in PLANNERS] + [("simplifier", n) for n in ("rdp", "lardp", "none")]:
        assert rows[key]["status"] == "ok" and rows[key]["distribution"] == "vessel-harness"
        assert rows[key]["description"]
