"""How fast commands that do not train start (issue "Structure 2": ``harness --help`` and
``harness list`` under 1 s on a 2-core machine, median of 5 rounds). Each round is a fresh
process, as a user's command is: ``python -m harness.cli ...``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from _bench import record_rate, sized

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference" / "quick"
COMMANDS = {"help": ["--help"], "list": ["list"], "map-list": ["map", "list"],
            "leaderboard": ["leaderboard", str(REFERENCE)]}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_bench_cli_start(benchmark, command):
    argv = [sys.executable, "-m", "harness.cli", *COMMANDS[command]]

    def run():
        subprocess.run(argv, check=True, capture_output=True, timeout=120)

    benchmark.pedantic(run, rounds=sized(benchmark, 5, 1), iterations=1, warmup_rounds=1)
    record_rate(benchmark, "commands_per_s", 1, "median", digits=2)
