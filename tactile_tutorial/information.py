"""What each arm's observation is worth before any RL: the information bound.

At the decision point (the first step of the recenter phase) the policy must know where the object really is
to re-centre the hand. This module measures how well that correction can be recovered from what each arm
observes there (a regression fitted on one set of seeded episodes and scored on another), and how often a
simple controller that re-centres on the prediction succeeds. The gap between the arms is what touch is worth
in this task; a learned policy of either arm should reach at least its arm's bound.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_tutorial.evaluation import success_rates
from tactile_tutorial.grasp_env import TactileGraspEnv
from tactile_tutorial.rollout import rollout


def zero_policy(obs, env) -> np.ndarray:
    """No correction (the default motion alone), as any policy that has not yet acted."""
    return np.zeros(env.action_space.shape, np.float32)


def decision_point_dataset(env: TactileGraspEnv, n_episodes: int, seed: int = 0, lag: int = 0):
    """Observations at the first recenter step and the hand correction (x, y) that would centre the grasp.

    The default motion runs with no correction up to that step, as it does for any policy that has not yet
    acted. ``lag`` > 0 takes the observation that many (uncorrected) steps later instead: does what the
    observation says about the error fade while a memoryless policy acts? Returns ``(X, Y, objects)``.
    """
    X, Y, names = [], [], []
    for episode in range(n_episodes):
        done = rollout(env, zero_policy, seed + episode, stop_at=env.schedule.start("recenter") + lag)
        X.append(done["observation"])
        Y.append(env.grasp_correction_to_truth()[:2])
        names.append(done["info"]["object"])
    return np.asarray(X, dtype=float), np.asarray(Y), names


@dataclass
class RidgeModel:
    """Quadratic-feature ridge regression on standardised observations: small, fast and deterministic."""

    mean: np.ndarray
    scale: np.ndarray
    weights: np.ndarray

    @staticmethod
    def features(z: np.ndarray) -> np.ndarray:
        return np.concatenate([z, z**2, np.ones((len(z), 1))], axis=1)

    @classmethod
    def fit(cls, X: np.ndarray, Y: np.ndarray, ridge: float = 1.0) -> "RidgeModel":
        mean, scale = X.mean(axis=0), X.std(axis=0) + 1e-9
        F = cls.features((X - mean) / scale)
        weights = np.linalg.solve(F.T @ F + ridge * np.eye(F.shape[1]), F.T @ Y)
        return cls(mean, scale, weights)

    def predict(self, X: np.ndarray) -> np.ndarray:
        z = np.clip((np.atleast_2d(X) - self.mean) / self.scale, -10, 10)
        return self.features(z) @ self.weights


@dataclass
class NearestNeighbours:
    """k-nearest-neighbour regression on standardised observations: no assumption on the relation's shape.

    The correction is a discontinuous function of the held touch (which pad touched, and whether at its
    edge), which a quadratic misses: on the column the ridge controller re-centred 88 % of grasps and this
    one 98 % (``docs/notes.md``). The absolute estimated position is left out (``columns``): it says where
    the object is believed to be, nothing about the error, and would dominate the distances.
    """

    X: np.ndarray
    Y: np.ndarray
    mean: np.ndarray
    scale: np.ndarray
    columns: np.ndarray
    k: int = 5

    @classmethod
    def fit(cls, X: np.ndarray, Y: np.ndarray, columns: np.ndarray | None = None, k: int = 5):
        columns = np.arange(X.shape[1]) if columns is None else np.asarray(columns)
        Z = X[:, columns]
        mean, scale = Z.mean(axis=0), Z.std(axis=0)
        keep = scale > 1e-9  # constant features (the phase at the decision point) carry nothing
        columns, mean, scale = columns[keep], mean[keep], scale[keep]
        return cls((X[:, columns] - mean) / scale, np.asarray(Y), mean, scale, columns, k)

    def predict(self, X: np.ndarray) -> np.ndarray:
        Z = (np.atleast_2d(X)[:, self.columns] - self.mean) / self.scale
        distances = ((Z[:, None, :] - self.X[None]) ** 2).sum(axis=-1)
        nearest = np.argsort(distances, axis=1)[:, :self.k]
        return self.Y[nearest].mean(axis=1)


def informative_columns(env: TactileGraspEnv) -> np.ndarray:
    """Every observation index except the estimated x and y position (absolute, not an error)."""
    estimate = env.observation_slices["object_estimate"]
    return np.array([i for i in range(env.observation_space.shape[0]) if i not in (estimate.start, estimate.start + 1)])


def r_squared(Y: np.ndarray, prediction: np.ndarray) -> np.ndarray:
    """Per output column: 1 - residual variance / variance."""
    return 1 - ((Y - prediction) ** 2).mean(axis=0) / Y.var(axis=0)


class RecenterController:
    """Re-centre the hand on a model's prediction during the recenter phase; no other correction."""

    def __init__(self, model: RidgeModel):
        self.model = model
        self._target = None

    def __call__(self, obs, env: TactileGraspEnv) -> np.ndarray:
        env = env.unwrapped
        action = np.zeros(env.action_space.shape, dtype=np.float32)
        if env.phase == "recenter":
            if self._target is None or env.elapsed_steps == env.schedule.start("recenter"):
                self._target = self.model.predict(obs)[0]
            remaining = self._target - env.hand_correction[:2]
            action[:2] = np.clip(remaining / env.action_scale[:2], -1.0, 1.0)
        return action


def information_bound(touch: bool, n_fit: int = 600, n_eval: int = 100, seed: int = 0, model: str = "knn",
                      **env_kwargs) -> dict:
    """Fit on ``n_fit`` episodes (seeds from ``seed + 10**6``), score R^2 and controller success on others.

    ``model`` is ``"knn"`` (``NearestNeighbours``, the default: it assumes nothing about the relation's
    shape) or ``"ridge"`` (``RidgeModel``). Returns ``{"r2": (x, y), "success": {object: rate}, "model"}``.
    The fitting seeds are disjoint from the evaluation seeds ``seed .. seed + n_eval - 1`` used everywhere
    else.
    """
    if model not in ("knn", "ridge"):
        raise ValueError(f"model={model!r} is invalid: allowed: 'knn' or 'ridge'")
    env = TactileGraspEnv(touch=touch, **env_kwargs)
    X, Y, _ = decision_point_dataset(env, n_fit, seed=seed + 10**6)
    model = NearestNeighbours.fit(X, Y, informative_columns(env)) if model == "knn" else RidgeModel.fit(X, Y)
    X_test, Y_test, _ = decision_point_dataset(env, max(n_eval, 50), seed=seed)
    return {
        "r2": tuple(r_squared(Y_test, model.predict(X_test))),
        "success": success_rates(RecenterController(model), env, env.objects, n_eval, seed=seed),
        "model": model,
    }
