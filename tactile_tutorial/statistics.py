"""Statistics for the comparison of the arms: intervals and tests on success counts and per-seed rates.

- ``wilson_interval``: the Wilson score interval of a success rate, sound near 0 % and 100 %;
- ``compare_arms``: one-sided pooled two-proportion z-test and Fisher's exact test (``scipy.stats``);
- ``seed_permutation_test``: the exact one-sided test on per-seed success rates (seeds, not trials, limit
  what can be claimed about *training* with touch);
- ``fit_line``: least squares and Pearson's r, for a policy's correction against the needed one.
"""
from __future__ import annotations

import itertools
import math

import numpy as np


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (95 % by default); sound near 0 % and 100 %."""
    if n <= 0:
        raise ValueError(f"n={n!r} is invalid: allowed: n >= 1 trials")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # clamp to [0, 1] and around p itself (rounding at k = n would put the upper bound a hair below 1)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def compare_arms(successes_a: int, n_a: int, successes_b: int, n_b: int) -> dict[str, float]:
    """Does arm a succeed more often than arm b? One-sided pooled z-test and Fisher's exact test."""
    from scipy.stats import fisher_exact, norm

    pooled = (successes_a + successes_b) / (n_a + n_b)
    se = math.sqrt(pooled * (1 - pooled) * (1 / n_a + 1 / n_b))
    z = (successes_a / n_a - successes_b / n_b) / se if se > 0 else 0.0
    table = [[successes_a, n_a - successes_a], [successes_b, n_b - successes_b]]
    return {"z": z, "p_two_proportion": float(norm.sf(z)),
            "p_fisher": float(fisher_exact(table, alternative="greater")[1])}


def fit_line(x, y) -> dict:
    """Least-squares ``y = slope x + intercept`` and Pearson's correlation ``r`` (nan if x or y is constant)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    slope, intercept = np.polyfit(x, y, 1) if np.ptp(x) > 0 else (np.nan, np.nan)
    r = np.corrcoef(x, y)[0, 1] if np.std(x) > 0 and np.std(y) > 0 else np.nan
    return {"slope": float(slope), "intercept": float(intercept), "r": float(r)}


def seed_permutation_test(rates_a, rates_b) -> float:
    """Exact one-sided p-value that arm a's per-seed rates beat arm b's by chance (difference of means).

    Under the null hypothesis the arm labels are exchangeable across the trained seeds; the p-value is the
    fraction of the ``C(n_a + n_b, n_a)`` relabellings whose difference is at least the observed one. With
    3 seeds per arm the smallest possible p is 1/20 = 0.05: seeds, not trials, limit what can be claimed
    about *training* with touch.
    """
    a, b = np.asarray(rates_a, dtype=float), np.asarray(rates_b, dtype=float)
    pooled = np.concatenate([a, b])
    observed = a.mean() - b.mean()
    count = total = 0
    for picks in itertools.combinations(range(len(pooled)), len(a)):
        mask = np.zeros(len(pooled), dtype=bool)
        mask[list(picks)] = True
        total += 1
        count += pooled[mask].mean() - pooled[~mask].mean() >= observed - 1e-12
    return count / total
