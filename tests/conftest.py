"""Shared fixtures: an isolated cache directory and the authors' reference data."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("HARNESS_SHARED", REPO_ROOT.parent / "shared"))
REFERENCE_DATA = SHARED / "reference-data"


@pytest.fixture(scope="session", autouse=True)
def _isolated_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Every test session gets its own cache directory (maps, planner tables)."""
    if "HARNESS_TEST_KEEP_CACHE" not in os.environ:
        os.environ["HARNESS_CACHE_DIR"] = str(tmp_path_factory.mktemp("harness-cache"))


@pytest.fixture(scope="session")
def reference_data() -> Path:
    """``../shared/reference-data``; the test is skipped when it is absent."""
    if not REFERENCE_DATA.is_dir():
        pytest.skip(f"reference data not found at {REFERENCE_DATA} (needs ../shared)")
    return REFERENCE_DATA
