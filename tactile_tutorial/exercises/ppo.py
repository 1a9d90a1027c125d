"""Notebook 07 (PPO training): read a run's logs, average them over seeds, locate the paper's three training
phases, and the exercise's checker (PPO's clipped surrogate objective).

A run folder is what ``tactile_tutorial.training.train`` writes: ``episodes.csv`` (one row per training
episode), ``validation.csv`` (deterministic success on validation seeds at each checkpoint), ``progress.csv``
(SB3's log, one row per PPO update) and ``state.json``.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from tactile_tutorial.exercises._check import _check_cases, _scalar_judgement
from tactile_tutorial.exercises.reward import TERMS

NOT_TERMS = ("step", "object", "return", "is_success", "physics_error")
"""the columns of ``episodes.csv`` that are not reward terms."""


# --------------------------------------------------------------------------------------------- the logs
def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """A CSV file as ``{column: array}``: numeric columns as floats (empty cells NaN), the rest as strings."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for key in (rows[0] if rows else {}):
        values = [r[key] for r in rows]
        try:
            out[key] = np.array([float(v) if v != "" else np.nan for v in values])
        except ValueError:
            out[key] = np.array(values)
    return out


def load_run(run_dir: str | Path) -> dict:
    """``{"episodes", "validation", "progress": {column: array} or None, "state": dict or None, "name"}``."""
    run_dir = Path(run_dir)
    out = {"name": run_dir.name, "dir": run_dir}
    for key in ("episodes", "validation", "progress"):
        path = run_dir / f"{key}.csv"
        out[key] = read_csv(path) if path.exists() and path.stat().st_size else None
    state = run_dir / "state.json"
    out["state"] = json.loads(state.read_text()) if state.exists() else None
    return out


def find_runs(root: str | Path) -> dict[str, list[Path]]:
    """``{"touch": [...], "no_touch": [...]}``: the run folders ``<arm>_seed<k>`` under ``root`` that hold
    an ``episodes.csv``, sorted by seed."""
    root = Path(root)
    runs = {}
    for arm in ("touch", "no_touch"):
        found = [p for p in root.glob(f"{arm}_seed*") if (p / "episodes.csv").exists()]
        runs[arm] = sorted(found, key=lambda p: int(p.name.rsplit("seed", 1)[1]))
    return runs


def binned(steps, values, width: int = 4096, until: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``values`` in bins of ``width`` env steps (by default one PPO update of the shipped config,
    8 envs x 512 steps); returns the bin centres and the means (NaN for an empty bin), up to ``until``."""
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
    x = np.asarray(x, dtype=float)
    ok = np.isfinite(x)
    kernel = np.ones(n)
    num = np.convolve(np.where(ok, x, 0.0), kernel, mode="same")
    den = np.convolve(ok.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore"):
        return np.where(den > 0, num / np.maximum(den, 1), np.nan)


def seed_curves(runs: list[dict], column: str = "return", width: int = 4096, source: str = "episodes"):
    """Each run's binned ``column`` on a common grid up to the longest run (NaN where a shorter run, e.g. one
    still training, has no data): ``(grid, (n_runs, n_bins))``."""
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


def is_complete(run: dict) -> bool:
    """True when the run reached its ``total_steps`` (its ``state.json`` says so)."""
    state = run["state"]
    return bool(state) and state["steps"] >= state["config"]["total_steps"]


# --------------------------------------------------------------------------------------------- phases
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


# --------------------------------------------------------------------------------------------- exercise
def clipped_surrogate_reference(ratio, advantage, clip_range: float = 0.2) -> float:
    """PPO's clipped surrogate objective (to be *maximised*), the mean over the samples of
    ``min(r A, clip(r, 1 - eps, 1 + eps) A)``; ``ratio`` r = pi_new(a|s) / pi_old(a|s)."""
    r, a = np.asarray(ratio, dtype=float), np.asarray(advantage, dtype=float)
    return float(np.mean(np.minimum(r * a, np.clip(r, 1 - clip_range, 1 + clip_range) * a)))


def _sb3_loss(ratio, advantage, clip_range):
    """The policy loss exactly as stable-baselines3's PPO.train writes it (torch): minus the surrogate."""
    import torch

    r = torch.as_tensor(np.asarray(ratio, dtype=float))
    a = torch.as_tensor(np.asarray(advantage, dtype=float))
    loss_1 = a * r
    loss_2 = a * torch.clamp(r, 1 - clip_range, 1 + clip_range)
    return float(-torch.min(loss_1, loss_2).mean())


def _surrogate_cases():
    rng = np.random.default_rng(7)
    return {
        "ratios inside the clip range, positive advantages": ([0.9, 1.0, 1.1], [1.0, 2.0, 0.5], 0.2),
        "a large ratio with a positive advantage (clipped at 1 + eps)": ([1.5], [2.0], 0.2),
        "a small ratio with a positive advantage (not clipped: min keeps r A)": ([0.5], [2.0], 0.2),
        "a small ratio with a negative advantage (clipped at 1 - eps)": ([0.5], [-1.0], 0.2),
        "a large ratio with a negative advantage (not clipped: min keeps r A)": ([1.6], [-1.0], 0.2),
        "clip_range 0.1": ([0.7, 1.05, 1.3], [1.0, -1.0, 1.0], 0.1),
        "random ratios and advantages, eps 0.2": (np.exp(rng.normal(0, 0.3, 64)), rng.normal(0, 1, 64), 0.2),
    }


def check_clipped_surrogate(fn) -> bool:
    """Check ``fn(ratio, advantage, clip_range) -> float`` (the mean clipped surrogate) on cases that each
    catch one mistake, against the reference and against stable-baselines3's own formula."""
    cases = _surrogate_cases()
    for r, a, eps in cases.values():
        assert np.isclose(clipped_surrogate_reference(r, a, eps), -_sb3_loss(r, a, eps), rtol=1e-12, atol=1e-12)

    hints = (("not clipped", " (take the min of r A and clip(r) A: the clip only ever removes an incentive)"),
             ("clipped at", " (clip the ratio to [1 - eps, 1 + eps] before multiplying by A)"))

    def judge(name, args, got):
        return _scalar_judgement(name, got, clipped_surrogate_reference(*args), hints,
                                 not_a_number_hint=" (return the mean over the samples, a single number)")

    return _check_cases("clipped_surrogate", cases,
                        lambda r, a, eps: fn(np.array(r, dtype=float), np.array(a, dtype=float), eps), judge)
