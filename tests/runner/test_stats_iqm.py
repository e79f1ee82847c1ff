"""IQM (rliable's interquartile mean) and its percentile-bootstrap interval over runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.runner.stats import bootstrap_iqm_ci, iqm


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 8, 10, 13])
def test_iqm_is_scipy_trim_mean(n):
    stats = pytest.importorskip("scipy.stats")
    x = np.random.default_rng(n).uniform(0, 100, n)
    assert iqm(x) == pytest.approx(float(stats.trim_mean(x, 0.25)))


def test_iqm_by_hand_and_robust_to_outliers():
    assert iqm([0, 52, 70, 86, 100]) == pytest.approx((52 + 70 + 86) / 3)  # 5 runs: middle 3
    assert iqm([1, 2, 3, 4, 1000, -1000, 2, 3]) == pytest.approx(2.5)  # 8 runs: middle 4
    assert iqm([5.0, float("nan"), 7.0]) == pytest.approx(6.0)
    assert math.isnan(iqm([]))


def test_bootstrap_iqm_ci_brackets_and_is_reproducible():
    x = [22.0, 0.0, 0.0, 52.0, 70.0]
    point, lo, hi = bootstrap_iqm_ci(x, n_boot=2000, seed=0)
    assert point == pytest.approx(iqm(x))
    assert 0.0 <= lo <= point <= hi <= 70.0 and hi > lo
    assert bootstrap_iqm_ci(x, seed=0) == (point, lo, hi)
    assert bootstrap_iqm_ci(x, seed=1) != (point, lo, hi)
    assert bootstrap_iqm_ci([40.0] * 5) == (40.0, 40.0, 40.0)
    assert bootstrap_iqm_ci([33.0]) == (33.0, 33.0, 33.0)


def test_bootstrap_iqm_ci_matches_a_direct_resampling():
    x = np.array([10.0, 20.0, 35.0, 60.0, 90.0])
    rng = np.random.default_rng(0)
    idx = rng.integers(0, 5, size=(2000, 5))
    boots = [iqm(x[i]) for i in idx]
    _, lo, hi = bootstrap_iqm_ci(x, n_boot=2000, seed=0)
    assert lo == pytest.approx(np.quantile(boots, 0.025))
    assert hi == pytest.approx(np.quantile(boots, 0.975))
