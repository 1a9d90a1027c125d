"""The paper's comparative experiment: seeded, deterministic success per object, and loading a trained policy.

- ``evaluate`` runs episodes on seeds ``seed .. seed + n_trials - 1`` per object through ``rollout.rollout``
  (the same seeds give the same table, exactly); ``success_rates`` is its mean per object;
- ``load_policy`` loads a checkpoint as a policy and refuses an env whose observation does not match it;
- ``success_table``: rates with Wilson intervals (``statistics``).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from tactile_tutorial.grasp_env import TactileGraspEnv
from tactile_tutorial.rollout import as_policy, rollout
from tactile_tutorial.runs import stats_path
from tactile_tutorial.statistics import wilson_interval

PAPER_TABLE = {
    "touch": {"column": 0.95, "capsule": 0.96, "ellipsoid": 0.92, "sphere": 0.93},
    "no_touch": {"column": 0.87, "capsule": 0.88, "ellipsoid": 0.89, "sphere": 0.82},
}
"""the paper's Table I: success rates with and without tactile feedback."""


def evaluate(policy, env: TactileGraspEnv, objects, n_trials: int = 100, seed: int = 0,
             stagger: int = 0) -> dict[str, list[bool]]:
    """Success of ``policy`` per object on seeds ``seed .. seed + n_trials - 1`` (object i's shifted by
    ``i * stagger``: validation uses it, so its objects do not share pose errors)."""
    policy = as_policy(policy)
    return {name: [bool(rollout(env, policy, s, {"object": name})["info"]["is_success"])
                   for s in range(seed + i * stagger, seed + i * stagger + n_trials)]
            for i, name in enumerate(objects)}


def success_rates(policy, env: TactileGraspEnv, objects, n_trials: int = 100, seed: int = 0,
                  stagger: int = 0) -> dict[str, float]:
    """Mean success per object of ``evaluate``."""
    return {name: float(np.mean(wins)) for name, wins in evaluate(policy, env, objects, n_trials, seed,
                                                                   stagger).items()}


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


class LearnedPolicy:
    """A trained SB3 model plus the observation statistics it was trained with, as a policy on raw env
    observations: ``policy(obs, env) -> action`` (deterministic)."""

    def __init__(self, model, vecnorm=None):
        self.model, self.vecnorm = model, vecnorm
        self.observation_space = model.observation_space

    def predict(self, obs, deterministic=True):
        if self.vecnorm is not None and self.vecnorm.norm_obs:
            obs = self.vecnorm.normalize_obs(obs)
        return self.model.predict(obs, deterministic=deterministic)

    def __call__(self, obs, env=None):
        return self.predict(obs, deterministic=True)[0]


class ObservationMismatch(ValueError):
    """A checkpoint was loaded into an env whose observation it was not trained on."""


def load_policy(checkpoint: str | Path, env: TactileGraspEnv) -> LearnedPolicy:
    """Load an SB3 PPO checkpoint for ``env``; a wrong arm raises ``ObservationMismatch`` naming both shapes.

    If the run normalised its observations, the policy applies the saved statistics, so it takes the env's
    raw observations either way.
    """
    from tactile_tutorial.extras import require

    PPO = require("stable_baselines3", purpose="loading a trained policy").PPO
    path = Path(checkpoint)
    if not path.exists():
        raise FileNotFoundError(f"checkpoint={str(path)!r} does not exist")
    model = PPO.load(path, device="cpu")
    want, got = model.observation_space.shape, env.observation_space.shape
    if want != got:
        shared = env.unwrapped.observation_spec.size_without_touch()
        arm = "no-touch" if want == (shared,) else "touch"  # both arms observe `shared`; touch adds to it
        raise ObservationMismatch(
            f"checkpoint {path.name} expects observations of shape {want} ({arm} arm) but the env gives "
            f"{got} (touch={env.unwrapped.touch}); load it into TactileGraspEnv(touch={arm == 'touch'}) with the "
            "same pads and stride, or pick the other arm's checkpoint")
    stats = stats_path(path)  # a run trained on normalised observations saved their statistics beside it
    vecnorm = None
    if stats.exists():
        import pickle

        with open(stats, "rb") as f:
            vecnorm = pickle.load(f)
    return LearnedPolicy(model, vecnorm if vecnorm is not None and vecnorm.norm_obs else None)
