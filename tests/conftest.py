"""Shared fixtures: an isolated cache directory and the authors' reference data."""

from __future__ import annotations

import fnmatch
import os
import time
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("HARNESS_SHARED", REPO_ROOT.parent / "shared"))
REFERENCE_DATA = SHARED / "reference-data"
#: ``.ci/run`` sets it: there the reference data must be present and a skip not listed in
#: :data:`CI_ALLOWED_SKIPS` fails the run (a test that silently stops running guards nothing)
UNDER_CI = os.environ.get("HARNESS_CI") == "1"
#: the skips CI may see: (node-id glob, reason glob, why it is expected there)
CI_ALLOWED_SKIPS = (
    ("tests/test_docs.py::test_doc_block_runs[[]*", "docs-test: skip — *",
     "the page marks the block, with its reason"),
    ("tests/agents/test_devices.py::*", "needs a CUDA GPU*", "CI has no GPU"),
    ("tests/test_hardening.py::test_read_only_results_folder", "root ignores file permissions",
     "CI runs as root"),
    ("tests/runner/test_stats_rliable.py::*", "could not import 'rliable.metrics'*",
     "rliable is not a dependency (archived); its values are also pinned in the test"),
    ("tests/test_fresh_clone.py::test_unfinished_runs_can_be_resumed*", "got empty parameter set*",
     "no stopped run is committed under results/unfinished/"),
    ("tests/agents/test_off_policy.py::test_same_seeds_give_the_recorded_run_bit_for_bit*",
     "fingerprints recorded on another CPU / torch build*",
     "bit-exact float results hold only on the CPU and torch build they were recorded on"),
)
_SESSION_START = time.monotonic()


def pytest_configure(config: pytest.Config) -> None:
    """Under pytest-xdist (``make test`` runs ``-n 2`` on 2 cores) each worker keeps to one
    thread, and so do the processes it starts: two workers of two threads each on two cores
    run slower than one worker, since torch's threads spin against each other."""
    if UNDER_CI and not hasattr(config, "workerinput") and not REFERENCE_DATA.is_dir():
        raise pytest.UsageError(f"HARNESS_CI=1 but the reference data is missing at "
                                f"{REFERENCE_DATA}: CI must have ../shared beside the checkout")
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


#: the learning tests' xdist groups, longest first (seconds on a quiet AVX-512 EPYC): xdist
#: hands groups out in collection order, so these start first and the short tests fill in
#: around them, instead of one worker running the last long group alone at the end
LONGEST_FIRST = ["learning-td3", "learning-ddpg", "learning-grid", "learning-dqn"]


def pytest_collection_modifyitems(session, config, items) -> None:
    def rank(item) -> int:
        mark = item.get_closest_marker("xdist_group")
        name = (mark.args[0] if mark and mark.args else mark.kwargs.get("name")) if mark else None
        return LONGEST_FIRST.index(name) if name in LONGEST_FIRST else len(LONGEST_FIRST)

    items.sort(key=rank)  # stable: the rest keep their order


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
    _time_summary(terminalreporter)


def _time_summary(terminalreporter) -> None:
    """One line at the end: the wall time, the summed test time and the slowest tests, so a
    slow machine says where its time went (``--durations`` prints the longer list above)."""
    calls: dict[str, float] = {}
    for reports in terminalreporter.stats.values():
        for rep in reports:
            if getattr(rep, "when", None) is not None and hasattr(rep, "duration"):
                calls[rep.nodeid] = calls.get(rep.nodeid, 0.0) + rep.duration
    if not calls:
        return
    slowest = sorted(calls.items(), key=lambda kv: -kv[1])[:3]
    terminalreporter.write_line(
        f"time: {time.monotonic() - _SESSION_START:.0f} s wall, {sum(calls.values()):.0f} s of "
        f"tests; slowest " + ", ".join(f"{n.split('::', 1)[-1]} {s:.0f} s" for n, s in slowest))


def _skip_reason(rep) -> str:
    if isinstance(rep.longrepr, tuple):
        return str(rep.longrepr[2]).removeprefix("Skipped: ")
    return str(rep.longrepr)


def unexpected_skips(reports) -> list[str]:
    """The skipped reports that :data:`CI_ALLOWED_SKIPS` does not list, as ``nodeid: reason``."""
    out = []
    for rep in reports:
        reason = _skip_reason(rep)
        if not any(fnmatch.fnmatchcase(rep.nodeid, node) and fnmatch.fnmatchcase(reason, why)
                   for node, why, _ in CI_ALLOWED_SKIPS):
            out.append(f"{rep.nodeid}: {reason}")
    return out


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if not UNDER_CI or hasattr(session.config, "workerinput"):
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    bad = unexpected_skips(reporter.stats.get("skipped", []) if reporter else [])
    if bad:
        reporter.write_line(f"CI: {len(bad)} unexpected skip(s) (tests/conftest.py "
                            "CI_ALLOWED_SKIPS lists the expected ones):", red=True)
        for line in bad:
            reporter.write_line(f"  {line}", red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
