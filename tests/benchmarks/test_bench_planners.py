"""Planner benchmarks: ``pytest tests/benchmarks/test_bench_planners.py --benchmark-only``.

Targets (issue): all-pairs on the Halifax default grid < 2 s; a path query < 100 µs;
lardp on a 1,000-point path < 5 ms. Also a textbook pure-Python Floyd–Warshall on a
300-node graph against the vectorised table (what the authors ran vs what we run).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from harness.maps import GeoMap, load_map
from harness.planning import segment_in_water, segments_in_water
from harness.registry import get_registry
from harness_plugins.planners.graph import PlanningGraph


def make(kind: str, name: str, **params):
    return get_registry().create(kind, name, **params)


@pytest.fixture(scope="module")
def halifax() -> GeoMap:
    return load_map("halifax")


@pytest.fixture(scope="module")
def pairs(halifax) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """500 random start/goal pairs on water pixels of Halifax that floyd can join."""
    planner = make("planner", "floyd", cache=False).prepare(halifax)
    rng = np.random.default_rng(0)
    r, c = np.nonzero(halifax.water)
    out = []
    while len(out) < 500:
        a, b = rng.integers(0, r.size, 2)
        s = tuple(float(v) for v in halifax.index_to_lonlat(r[a], c[a]))
        g = tuple(float(v) for v in halifax.index_to_lonlat(r[b], c[b]))
        if planner.plan(s, g).reachable:
            out.append((s, g))
    return out


@pytest.mark.parametrize("name", ["floyd", "modified-floyd"])
def test_bench_all_pairs_halifax(benchmark, halifax, name):
    planner = make("planner", name, cache=False).prepare(halifax)
    benchmark.extra_info["nodes"] = planner.graph.n_nodes
    benchmark.pedantic(planner.compute_tables, rounds=5, iterations=1)


def test_bench_prepare_halifax_uncached(benchmark, halifax):
    """Graph build + all-pairs table, no disk cache."""
    benchmark.pedantic(lambda: make("planner", "floyd", cache=False).prepare(halifax),
                       rounds=3, iterations=1)


def test_bench_prepare_halifax_from_disk_cache(benchmark, halifax):
    make("planner", "floyd").prepare(halifax)
    planner = benchmark.pedantic(lambda: make("planner", "floyd").prepare(halifax),
                                 rounds=3, iterations=1)
    assert planner.loaded_from_cache


def test_bench_graph_build_halifax(benchmark, halifax):
    benchmark(PlanningGraph.build, halifax)


@pytest.mark.parametrize("name", ["floyd", "modified-floyd"])
def test_bench_plan_query_halifax(benchmark, halifax, pairs, name):
    """plan(start, goal): checks, connecting both ends, next-hop walk, PlanResult."""
    planner = make("planner", name).prepare(halifax)
    cyc = itertools.cycle(pairs)
    for s, g in pairs:  # warm the per-cell candidate cache like a long training run
        planner.plan(s, g)
    res = benchmark(lambda: planner.plan(*next(cyc)))
    assert res.reachable


def test_bench_node_path_reconstruction(benchmark, halifax):
    planner = make("planner", "floyd").prepare(halifax)
    rng = np.random.default_rng(0)
    comp = planner.graph.components
    big = np.flatnonzero(comp == np.bincount(comp).argmax())
    cyc = itertools.cycle(rng.choice(big, (1000, 2)).tolist())
    benchmark(lambda: planner.node_path(*next(cyc)))


def test_bench_astar_query_halifax(benchmark, halifax, pairs):
    planner = make("planner", "astar").prepare(halifax)
    cyc = itertools.cycle(pairs)
    benchmark(lambda: planner.plan(*next(cyc)))


def _dense_path(halifax, n: int = 1000) -> np.ndarray:
    planner = make("planner", "floyd").prepare(halifax)
    res = planner.plan((-63.5385, 44.5991), (-63.6561, 44.7079))
    path = res.path
    seg = np.hypot(*np.diff(path, axis=0).T)
    s = np.concatenate([[0], np.cumsum(seg)])
    t = np.linspace(0, s[-1], n)
    return np.column_stack([np.interp(t, s, path[:, 0]), np.interp(t, s, path[:, 1])])


@pytest.mark.parametrize("name", ["rdp", "lardp"])
def test_bench_simplify_1000_points(benchmark, halifax, name):
    path = _dense_path(halifax)
    assert len(path) == 1000
    simp = make("simplifier", name)
    out = benchmark(simp.simplify, path, halifax)
    benchmark.extra_info["kept"] = len(out)


def test_bench_segment_in_water_one_step(benchmark, halifax, pairs):
    """One agent step (0.001 deg, 5 px) from random water points: the environment's check."""
    rng = np.random.default_rng(0)
    ang = rng.uniform(0, 2 * np.pi, len(pairs))
    steps = [((s[0], s[1]), (s[0] + 0.001 * np.cos(a), s[1] + 0.001 * np.sin(a)))
             for (s, _), a in zip(pairs, ang)]
    cyc = itertools.cycle(steps)
    benchmark(lambda: segment_in_water(halifax, *next(cyc)))


