"""The paper's comparative experiment: success over seeded trials per object, with honest statistics.

- ``load_policy`` loads a shipped checkpoint and refuses an env whose observation does not match it;
- ``evaluate`` runs deterministic episodes on seeds ``0 .. n_trials - 1`` per object (the same seeds give the
  same table, exactly);
- ``wilson_interval`` and ``compare_arms`` (pooled two-proportion z-test and Fisher's exact test).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tactile_tutorial.grasp_env import TOUCH_ONLY, TactileGraspEnv
from tactile_tutorial.training import vecnormalize_path

PAPER_TABLE = {
    "touch": {"column": 0.95, "capsule": 0.96, "ellipsoid": 0.92, "sphere": 0.93},
    "no_touch": {"column": 0.87, "capsule": 0.88, "ellipsoid": 0.89, "sphere": 0.82},
}
"""the paper's Table I: success rates with and without tactile feedback."""


class NormalizedPolicy:
    """A model plus the observation statistics it was trained with: ``predict`` on raw env observations."""

    def __init__(self, model, vecnorm=None):
        self.model, self.vecnorm = model, vecnorm
        self.observation_space = model.observation_space

    def predict(self, obs, deterministic=True):
        if self.vecnorm is not None and self.vecnorm.norm_obs:
            obs = self.vecnorm.normalize_obs(obs)
        return self.model.predict(obs, deterministic=deterministic)


class ObservationMismatch(ValueError):
    """A checkpoint was loaded into an env whose observation it was not trained on."""


def load_policy(checkpoint: str | Path, env: TactileGraspEnv):
    """Load an SB3 PPO checkpoint for ``env``; a wrong arm raises ``ObservationMismatch`` naming both shapes.

    If the run normalised its observations, the returned policy applies the saved statistics, so its
    ``predict`` takes the env's raw observations either way.
    """
    from stable_baselines3 import PPO

    path = Path(checkpoint)
    if not path.exists():
        raise FileNotFoundError(f"checkpoint={str(path)!r} does not exist")
    model = PPO.load(path, device="cpu")
    want, got = model.observation_space.shape, env.observation_space.shape
    if want != got:
        shared = sum(s.stop - s.start for name, s in env.observation_slices.items() if name not in TOUCH_ONLY)
        arm = "no-touch" if want == (shared,) else "touch"  # both arms observe `shared`; touch adds to it
        raise ObservationMismatch(
            f"checkpoint {path.name} expects observations of shape {want} ({arm} arm) but the env gives "
            f"{got} (touch={env.touch}); load it into TactileGraspEnv(touch={arm == 'touch'}) with the "
            "same pads and stride, or pick the other arm's checkpoint")
    # a run trained on normalised observations saved their statistics beside the checkpoint
    stats = vecnormalize_path(path)
    if stats.exists():
        import pickle

        with open(stats, "rb") as f:
            vecnorm = pickle.load(f)
        if vecnorm.norm_obs:
            return NormalizedPolicy(model, vecnorm)
    return model


def evaluate(model, env: TactileGraspEnv, objects, n_trials: int = 100, seed: int = 0) -> dict[str, list[bool]]:
    """Deterministic success of ``model`` per object on seeds ``seed .. seed + n_trials - 1``."""
    results = {}
    for name in objects:
        outcomes = []
        for s in range(seed, seed + n_trials):
            obs, _ = env.reset(seed=s, options={"object": name})
            done = False
            while not done:
                action, _ = model.predict(obs, deterministic=True)
                obs, _, terminated, truncated, info = env.step(action)
                done = terminated or truncated
            outcomes.append(bool(info["is_success"]))
        results[name] = outcomes
    return results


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


def success_table(results: dict[str, dict[str, list[bool]]]) -> dict[str, dict[str, dict]]:
    """``{arm: {object: {"rate", "low", "high", "n"}}}`` from ``{arm: {object: outcomes}}``."""
    table = {}
    for arm, per_object in results.items():
        table[arm] = {}
        for name, outcomes in per_object.items():
            k, n = int(np.sum(outcomes)), len(outcomes)
            low, high = wilson_interval(k, n)
            table[arm][name] = {"rate": k / n, "low": low, "high": high, "n": n}
    return table
