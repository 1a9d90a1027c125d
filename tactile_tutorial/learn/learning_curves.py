"""Learning curves from a run's logs: binned and averaged over seeds, the paper's three training phases, and
its convergence criterion.

Read the logs with ``runs.load_logs``; everything here works on the arrays it returns.
"""
from __future__ import annotations

import numpy as np

from tactile_tutorial.checks import check_array, check_number, shown


def check_series(where: str, steps, values, names=("steps", "values")) -> tuple[np.ndarray, np.ndarray]:
    """``steps`` (env steps, >= 0, non-decreasing) and ``values`` logged at them: 1-D, the same length."""
    steps = check_array(f"{where}: {names[0]}", steps, ndim=1, low=0, what="env steps")
    values = np.asarray(values, dtype=float) if not isinstance(values, str) else None
    if values is None or values.ndim != 1 or len(values) != len(steps):
        raise ValueError(f"{where}: {names[0]} ({len(steps)}) and {names[1]} "
                         f"({'not numbers' if values is None else values.shape}) are invalid: allowed: two 1-D "
                         "arrays of the same length")
    if len(steps) and (np.diff(steps) < 0).any():
        raise ValueError(f"{where}: {names[0]} are invalid: allowed: non-decreasing env steps (as logged)")
    return steps, values


