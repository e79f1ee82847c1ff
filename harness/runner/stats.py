"""Interval estimates for RATD: Wilson over plans, bootstrap over seeds."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion, in percent."""
    if n <= 0:
        return (float("nan"), float("nan"))
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    low = 0.0 if successes == 0 else 100 * max(0.0, centre - half)
    high = 100.0 if successes == n else 100 * min(1.0, centre + half)
    return (low, high)


def bootstrap_mean_ci(values: list[float] | np.ndarray, n_boot: int = 2000, seed: int = 0,
                      level: float = 0.95) -> tuple[float, float, float]:
    """Mean and percentile-bootstrap CI over seeds (rliable's practice); fixed RNG seed."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return (float("nan"),) * 3
    mean = float(x.mean())
    if x.size == 1:
        return (mean, mean, mean)
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(n_boot, x.size))].mean(axis=1)
    alpha = (1 - level) / 2
    return (mean, float(np.quantile(means, alpha)), float(np.quantile(means, 1 - alpha)))


def iqm(values: list[float] | np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50 % of the values (rliable's IQM;
    ``scipy.stats.trim_mean(values, 0.25)``: ``int(0.25 n)`` values cut from each end of the
    sorted values). NaNs are dropped; ``nan`` for no values."""
    x = np.sort(np.asarray(values, dtype=float).ravel())
    x = x[np.isfinite(x)]
    if x.size == 0:
        return float("nan")
    cut = int(0.25 * x.size)
    return float(x[cut:x.size - cut].mean())


def bootstrap_iqm_ci(values: list[float] | np.ndarray, n_boot: int = 2000, seed: int = 0,
                     level: float = 0.95) -> tuple[float, float, float]:
    """IQM and its percentile-bootstrap CI over runs (seeds resampled with replacement, as
    rliable does for one task); a fixed RNG ``seed`` makes the interval reproducible."""
    x = np.asarray(values, dtype=float).ravel()
    x = x[np.isfinite(x)]
    if x.size == 0:
        return (float("nan"),) * 3
    point = iqm(x)
    if x.size == 1:
        return (point, point, point)
    rng = np.random.default_rng(seed)
    samples = np.sort(x[rng.integers(0, x.size, size=(n_boot, x.size))], axis=1)
    cut = int(0.25 * x.size)
    boots = samples[:, cut:x.size - cut].mean(axis=1)
    alpha = (1 - level) / 2
    return (point, float(np.quantile(boots, alpha)), float(np.quantile(boots, 1 - alpha)))


# -- rliable's aggregate estimates on (runs x tasks) score matrices ------------------------------
# Agarwal et al., "Deep RL at the edge of the statistical precipice" (NeurIPS 2021). The
# functions below agree with rliable 1.2 (tests/runner/test_stats_rliable.py): the same point
# estimates, and with ``seed`` the same bootstrap intervals as rliable after
# ``np.random.seed(seed)`` (rliable draws its resampling indices from NumPy's global RandomState).
def _matrix(scores: Any) -> np.ndarray:
    m = np.asarray(scores, dtype=float)
    if m.ndim == 1:
        m = m[:, None]
    if m.ndim != 2 or m.shape[0] < 1 or m.shape[1] < 1:
        raise ValueError(f"scores must be a (runs x tasks) matrix, got shape {m.shape}")
    return m


def aggregate_iqm(scores: Any) -> float:
    """IQM over all runs and tasks (rliable ``metrics.aggregate_iqm``)."""
    return iqm(_matrix(scores))


def aggregate_mean(scores: Any) -> float:
    return float(np.mean(_matrix(scores)))


def aggregate_median(scores: Any) -> float:
    """Median of the per-task means (rliable ``metrics.aggregate_median``)."""
    return float(np.median(np.mean(_matrix(scores), axis=0)))


