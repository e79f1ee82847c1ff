"""Reading results (issue "Results that fit in git"): ``harness leaderboard``'s tables rebuilt
from the largest reference folder, in the Parquet layout and in the JSON layout it replaced
(the same folder with its per-plan records put back into every indented result.json),
side by side. Target: the Parquet layout at least 5x faster (checked when timed)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from _bench import seconds, sized
from _results_support import to_json_layout

from harness.runner.leaderboard import build_leaderboard, table_texts

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"


def _size(folder: Path) -> int:
    return sum(f.stat().st_size for f in [*folder.glob("cells/*/result.json"),
                                          *folder.glob("plans.parquet")])


def _largest() -> Path:
    return max((p for p in REFERENCE.iterdir() if (p / "cells").is_dir()), key=_size)


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> dict[str, Path]:
    src = _largest()
    out = {}
    for layout in ("parquet", "json"):
        dest = tmp_path_factory.mktemp(layout) / src.name
        shutil.copytree(src, dest, ignore=shutil.ignore_patterns("figures", ".reference"))
        if layout == "json":
            to_json_layout(dest)
        out[layout] = dest
    return out


MEDIANS: dict[str, float | None] = {}


@pytest.mark.parametrize("layout", ["parquet", "json"])
def test_bench_leaderboard(benchmark, folders, layout):
    """What `harness leaderboard DIR` computes: every cell read, one row per cell and map."""
    folder = folders[layout]
    board = benchmark.pedantic(build_leaderboard, args=(folder,), rounds=sized(benchmark, 5, 1),
                               iterations=1)
    benchmark.extra_info["folder"] = folder.name
    benchmark.extra_info["result_json_mb"] = round(_size(folder) / 1e6, 2)
    assert len(board) == len(build_leaderboard(folders["parquet"]))
    MEDIANS[layout] = seconds(benchmark, "median")
    if layout == "json" and MEDIANS.get("parquet"):  # timed (make bench): the target
        speedup = MEDIANS["json"] / MEDIANS["parquet"]
        benchmark.extra_info["parquet_speedup"] = round(speedup, 2)
        assert speedup >= 5, f"the Parquet layout is only {speedup:.1f}x faster than the JSON one"


def test_both_layouts_give_the_committed_tables(folders):
    for folder in folders.values():
        texts, _, _ = table_texts(folder)
        assert texts["leaderboard.csv"] == (folder / "leaderboard.csv").read_text()