def test_bench_segment_in_water_long(benchmark, halifax, pairs):
    """Random start-goal chords across the map (the vectorised path)."""
    cyc = itertools.cycle(pairs)
    benchmark(lambda: segment_in_water(halifax, *next(cyc)))


def test_bench_segments_in_water_10k(benchmark, halifax, pairs):
    rng = np.random.default_rng(0)
    a = np.array([p[0] for p in pairs])
    starts = a[rng.integers(0, len(a), 10_000)]
    ends = starts + rng.normal(scale=0.004, size=starts.shape)
    benchmark(segments_in_water, halifax, starts, ends)


# -- what the authors ran: a textbook Floyd–Warshall in pure Python -----------------------------

def _graph_300(nodes: int = 300) -> tuple[np.ndarray, int]:
    """A connected 300-node subgraph of the Halifax planning graph (dense weight matrix)."""
    g = PlanningGraph.build(load_map("halifax"))
    m = g.matrix().tocsr()
    comp = g.components
    big = int(np.bincount(comp).argmax())
    start = int(np.flatnonzero(comp == big)[0])
    order, seen, frontier = [], {start}, [start]
    while frontier and len(order) < nodes:  # breadth-first: a connected piece
        u = frontier.pop(0)
        order.append(u)
        for v in m.indices[m.indptr[u]:m.indptr[u + 1]]:
            if int(v) not in seen:
                seen.add(int(v))
                frontier.append(int(v))
    sub = m[order][:, order].toarray()
    return sub, len(order)


def textbook_floyd_warshall(w: list[list[float]]) -> tuple[list[list[float]], list[list[int]]]:
    n = len(w)
    d = [row[:] for row in w]
    nxt = [[j if w[i][j] < math.inf else -1 for j in range(n)] for i in range(n)]
    for k in range(n):
        for i in range(n):
            for j in range(n):
                if d[i][k] + d[k][j] < d[i][j]:
                    d[i][j] = d[i][k] + d[k][j]
                    nxt[i][j] = nxt[i][k]
    return d, nxt


@pytest.fixture(scope="module")
def graph300(timing):
    want = 300 if timing else 40  # untimed (make test): a 40-node piece costs milliseconds
    sub, n = _graph_300(want)
    assert n == want
    w = np.where(sub > 0, sub, np.inf)
    np.fill_diagonal(w, 0)
    return sub, w


def test_bench_textbook_python_floyd_warshall_300(benchmark, graph300):
    _, w = graph300
    d, _ = benchmark.pedantic(textbook_floyd_warshall, args=(w.tolist(),), rounds=1, iterations=1)
    from scipy.sparse.csgraph import dijkstra

    np.testing.assert_allclose(np.array(d), dijkstra(graph300[0]), rtol=1e-12)


def test_bench_vectorised_all_pairs_300(benchmark, graph300):
    import scipy.sparse as sp
    from scipy.sparse.csgraph import dijkstra

    m = sp.csr_matrix(graph300[0])
    benchmark(dijkstra, m, directed=True, return_predecessors=True)


def test_bench_scipy_floyd_warshall_300(benchmark, graph300):
    import scipy.sparse as sp
    from scipy.sparse.csgraph import floyd_warshall

    m = sp.csr_matrix(graph300[0])
    benchmark(floyd_warshall, m, directed=True, return_predecessors=True)
