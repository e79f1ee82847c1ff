"""What every benchmark shares, so that each body also runs as a plain test.

``make test`` (and CI) runs ``tests/benchmarks`` with ``--benchmark-disable``: pytest-benchmark
then calls each body once, untimed, and keeps no statistics. :func:`sized` picks the small size
for that run, so every benchmark costs at most seconds there and a benchmark that raises fails
the tests; ``make bench`` runs them timed, at full size. Rates go into ``extra_info`` only when
timed (:func:`record_rate`).
"""

from __future__ import annotations

from typing import Any, TypeVar

T = TypeVar("T")


def timed(benchmark: Any) -> bool:
    """True under ``make bench``; False when the body runs once as a test."""
    return not benchmark.disabled


def sized(benchmark: Any, full: T, small: T) -> T:
    """``full`` when timed, ``small`` when the body only runs as a test."""
    return full if timed(benchmark) else small


def seconds(benchmark: Any, field: str = "min") -> float | None:
    """A statistic of the timed rounds (``min``, ``median``, ``mean``); None when untimed."""
    return getattr(benchmark.stats.stats, field) if timed(benchmark) else None


def record_rate(benchmark: Any, key: str, count: float, field: str = "min",
                digits: int | None = 0) -> None:
    """``extra_info[key] = count / seconds`` of the ``field`` round, when timed."""
    s = seconds(benchmark, field)
    if s:
        benchmark.extra_info[key] = round(count / s, digits) if digits is not None else count / s