def binned(steps, values, width: int = 4096, until: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``values`` in bins of ``width`` env steps (by default one PPO update of the shipped config,
    8 envs x 512 steps); returns the bin centres and the means (NaN for an empty bin), up to ``until``."""
    check_number("binned: width", width, low=1, integer=True)
    check_series("binned", steps, values)
    if not len(steps):
        raise ValueError("binned: steps=[] is invalid: allowed: at least one logged step")
    if until is not None:
        check_number("binned: until", until, low=1)
    steps, values = np.asarray(steps), np.asarray(values, dtype=float)
    until = int(steps.max()) if until is None else int(until)
    n = max(until // width, 1)
    index = np.minimum((steps - 1) // width, n - 1).astype(int)
    keep = steps <= n * width
    sums = np.bincount(index[keep], values[keep], minlength=n)[:n]
    counts = np.bincount(index[keep], minlength=n)[:n]
    with np.errstate(invalid="ignore"):
        means = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    return (np.arange(n) + 0.5) * width, means


def moving_average(x, n: int) -> np.ndarray:
    """Centred moving average over ``n`` points (shorter windows at the ends), NaN-aware; same length as x."""
    check_number("moving_average: n", n, low=1, integer=True)
    try:
        x = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        x = None
    if x is None or x.ndim != 1 or not len(x):
        raise ValueError(f"moving_average: x of {'non-numbers' if x is None else f'shape {x.shape}'} is invalid: "
                         "allowed: a 1-D array of at least one number (NaN allowed)")
    ok = np.isfinite(x)
    kernel = np.ones(n)
    num = np.convolve(np.where(ok, x, 0.0), kernel, mode="same")
    den = np.convolve(ok.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore"):
        return np.where(den > 0, num / np.maximum(den, 1), np.nan)


def seed_curves(runs: list[dict], column: str = "return", width: int = 4096, source: str = "episodes"):
    """Each run's binned ``column`` on a common grid up to the longest run (NaN where a shorter run, e.g. one
    still training, has no data): ``(grid, (n_runs, n_bins))``."""
    if not isinstance(runs, (list, tuple)) or not runs:
        raise ValueError(f"seed_curves: runs={shown(runs)} is invalid: allowed: a non-empty list of runs "
                         "(runs.load_logs)")
    for k, run in enumerate(runs):
        log = run.get(source) if isinstance(run, dict) else None
        if not (hasattr(log, "keys") and "step" in log and column in log and len(log["step"])):
            raise ValueError(f"seed_curves: runs[{k}]={shown(run)} is invalid: allowed: a run of runs.load_logs whose "
                             f"{source!r} log holds at least one row of 'step' and {column!r}")
    until = max(int(r[source]["step"].max()) for r in runs)
    curves = [binned(r[source]["step"], r[source][column], width, until)[1] for r in runs]
    grid = binned(runs[0][source]["step"], runs[0][source][column], width, until)[0]
    return grid, np.array(curves)


def stacked(runs: list[dict], column: str, source: str = "validation") -> tuple[np.ndarray, np.ndarray]:
    """Rows logged at the same steps in every run (validation, progress): ``(steps of the longest run,
    (n_runs, n_rows))``, NaN-padded where a run has fewer rows. Runs without that log are skipped."""
    logs = [r[source] for r in runs if r[source] is not None]
    if not logs:
        return np.array([]), np.zeros((0, 0))
    longest = max(logs, key=lambda log: len(log[column]))
    steps_key = "step" if "step" in longest else "time/total_timesteps"
    out = np.full((len(logs), len(longest[column])), np.nan)
    for k, log in enumerate(logs):
        out[k, :len(log[column])] = log[column]
    return longest[steps_key], out


def locate_phases(steps, returns, smooth: int = 200, low: float = 0.1, high: float = 0.9,
                  min_rise: float = 4.0, end_fraction: float = 0.1) -> dict:
    """The paper's three training phases on one run, by a rule on the smoothed return.

    R is the moving average of ``smooth`` consecutive episodes (as in ``converged_at``). Its *rise* is the mean
    of R over the last ``end_fraction`` of the steps minus R at the start. Then

    - **plateau**: from the first step where R reaches ``start + high * rise``;
    - **exploration**: up to the *last* step before that where R is still below ``start + low * rise``
      (oscillations that climb above the low line and fall back stay in the exploration phase);
    - **optimisation**: in between; ``fastest`` is where R rises fastest in it (slope over ``smooth``
      episodes).

    If the rise is smaller than ``min_rise`` times the noise of R (the standard deviation of single
    episode returns over sqrt(smooth)), the curve has no optimisation phase to find: ``found`` is False and
    ``reason`` says why. Returns a dict with ``found``, ``exploration_end``, ``plateau_start``,
    ``fastest``, ``start``, ``end``, ``rise``, ``noise`` (steps in env steps, returns in reward units), and
    the smoothed curve ``S``, ``R``.
    """
    check_number("locate_phases: smooth", smooth, low=1, integer=True)
    check_number("locate_phases: low", low, low=0, high=1)
    check_number("locate_phases: high", high, low=0, high=1)
    if not low < high:
        raise ValueError(f"locate_phases: low={low!r}, high={high!r} are invalid: allowed: 0 <= low < high <= 1")
    check_number("locate_phases: min_rise", min_rise, low=0)
    check_number("locate_phases: end_fraction", end_fraction, low=0, low_open=True, high=1)
    check_series("locate_phases", steps, returns, ("steps", "returns"))
    steps, returns = np.asarray(steps), np.asarray(returns, dtype=float)
    if len(returns) < 2 * smooth:
        return {"found": False, "reason": f"only {len(returns)} episodes (need {2 * smooth})"}
    R = np.convolve(returns, np.ones(smooth) / smooth, mode="valid")
    S = steps[smooth - 1:]
    tail = S >= S[-1] - end_fraction * (S[-1] - S[0])
    start, end = R[0], float(R[tail].mean())
    rise = end - start
    noise = float(np.std(returns) / np.sqrt(smooth))
    out = {"S": S, "R": R, "start": float(start), "end": end, "rise": float(rise), "noise": noise}
    if rise < min_rise * noise:
        return {**out, "found": False,
                "reason": f"the smoothed return rises by {rise:.2f}, less than {min_rise:g} x its noise "
                          f"({noise:.2f}): no optimisation phase to locate"}
    k_plateau = int(np.argmax(R >= start + high * rise))
    below = np.nonzero(R[:k_plateau + 1] < start + low * rise)[0]
    k_explore = int(below[-1]) if len(below) else 0
    slope = (R[smooth:] - R[:-smooth]) / np.maximum(S[smooth:] - S[:-smooth], 1)
    inside = np.arange(len(slope))
    inside = inside[(inside >= k_explore) & (inside + smooth <= max(k_plateau, k_explore + smooth))]
    k_fast = int(inside[np.argmax(slope[inside])] + smooth // 2) if len(inside) else k_explore
    k_fast = min(max(k_fast, k_explore), k_plateau)
    return {**out, "found": True, "reason": "", "exploration_end": int(S[k_explore]),
            "plateau_start": int(S[k_plateau]), "fastest": int(S[k_fast]),
            "fastest_slope": float(slope[inside].max()) if len(inside) else float("nan")}


def converged_at(steps: np.ndarray, returns: np.ndarray, window: int = 20_000, tolerance: float = 0.05,
                 smooth: int = 200) -> int | None:
    """The paper's convergence criterion on the smoothed episode return.

    ``max over 0 <= i <= window of |(R_{t+i} - R_t) / R_t| < tolerance``, with ``window`` >= 1k steps
    and R the moving average of ``smooth`` episodes. Returns the first step t that satisfies it, or None.
    """
    if not isinstance(window, (int, float, np.number)) or isinstance(window, bool) or not np.isfinite(window) \
            or window < 1000:
        raise ValueError(f"window={shown(window)} is invalid: allowed: >= 1000 steps (the paper's Delta >= 1k)")
    check_number("converged_at: tolerance", tolerance, low=0, low_open=True)
    check_number("converged_at: smooth", smooth, low=1, integer=True)
    check_series("converged_at", steps, returns, ("steps", "returns"))
    steps, returns = np.asarray(steps), np.asarray(returns, dtype=float)
    if len(returns) < smooth:
        return None
    R = np.convolve(returns, np.ones(smooth) / smooth, mode="valid")
    S = steps[smooth - 1:]
    for t in range(len(R)):
        later = (S >= S[t]) & (S <= S[t] + window)
        if S[-1] < S[t] + window or R[t] == 0:
            return None
        if np.max(np.abs((R[later] - R[t]) / R[t])) < tolerance:
            return int(S[t])
    return None


def convergence_margin(steps: np.ndarray, returns: np.ndarray, window: int = 20_000, smooth: int = 200) -> dict:
    """How close a run came to the paper's criterion: over every start t with a whole window after it, the
    smallest ``max over the window of |(R_{t+i} - R_t) / R_t|`` (``converged_at`` asks for it below its
    tolerance), where it happened, and R_t there. ``{"closest": nan, ...}`` when no window fits."""
    check_number("convergence_margin: smooth", smooth, low=1, integer=True)
    check_series("convergence_margin", steps, returns, ("steps", "returns"))
    steps, returns = np.asarray(steps), np.asarray(returns, dtype=float)
    best = {"closest": float("nan"), "at": None, "R": float("nan")}
    if len(returns) < smooth:
        return best
    R = np.convolve(returns, np.ones(smooth) / smooth, mode="valid")
    S = steps[smooth - 1:]
    for t in range(len(R)):
        if S[-1] < S[t] + window:
            break
        if R[t] == 0:
            continue
        later = (S >= S[t]) & (S <= S[t] + window)
        change = float(np.max(np.abs((R[later] - R[t]) / R[t])))
        if not change >= best["closest"]:   # also replaces the initial nan
            best = {"closest": change, "at": int(S[t]), "R": float(R[t])}
    return best
