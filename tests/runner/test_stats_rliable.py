"""IQM, stratified bootstrap CIs, probability of improvement and performance profiles agree
with rliable 1.2 on fixed score matrices and bootstrap seeds (tests/data/rliable_reference.json,
written by tests/data/rliable_reference.py with rliable itself)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from harness.runner import stats

REF = json.loads((Path(__file__).resolve().parents[1] / "data" / "rliable_reference.json").read_text())
A, B, C = (np.array(REF[k]) for k in "ABC")


def test_point_estimates_equal_rliables() -> None:
    assert stats.aggregate_iqm(A) == pytest.approx(REF["iqm_A"], abs=1e-12)
    assert stats.aggregate_median(A) == pytest.approx(REF["median_A"], abs=1e-12)
    assert stats.probability_of_improvement(B, A) == pytest.approx(REF["poi_BA"], abs=1e-12)
    assert stats.probability_of_improvement(C, A) == pytest.approx(REF["poi_CA"], abs=1e-12)


def test_stratified_bootstrap_intervals_equal_rliables_with_the_same_seed() -> None:
    _, lo, hi = stats.stratified_bootstrap_ci(A, stats.aggregate_iqm, reps=500, seed=7)
    assert [lo, hi] == pytest.approx(REF["iqm_ci_A_seed7"], abs=1e-9)
    (mean_lo, median_lo), (mean_hi, median_hi) = REF["mean_median_ci_A_seed3"]
    assert stats.stratified_bootstrap_ci(A, stats.aggregate_mean, reps=300, seed=3)[1:] == (
        pytest.approx(mean_lo, abs=1e-9), pytest.approx(mean_hi, abs=1e-9))
    assert stats.stratified_bootstrap_ci(A, stats.aggregate_median, reps=300, seed=3)[1:] == (
        pytest.approx(median_lo, abs=1e-9), pytest.approx(median_hi, abs=1e-9))


def test_probability_of_improvement_interval_equals_rliables() -> None:
    _, lo, hi = stats.independent_bootstrap_ci(C, A, reps=400, seed=11)
    assert [lo, hi] == pytest.approx(REF["poi_ci_CA_seed11"], abs=1e-9)


def test_performance_profile_equals_rliables() -> None:
    got = stats.performance_profile(A, np.linspace(0, 100, 11))
    assert got == pytest.approx(REF["profile_A"], abs=1e-12)


def test_clearly_different_agents_and_copies() -> None:
    rng = np.random.default_rng(0)
    weak = rng.uniform(10, 30, size=(10, 2))
    strong = rng.uniform(60, 90, size=(10, 2))
    p, lo, hi = stats.independent_bootstrap_ci(weak, strong, reps=500, seed=0)
    assert p == pytest.approx(0.0) and hi < 0.5  # P(weak > strong)
    p, lo, hi = stats.independent_bootstrap_ci(strong, weak, reps=500, seed=0)
    assert p == pytest.approx(1.0) and lo > 0.5
    p, lo, hi = stats.independent_bootstrap_ci(weak, weak.copy(), reps=500, seed=0)
    assert p == pytest.approx(0.5) and lo < 0.5 < hi


def test_iqm_trims_a_quarter_each_side() -> None:
    x = np.array([0, 1, 2, 3, 4, 5, 6, 100.0])
    assert stats.aggregate_iqm(x) == pytest.approx(np.mean([2, 3, 4, 5]))
    with pytest.raises(ValueError, match="same"):
        stats.probability_of_improvement(np.ones((3, 2)), np.ones((3, 3)))


def test_live_rliable_when_installed() -> None:
    rly = pytest.importorskip("rliable.metrics")
    assert stats.aggregate_iqm(B) == pytest.approx(float(rly.aggregate_iqm(B)))
    assert stats.probability_of_improvement(A, C) == pytest.approx(
        float(rly.probability_of_improvement(A, C)))
