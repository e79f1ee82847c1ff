"""Benchmarks run only with ``make bench`` (``--benchmark-only``); the normal test run
skips them (``--benchmark-skip`` in pyproject)."""