def stratified_bootstrap_ci(scores: Any, func: Callable[[np.ndarray], float] = aggregate_iqm,
                            reps: int = 2000, seed: int = 0, size: float = 0.95
                            ) -> tuple[float, float, float]:
    """``func(scores)`` and its percentile CI under rliable's stratified bootstrap: runs are
    resampled with replacement within each task (the strata), every task kept."""
    m = _matrix(scores)
    point = float(func(m))
    n, k = m.shape
    rng = np.random.RandomState(seed)  # noqa: NPY002 - the generator rliable's bootstrap uses
    cols = np.arange(k)[None, :]
    if func in _VECTORISED:  # one draw of all indices: the same stream as reps draws in turn
        samples = m[rng.choice(n, (reps, n, k), replace=True), cols].reshape(reps, n * k)
        stats = _VECTORISED[func](samples)
    else:
        stats = np.empty(reps)
        for r in range(reps):
            stats[r] = func(m[rng.choice(n, (n, k), replace=True), cols])
    tail = 100 * (1 - size) / 2
    low, high = np.percentile(stats, [tail, 100 - tail])
    return point, float(low), float(high)


def _rows_iqm(samples: np.ndarray) -> np.ndarray:
    s = np.sort(samples, axis=1)
    cut = int(0.25 * s.shape[1])
    return s[:, cut:s.shape[1] - cut].mean(axis=1)


_VECTORISED: dict[Callable[..., float], Callable[[np.ndarray], np.ndarray]] = {
    aggregate_iqm: _rows_iqm, aggregate_mean: lambda s: s.mean(axis=1)}


def probability_of_improvement(scores_x: Any, scores_y: Any) -> float:
    """P(X > Y), ties counting one half, per task and averaged over tasks (rliable
    ``metrics.probability_of_improvement``: the Mann-Whitney U statistic / (n_x n_y))."""
    x, y = _matrix(scores_x), _matrix(scores_y)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"X and Y cover {x.shape[1]} and {y.shape[1]} tasks; they must cover the same")
    probs = []
    for t in range(x.shape[1]):
        a, b = x[:, t][:, None], y[:, t][None, :]
        probs.append(float(np.mean((a > b) + 0.5 * (a == b))))
    return float(np.mean(probs))


def independent_bootstrap_ci(scores_x: Any, scores_y: Any,
                             func: Callable[[np.ndarray, np.ndarray], float] = probability_of_improvement,
                             reps: int = 2000, seed: int = 0, size: float = 0.95
                             ) -> tuple[float, float, float]:
    """``func(X, Y)`` and its percentile CI, X and Y resampled independently within each task
    (rliable's ``StratifiedIndependentBootstrap``, used for probability of improvement)."""
    x, y = _matrix(scores_x), _matrix(scores_y)
    point = float(func(x, y))
    rng = np.random.RandomState(seed)  # noqa: NPY002
    cx, cy = np.arange(x.shape[1])[None, :], np.arange(y.shape[1])[None, :]
    stats = np.empty(reps)
    for r in range(reps):
        ix = rng.choice(x.shape[0], x.shape, replace=True)
        iy = rng.choice(y.shape[0], y.shape, replace=True)
        stats[r] = func(x[ix, cx], y[iy, cy])
    tail = 100 * (1 - size) / 2
    low, high = np.percentile(stats, [tail, 100 - tail])
    return point, float(low), float(high)


def iqm_difference(scores_x: Any, scores_y: Any) -> float:
    """IQM(Y) - IQM(X)."""
    return aggregate_iqm(scores_y) - aggregate_iqm(scores_x)


def performance_profile(scores: Any, taus: Any) -> np.ndarray:
    """Fraction of runs with a score above each threshold, averaged over tasks (rliable's
    score distribution, ``create_performance_profile``)."""
    m = _matrix(scores)
    taus = np.asarray(taus, dtype=float)
    return np.array([float(np.mean(np.mean(m > tau, axis=0))) for tau in taus])
