"""Shared fixtures: an isolated cache directory and the authors' reference data."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("HARNESS_SHARED", REPO_ROOT.parent / "shared"))
REFERENCE_DATA = SHARED / "reference-data"


def pytest_configure(config: pytest.Config) -> None:
    """Under pytest-xdist (``make test`` runs ``-n 2`` on 2 cores) each worker keeps to one
    thread, and so do the processes it starts: two workers of two threads each on two cores
    run slower than one worker, since torch's threads spin against each other."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
            os.environ[var] = "1"
        import torch

        torch.set_num_threads(1)


@pytest.fixture(scope="session", autouse=True)
def _isolated_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Every test session gets its own cache directory (maps, planner tables)."""
    if "HARNESS_TEST_KEEP_CACHE" not in os.environ:
        os.environ["HARNESS_CACHE_DIR"] = str(tmp_path_factory.mktemp("harness-cache"))


@pytest.fixture
def one_torch_thread():
    """One torch thread for the test: tiny batches gain nothing from two, and timings stay
    robust on a shared 2-core machine (two threads collapse under contention)."""
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


@pytest.fixture(scope="session")
def tiny_classical_suite() -> str:
    """A suite that runs in seconds (random and greedy, 2 seeds, toy-horizontal: 4 cells), for
    tests of what the runner does with a results folder rather than of learning."""
    return (
        "name: tiny-classical\n"
        "seeds: [0, 1]\n"
        "agents: [{name: random}, {name: greedy}]\n"
        "augmentations: [none]\n"
        "train_maps: [toy-horizontal]\n"
        "test_maps: [toy-horizontal]\n"
        "train: {batches: 1, plans: 3, test_plans: 3}\n"
        "evaluate: {plans: 10}\n"
    )


@pytest.fixture(scope="session")
def reference_data() -> Path:
    """``../shared/reference-data``; the test is skipped when it is absent."""
    if not REFERENCE_DATA.is_dir():
        pytest.skip(f"reference data not found at {REFERENCE_DATA} (needs ../shared)")
    return REFERENCE_DATA


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    """How many documentation blocks ran and how many were skipped, and why (tests/test_docs.py)."""
    key = "test_docs.py::test_doc_block_runs"
    counts: dict[str, int] = {}
    reasons: dict[str, int] = {}
    for outcome in ("passed", "failed", "skipped"):
        for rep in terminalreporter.stats.get(outcome, []):
            if key in getattr(rep, "nodeid", ""):
                counts[outcome] = counts.get(outcome, 0) + 1
                if outcome == "skipped" and isinstance(rep.longrepr, tuple):
                    reasons[rep.longrepr[2].removeprefix("Skipped: ")] = reasons.get(
                        rep.longrepr[2].removeprefix("Skipped: "), 0) + 1
    if counts:
        terminalreporter.write_line(
            f"docs blocks: {counts.get('passed', 0)} ran, {counts.get('failed', 0)} failed, "
            f"{counts.get('skipped', 0)} skipped" + "".join(f"\n  skipped {n} x: {r}"
                                                           for r, n in sorted(reasons.items())))
