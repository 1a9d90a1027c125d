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

from tactile_tutorial.checks import check_array, check_number

PERMUTATION_LIMIT = 1_000_000
"""``seed_permutation_test`` enumerates at most this many relabellings (C(20, 10) = 184,756 is fine; C(40, 20)
would take days): more seeds than that get a clear error, not a hang."""
MAX_BOOT = 1_000_000
"""the most replicates a bootstrap interval draws (100 times the default 10,000): each draws an index per training
run and per evaluation seed at once, 8 bytes each (0.8 GB at 10**6 replicates of 100 seeds), so 10**10 would fill
the memory, not sharpen the interval."""


def check_counts(where: str, successes, n, names=("successes", "n")) -> None:
    """``n`` trials (an integer >= 1) and ``successes`` of them (an integer in [0, n])."""
    check_number(f"{where}: {names[1]}", n, low=1, integer=True)
    check_number(f"{where}: {names[0]}", successes, low=0, high=n, integer=True)


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (95 % by default); sound near 0 % and 100 %."""
    check_counts("wilson_interval", successes, n)
    check_number("wilson_interval: z", z, low=0, low_open=True)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # clamp to [0, 1] and around p itself (rounding at k = n would put the upper bound a hair below 1)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def success_cell(successes: int, n: int, rate: str = "success") -> dict:
    """One cell of a success table: ``{rate: successes / n, "low", "high": the Wilson interval, "n"}``; ``rate``
    names the proportion's key (a model card's tables call it ``"rate"``, a sweep's ``"success"``)."""
    low, high = wilson_interval(successes, n)
    return {rate: successes / n, "low": low, "high": high, "n": n}


def compare_arms(successes_a: int, n_a: int, successes_b: int, n_b: int) -> dict[str, float]:
    """Does arm a succeed more often than arm b? One-sided pooled z-test and Fisher's exact test."""
    from scipy.stats import fisher_exact, norm

    check_counts("compare_arms", successes_a, n_a, ("successes_a", "n_a"))
    check_counts("compare_arms", successes_b, n_b, ("successes_b", "n_b"))
    pooled = (successes_a + successes_b) / (n_a + n_b)
    se = math.sqrt(pooled * (1 - pooled) * (1 / n_a + 1 / n_b))
    z = (successes_a / n_a - successes_b / n_b) / se if se > 0 else 0.0
    table = [[successes_a, n_a - successes_a], [successes_b, n_b - successes_b]]
    return {"z": z, "p_two_proportion": float(norm.sf(z)),
            "p_fisher": float(fisher_exact(table, alternative="greater")[1])}


def fit_line(x, y) -> dict:
    """Least-squares ``y = slope x + intercept`` and Pearson's correlation ``r`` (nan if x or y is constant)."""
    x, y = check_array("fit_line: x", x, ndim=1), check_array("fit_line: y", y, ndim=1)
    if len(x) != len(y) or len(x) < 2:
        raise ValueError(f"fit_line: x and y of lengths {len(x)} and {len(y)} are invalid: allowed: the same "
                         "length, at least 2 points")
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
    a = check_array("seed_permutation_test: rates_a", rates_a, ndim=1, what="success rates")
    b = check_array("seed_permutation_test: rates_b", rates_b, ndim=1, what="success rates")
    if not len(a) or not len(b):
        raise ValueError(f"seed_permutation_test: rates_a ({len(a)} seeds) and rates_b ({len(b)} seeds) are "
                         "invalid: allowed: at least one seed per arm")
    relabellings = math.comb(len(a) + len(b), len(a))
    if relabellings > PERMUTATION_LIMIT:
        raise ValueError(f"seed_permutation_test: {len(a)} and {len(b)} seeds are invalid: the exact test would "
                         f"enumerate C({len(a) + len(b)}, {len(a)}) = {relabellings:.3g} relabellings; allowed: at "
                         f"most {PERMUTATION_LIMIT:,} (about 10 seeds per arm)")
    pooled = np.concatenate([a, b])
    observed = a.mean() - b.mean()
    count = total = 0
    for picks in itertools.combinations(range(len(pooled)), len(a)):
        mask = np.zeros(len(pooled), dtype=bool)
        mask[list(picks)] = True
        total += 1
        count += pooled[mask].mean() - pooled[~mask].mean() >= observed - 1e-12
    return count / total


