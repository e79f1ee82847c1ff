"""Map build times (no cache): ``pytest tests/benchmarks/test_bench_maps.py --benchmark-only``.

Target: Halifax at 0.0002 deg/px (1000 x 750 px) in under 1 s, and every map of the harbour
catalogue (``harness_plugins.maps.harbours``) at its default resolution in under 1 s.
"""

from __future__ import annotations

import pytest

from harness.registry import get_registry
from harness_plugins.maps import gshhs
from harness_plugins.maps.harbours import HARBOURS


@pytest.fixture(scope="module", autouse=True)
def _warm_index() -> None:
    gshhs.gshhs_data()  # the polygon index is read once per process


@pytest.mark.parametrize("name", ["halifax", "montreal", *(h.name for h in HARBOURS)])
def test_bench_build_gshhs_map(benchmark, name: str) -> None:
    source = get_registry().create("map", name, resolution=0.0002)
    geomap = benchmark(source.build)
    assert geomap.water.any()


def test_bench_cached_load(benchmark) -> None:
    source = get_registry().create("map", "halifax", resolution=0.0002)
    source.load()
    benchmark(source.load)


def test_bench_gshhs_index_cold(benchmark) -> None:
    folder = gshhs.data_dir()
    benchmark(gshhs.GshhsData, folder)
