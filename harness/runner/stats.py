"""Interval estimates for RATD: Wilson over plans, bootstrap over seeds."""

from __future__ import annotations

import math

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