def _outcome_matrix(name: str, outcomes) -> np.ndarray:
    """``outcomes`` as a (training runs, evaluation seeds) 0/1 array."""
    try:
        array = np.asarray(outcomes, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.ndim != 2 or array.size == 0 or not np.isin(array, (0.0, 1.0)).all():
        raise ValueError(f"{name} is invalid: allowed: a (training runs, evaluation seeds) array of 0/1 outcomes")
    return array


def mcnemar(outcomes_a, outcomes_b) -> dict:
    """The paired test: does arm a succeed more often than arm b *on the same episodes*?

    Both arms play the same evaluation seeds (the same objects, placements and pose errors), so a trial of one
    arm is paired with the same trial of the other; only the discordant pairs say which arm is better.
    ``outcomes_*`` are (training runs, evaluation seeds) 0/1 arrays of equal shape (run k of a is paired with
    run k of b). Returns the counts ``a_only`` (a succeeded, b failed) and ``b_only`` and the exact one-sided
    p-value: the chance of ``a_only`` or more of the discordant pairs under a fair coin (``scipy.stats.binomtest``).
    """
    from scipy.stats import binomtest

    a, b = _outcome_matrix("outcomes_a", outcomes_a), _outcome_matrix("outcomes_b", outcomes_b)
    if a.shape != b.shape:
        raise ValueError(f"outcomes_a of shape {a.shape} and outcomes_b of shape {b.shape} are not paired: allowed: "
                         "the same (training runs, evaluation seeds) shape")
    a_only, b_only = int(((a == 1) & (b == 0)).sum()), int(((a == 0) & (b == 1)).sum())
    p = binomtest(a_only, a_only + b_only, 0.5, alternative="greater").pvalue if a_only + b_only else 1.0
    return {"a_only": a_only, "b_only": b_only, "p_exact": float(p)}


def bootstrap_interval(outcomes, n_boot: int = 10_000, level: float = 0.95, seed: int = 0,
                       paired_with=None) -> tuple[float, float]:
    """A two-level bootstrap interval for a success rate (or, with ``paired_with``, a difference of rates).

    The trials are not independent: failures cluster on the same evaluation seeds (the hard pose errors) and
    on the same training runs. So each replicate resamples the training runs *and* the evaluation seeds with
    replacement (rliable's practice), and the percentile interval of the replicates' mean is returned. With
    ``paired_with`` (the other arm's outcomes, same seeds) the statistic is the mean of ``outcomes`` minus the
    mean of ``paired_with``, resampling the evaluation seeds jointly (the pairing) and each arm's runs apart.
    ``n_boot`` replicates, from 100 to ``MAX_BOOT`` (10**6); ``seed`` (an integer >= 0) seeds their draws.
    """
    _check_bootstrap("bootstrap_interval", n_boot, level, seed)
    a = _outcome_matrix("outcomes", outcomes)
    b = None if paired_with is None else _outcome_matrix("paired_with", paired_with)
    if b is not None and b.shape[1] != a.shape[1]:
        raise ValueError(f"paired_with has {b.shape[1]} evaluation seeds, outcomes {a.shape[1]}: allowed: the same seeds")
    return _two_level(a, b, n_boot, level, seed)


def _check_bootstrap(where: str, n_boot, level, seed) -> None:
    check_number(f"{where}: n_boot", n_boot, low=100, high=MAX_BOOT, integer=True)
    check_number(f"{where}: level", level, low=0, low_open=True, high=0.999)
    check_number(f"{where}: seed", seed, low=0, integer=True)


def _two_level(a: np.ndarray, b: np.ndarray | None, n_boot: int, level: float, seed: int) -> tuple[float, float]:
    """The percentile interval of mean(a) (minus mean(b)) over replicates that resample the evaluation seeds
    (columns, jointly) and each array's runs (rows) apart."""
    rng = np.random.default_rng(seed)
    seeds = rng.integers(0, a.shape[1], (n_boot, a.shape[1]))
    runs_a = rng.integers(0, a.shape[0], (n_boot, a.shape[0]))
    stats = np.array([a[r][:, s].mean() for r, s in zip(runs_a, seeds)])
    if b is not None:
        runs_b = rng.integers(0, b.shape[0], (n_boot, b.shape[0]))
        stats = stats - np.array([b[r][:, s].mean() for r, s in zip(runs_b, seeds)])
    tail = (1 - level) / 2 * 100
    low, high = np.percentile(stats, [tail, 100 - tail])
    return float(low), float(high)


def drop_difference_interval(clean_a, noisy_a, clean_b, noisy_b, n_boot: int = 10_000, level: float = 0.95,
                             seed: int = 0) -> tuple[float, float]:
    """Is policy group a more robust than group b? A two-level bootstrap interval for the difference of their
    drops, ``(mean noisy_a - mean clean_a) - (mean noisy_b - mean clean_b)`` (positive: a loses less).

    All four are (training runs, evaluation seeds) 0/1 arrays on the same seeds; each group's clean and noisy
    outcomes come from the same runs. Each replicate resamples the evaluation seeds jointly (all four share
    them) and each group's runs apart (its clean and noisy rows together). ``n_boot``, ``level`` and ``seed`` as
    for ``bootstrap_interval``."""
    _check_bootstrap("drop_difference_interval", n_boot, level, seed)
    ca, na = _outcome_matrix("clean_a", clean_a), _outcome_matrix("noisy_a", noisy_a)
    cb, nb = _outcome_matrix("clean_b", clean_b), _outcome_matrix("noisy_b", noisy_b)
    if ca.shape != na.shape or cb.shape != nb.shape or ca.shape[1] != cb.shape[1]:
        raise ValueError(f"clean_a {ca.shape}, noisy_a {na.shape}, clean_b {cb.shape} and noisy_b {nb.shape} are not "
                         "paired: allowed: each group's two arrays of one shape, all on the same evaluation seeds")
    return _two_level(na - ca, nb - cb, n_boot, level, seed)


def pair_by_seed(a: dict, b: dict) -> tuple[list, np.ndarray, np.ndarray]:
    """Two arms' outcomes paired by training seed: ``a`` and ``b`` map a seed to that run's 0/1 outcomes (one
    array each, the same episodes); returns the seeds both hold, in order, and the two ``(runs, episodes)``
    arrays in that order, ready for ``paired_summary``."""
    common = sorted(set(a) & set(b))
    return common, np.array([a[k] for k in common], float), np.array([b[k] for k in common], float)


def paired_summary(outcomes_a, outcomes_b) -> dict:
    """Two arms on the same episodes, runs paired by training seed (``(runs, episodes)`` 0/1 arrays of one shape):
    McNemar's counts and exact one-sided p (a better than b), each arm's two-level bootstrap interval and the
    paired interval of the difference a - b."""
    return {**mcnemar(outcomes_a, outcomes_b), "a": bootstrap_interval(outcomes_a), "b": bootstrap_interval(outcomes_b),
            "difference": bootstrap_interval(outcomes_a, paired_with=outcomes_b)}


def crossing_level(levels, success, target: float) -> float | None:
    """The smallest noise level at which a success curve (``success[i]`` at ``levels[i]``, levels increasing)
    falls to ``target``: linear interpolation between the two evaluated levels it falls between, the first level
    if the curve starts at or below ``target``, ``None`` if it never falls that low."""
    levels, success = [float(v) for v in levels], [float(v) for v in success]
    if len(levels) != len(success) or not levels:
        raise ValueError(f"crossing_level: levels ({len(levels)}) and success ({len(success)}) are invalid: allowed: "
                         "two non-empty sequences of one length")
    if any(b <= a for a, b in zip(levels, levels[1:])):
        raise ValueError(f"crossing_level: levels={levels} is invalid: allowed: increasing levels")
    if success[0] <= target:
        return levels[0]
    for (x0, y0), (x1, y1) in zip(zip(levels, success), zip(levels[1:], success[1:])):
        if y1 <= target:
            return x0 + (y0 - target) / (y0 - y1) * (x1 - x0)
    return None
