"""Reading results folders from Python: the per-plan records as one DataFrame.

>>> import harness.results
>>> df = harness.results.load_plans("results/reference/harbours")  # doctest: +SKIP
>>> df.groupby(["label", "test_map"]).success.mean()  # doctest: +SKIP

:func:`load_plans` reads a folder in the Parquet layout (``plans.parquet``) and in the JSON
layout of older results alike; :data:`PLAN_COLUMNS` is the schema (column -> Arrow type, unit,
meaning), listed in docs/reference/results.md. The tables (``leaderboard.csv``,
``summary.csv``) are read with pandas directly.
"""

from __future__ import annotations

from harness.runner.records import PLAN_COLUMNS, load_plans

__all__ = ["PLAN_COLUMNS", "load_plans"]
