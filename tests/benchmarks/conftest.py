"""Benchmarks (pytest-benchmark). ``make bench`` times them (``--benchmark-only
--benchmark-enable``); ``make test`` runs every body once, untimed and at a small size
(``--benchmark-disable`` in pyproject; ``_bench.sized``), so a benchmark that breaks fails CI."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def timing(request: pytest.FixtureRequest) -> bool:
    """For module fixtures that size their data: True under ``make bench``."""
    return not request.config.getoption("benchmark_disable")


@pytest.fixture(scope="session")
def halifax_map():
    """The Halifax GeoMap (GSHHG, a dependency: no skip when it fails to build)."""
    from harness.maps import load_map

    return load_map("halifax")
