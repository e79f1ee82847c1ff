"""``python -m tests.benchmarks.bench_table``: a pytest-benchmark JSON as Markdown."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from bench_table import main, render

ROOT = Path(__file__).resolve().parents[2]
BASELINES = sorted((ROOT / "results" / "benchmarks" / "storage").glob("*/0001_baseline.json"))


@pytest.mark.skipif(not BASELINES, reason="needs the committed benchmark baseline")
def test_the_committed_baseline_renders_with_its_rates():
    data = json.loads(BASELINES[0].read_text())
    text = render(data)
    rows = [line for line in text.splitlines()[4:] if line.startswith("| ")]
    assert len(rows) == len(data["benchmarks"])
    assert any(row.startswith("| env: test_bench_gridworld |") and "steps_per_s=" in row for row in rows)
    only = render(data, "gridworld").splitlines()
    assert only[-1].startswith("| env: test_bench_gridworld |") and only[-2].startswith("| --- |")


def test_runs_as_a_module_and_refuses_a_bad_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    assert main([str(bad)]) == 2
    assert "not a pytest-benchmark JSON file" in capsys.readouterr().err
    proc = subprocess.run([sys.executable, "-m", "tests.benchmarks.bench_table", "--help"],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "extra_info" in proc.stdout
