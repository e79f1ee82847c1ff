"""The plugin system from the outside: pip-install examples/harness-plugin-example into the
project's virtual environment, see its plugins in `harness list`, run a suite with them next
to the built-ins, run the package's own conformance tests, uninstall, and see them gone.

Offline: ``pip install --no-deps --no-build-isolation --no-index`` builds with the
setuptools already in the environment. Skipped when pip or setuptools is missing.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from filelock import FileLock

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "harness-plugin-example"
DIST = "harness-plugin-example"
PLUGINS = {("agent", "wall-follower"), ("map", "sydney-harbour"), ("planner", "theta-star"),
           ("simplifier", "visvalingam"), ("augmentation", "mirror"), ("dynamics", "tidal-drift"),
           ("scenario", "near-head-on")}

SUITE = textwrap.dedent("""\
    name: example-plugins
    seeds: [0]
    agents:
      - {name: wall-follower}
      - {name: dqn, params: {batch_size: 8, learning_starts: 8, buffer_size: 2000}}
    augmentations: [mirror]
    planners:
      - {planner: theta-star, simplifier: visvalingam, planner_params: {nodes_x: 50}}
    train_maps: [{name: sydney-harbour, params: {resolution: 0.0005}}]
    test_maps:
      - {name: sydney-harbour, params: {resolution: 0.0005}}
      - {name: halifax, params: {resolution: 0.0005}}
      - {name: near-head-on, params: {offsets: [0, 100]}}
    env: {view_size: 25, goal_box: 12, max_steps: 25, obstacles: 5, dynamics: tidal-drift}
    train: {batches: 1, plans: 2, test_plans: 2}
    evaluate: {plans: 3}
    """)


def _run(*args: str, timeout: float = 120, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HARNESS_NO_PLUGINS"}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return subprocess.run([sys.executable, *args], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd, env=env)


def _pip(*args: str) -> subprocess.CompletedProcess:
    return _run("-m", "pip", "--disable-pip-version-check", *args)


def _listing() -> set[tuple[str, str, str, str]]:
    out = _run("-m", "harness.cli", "list", "--json")
    assert out.returncode == 0, out.stderr
    return {(r["kind"], r["name"], r["distribution"], r["status"]) for r in json.loads(out.stdout)}


def _can_install_offline() -> str | None:
    """Why pip cannot build and install a local folder offline here (None: it can)."""
    if _pip("--version").returncode != 0:
        return "pip is not available in this environment"
    if importlib.util.find_spec("setuptools") is None:
        return "setuptools is not installed (needed with --no-build-isolation)"
    return None


@pytest.fixture(scope="module")
def example_installed(tmp_path_factory):
    """The example installed from a copy (the checkout stays clean); uninstalled afterwards
    even when a test fails. A lock keeps concurrent test runs from racing in the venv."""
    why = _can_install_offline()
    if why:
        pytest.skip(why)
    src = tmp_path_factory.mktemp("example") / EXAMPLE.name
    shutil.copytree(EXAMPLE, src, ignore=shutil.ignore_patterns(
        "build", "*.egg-info", "__pycache__", ".pytest_cache"))
    with FileLock(str(Path(sys.prefix) / ".harness-example-plugin.lock"), timeout=300):
        try:
            out = _pip("install", "--no-deps", "--no-build-isolation", "--no-index", "-q", str(src))
            assert out.returncode == 0, f"pip install failed:\n{out.stdout}\n{out.stderr}"
            yield src
        finally:
            _pip("uninstall", "-y", "-q", DIST)


def test_install_list_run_uninstall(example_installed, tmp_path):
    # installed: the seven plugins appear with the example's distribution, next to the built-ins
    rows = _listing()
    for kind, name in PLUGINS:
        assert (kind, name, DIST, "ok") in rows, f"{kind} {name!r} from {DIST} not listed"
    assert ("agent", "dqn", "vessel-harness", "ok") in rows
    assert not [r for r in rows if r[2] == DIST and r[3] != "ok"]
    blocked = _run("-m", "harness.cli", "--no-plugin", DIST, "list", "--json")
    assert blocked.returncode == 0, blocked.stderr
    assert DIST not in {r["distribution"] for r in json.loads(blocked.stdout)}

    # a suite uses them next to the built-ins (dqn, halifax): the example's dynamics for the
    # vessel, its scenario set as a test map
    suite = tmp_path / "suite.yaml"
    suite.write_text(SUITE)
    out_dir = tmp_path / "out"
    out = _run("-m", "harness.cli", "run", str(suite), "--out", str(out_dir), "--jobs", "1",
               "--quiet", timeout=300)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    import pandas as pd

    board = pd.read_csv(out_dir / "leaderboard.csv")
    assert set(board["agent"]) == {"wall-follower", "dqn"}
    assert set(board["augmentation"]) == {"mirror"}
    assert set(board["planner"]) == {"theta-star"} and set(board["simplifier"]) == {"visvalingam"}
    assert set(board["train_map"]) == {"sydney-harbour"}
    assert set(board["test_map"]) == {"sydney-harbour", "halifax", "near-head-on"}
    assert (board["plans"] == board["test_map"].map({"near-head-on": 2}).fillna(3)).all()
    results = [json.loads(p.read_text()) for p in (out_dir / "cells").glob("*/result.json")]
    assert len(results) == 2 and all(r["status"] == "ok" for r in results)

    # the package's own tests (harness.testing checks) pass against the installed package
    tests = _run("-m", "pytest", "-q", "-p", "no:cacheprovider", "tests", timeout=300,
                 cwd=example_installed)
    assert tests.returncode == 0, tests.stdout[-3000:] + tests.stderr[-3000:]
    assert "skipped" not in tests.stdout.splitlines()[-1]  # the entry-point test ran too

    # uninstalled: gone from the listing, built-ins untouched
    out = _pip("uninstall", "-y", "-q", DIST)
    assert out.returncode == 0, out.stderr
    rows = _listing()
    assert not [r for r in rows if r[2] == DIST]
    assert ("agent", "dqn", "vessel-harness", "ok") in rows
