"""What each arm's observation holds before any RL: the decoder baseline.

At the decision point (the first step of the recenter phase) the policy must know where the object really is
to re-centre the hand. This module measures how well that correction can be decoded from what each arm
observes there (a regression fitted on one set of seeded episodes and scored on another), and how often a
simple controller that re-centres once on the decoded correction succeeds: ``decoder_baseline``.

It is a baseline, not a bound. The controller reads one observation and moves open-loop; a policy acts at every
recenter step and sees the touch change as the hand moves, so it can do better (PPO with touch beats it on
the column). What the baseline does say: a learned policy far *below* its arm's decoder has not used what its
observation holds, and the gap between the two arms' decoders is what the sensor alone offers.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_tutorial import seeds
from tactile_tutorial.checks import check_array, check_choice, check_flag, check_instance, check_number, shown
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.rollout import idle_policy, rollout
from tactile_tutorial.learn.evaluation import success_rates

MIN_FIT = 5
"""``decoder_baseline`` fits on at least this many episodes: the knn model averages 5 neighbours, and fewer
episodes than that would predict their mean whatever the observation."""


def decision_point_dataset(env: TactileGraspEnv, n_episodes: int, seed: int = 0, lag: int = 0, options=None):
    """Observations at the first recenter step and the hand correction (x, y) that would centre the grasp.

    The default motion runs with no correction up to that step, as it does for any policy that has not yet
    acted. ``lag`` > 0 takes the observation that many (uncorrected) steps later instead: does what the
    observation says about the error fade while a memoryless policy acts? ``options``: one reset-options dict
    (or None) per episode, as ``env.reset`` takes them, e.g. ``{"object": "sphere", "pose_error": [0.03, 0, 0, 0]}``
    to force an object and an error. Episode ``i`` plays seed ``seed + i``. Returns ``(X, Y, objects)``.
    """
    check_instance("decision_point_dataset: env", env, TactileGraspEnv, "a TactileGraspEnv")
    check_number("decision_point_dataset: n_episodes", n_episodes, low=1, integer=True)
    check_number("decision_point_dataset: seed", seed, low=0, integer=True)
    longest = env.schedule.total - env.schedule.start("recenter")
    check_number("decision_point_dataset: lag", lag, low=0, high=longest, integer=True)
    if options is None:
        options = [None] * n_episodes
    elif not isinstance(options, (list, tuple)) or len(options) != n_episodes:
        raise ValueError(f"decision_point_dataset: options={shown(options)} is invalid: allowed: None or a list of "
                         f"n_episodes={n_episodes} reset-options dicts (or None), one per episode")
    X, Y, names = [], [], []
    for episode, chosen in enumerate(options):
        done = rollout(env, idle_policy, seed + episode, chosen, stop_at=env.schedule.start("recenter") + lag)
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
        X, Y = check_xy("RidgeModel.fit", X, Y)
        check_number("RidgeModel.fit: ridge", ridge, low=0, low_open=True)
        mean, scale = X.mean(axis=0), X.std(axis=0) + 1e-9
        F = cls.features((X - mean) / scale)
        weights = np.linalg.solve(F.T @ F + ridge * np.eye(F.shape[1]), F.T @ Y)
        return cls(mean, scale, weights)

    def predict(self, X: np.ndarray) -> np.ndarray:
        X = check_width("RidgeModel.predict", X, len(self.mean))
        z = np.clip((np.atleast_2d(X) - self.mean) / self.scale, -10, 10)
        return self.features(z) @ self.weights


@dataclass
class NearestNeighbours:
    """k-nearest-neighbour regression on standardised observations: no assumption on the relation's shape.

    The correction is a discontinuous function of the held touch (which pad touched, and whether at its
    edge), which a quadratic misses: on the column the ridge controller re-centred 88 % of grasps and this
    one 98 % (``docs/why.md#notebook-08-the-comparative-experiment``). The absolute estimated position is left out (``columns``): it says where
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
        X, Y = check_xy("NearestNeighbours.fit", X, Y)
        check_number("NearestNeighbours.fit: k", k, low=1, high=len(X), integer=True)
        columns = np.arange(X.shape[1]) if columns is None else np.asarray(columns)
        if columns.ndim != 1 or columns.dtype.kind not in "iu" or (columns < 0).any() or (columns >= X.shape[1]).any():
            raise ValueError(f"NearestNeighbours.fit: columns={shown(columns)} is invalid: allowed: indices of X's "
                             f"{X.shape[1]} columns")
        Z = X[:, columns]
        mean, scale = Z.mean(axis=0), Z.std(axis=0)
        keep = scale > 1e-9  # constant features (the phase at the decision point) carry nothing
        columns, mean, scale = columns[keep], mean[keep], scale[keep]
        return cls((X[:, columns] - mean) / scale, np.asarray(Y), mean, scale, columns, k)

    def predict(self, X: np.ndarray) -> np.ndarray:
        if self.columns.size:
            check_width("NearestNeighbours.predict", X, int(self.columns.max()) + 1, at_least=True)
        Z = (np.atleast_2d(X)[:, self.columns] - self.mean) / self.scale
        distances = ((Z[:, None, :] - self.X[None]) ** 2).sum(axis=-1)
        nearest = np.argsort(distances, axis=1)[:, :self.k]
        return self.Y[nearest].mean(axis=1)


def check_xy(where: str, X, Y) -> tuple[np.ndarray, np.ndarray]:
    """``X`` (n, features) and ``Y`` (n, outputs), finite, the same n >= 2 rows."""
    X, Y = check_array(f"{where}: X", X, ndim=2), check_array(f"{where}: Y", Y, ndim=2)
    if len(X) != len(Y) or len(X) < 2:
        raise ValueError(f"{where}: X of shape {X.shape} and Y of shape {Y.shape} are invalid: allowed: the same "
                         "number of rows, at least 2")
    return X, Y


def check_width(where: str, X, width: int, at_least: bool = False) -> np.ndarray:
    """``X``: one observation or rows of them, ``width`` numbers each (at least ``width`` if ``at_least``)."""
    X = np.atleast_2d(check_array(f"{where}: X", X))
    if X.ndim != 2 or (X.shape[1] < width if at_least else X.shape[1] != width):
        raise ValueError(f"{where}: X of shape {X.shape} is invalid: allowed: observations of {width} numbers "
                         "(the width the model was fitted on)")
    return X


def informative_columns(env: TactileGraspEnv) -> np.ndarray:
    """Every observation index except the estimated x and y position (absolute, not an error)."""
    estimate = env.observation_slices["object_estimate"]
    return np.array([i for i in range(env.observation_space.shape[0]) if i not in (estimate.start, estimate.start + 1)])


def r_squared(Y: np.ndarray, prediction: np.ndarray) -> np.ndarray:
    """Per output column: 1 - residual variance / variance."""
    Y, prediction = check_array("r_squared: Y", Y), check_array("r_squared: prediction", prediction)
    if Y.shape != prediction.shape or Y.ndim != 2 or len(Y) < 2:
        raise ValueError(f"r_squared: Y of shape {Y.shape} and prediction of shape {prediction.shape} are invalid: "
                         "allowed: the same (n >= 2, outputs) shape")
    return 1 - ((Y - prediction) ** 2).mean(axis=0) / Y.var(axis=0)


class RecenterController:
    """Re-centre the hand on a model's prediction during the recenter phase.

    Alone (``base=None``) it makes no other correction: the decoder baseline. With ``base``, a policy
    (``policy(obs, env) -> action``, e.g. a trained PPO policy from ``evaluation.load_policy``), it plays
    ``base``'s actions everywhere and replaces only their hand x and y in the recenter phase: a learned policy
    whose one decision, how far to re-centre, a supervised decoder makes instead.
    """

    def __init__(self, model: RidgeModel, base=None):
        if not callable(getattr(model, "predict", None)):
            raise TypeError(f"RecenterController: model={shown(model)} is invalid: allowed: a fitted model with "
                            "predict(X) (RidgeModel, NearestNeighbours)")
        if base is not None and not callable(base):
            raise TypeError(f"RecenterController: base={shown(base)} is invalid: allowed: None or a policy, "
                            "policy(obs, env) -> action")
        self.model, self.base = model, base
        self._target = None

    def __call__(self, obs, env: TactileGraspEnv) -> np.ndarray:
        env = env.unwrapped
        if self.base is None:
            action = np.zeros(env.action_space.shape, dtype=np.float32)
        else:
            action = np.array(self.base(obs, env), dtype=np.float32)
        if env.phase == "recenter":
            if self._target is None or env.elapsed_steps == env.schedule.start("recenter"):
                self._target = self.model.predict(obs)[0]
            remaining = self._target - env.hand_correction[:2]
            action[:2] = np.clip(remaining / env.action_scale[:2], -1.0, 1.0)
        return action


def decoder_baseline(touch: bool, n_fit: int = 600, n_eval: int = 100, seed: int = seeds.EVALUATION,
                     model: str = "knn", **env_kwargs) -> dict:
    """Fit a decoder on ``n_fit`` episodes (seeds from ``seeds.DECODER_FIT``); score its R^2 and the success of
    a ``RecenterController`` on it, on the evaluation seeds ``seed .. seed + n_eval - 1`` per object.

    ``model`` is ``"knn"`` (``NearestNeighbours``, the default: it assumes nothing about the relation's
    shape) or ``"ridge"`` (``RidgeModel``). Returns ``{"r2": (x, y), "success": {object: rate}, "model"}``.
    """
    check_choice("decoder_baseline: model", model, ("knn", "ridge"))
    check_flag("decoder_baseline: touch", touch)
    check_number("decoder_baseline: n_fit", n_fit, low=MIN_FIT, high=len(seeds.RANGES["DECODER_FIT"]), integer=True)
    check_number("decoder_baseline: n_eval", n_eval, low=1, integer=True)
    check_number("decoder_baseline: seed", seed, low=0, integer=True)
    if seeds.overlaps("DECODER_FIT", seed, max(n_eval, 50)):
        raise ValueError(f"decoder_baseline: seed={seed} is invalid: allowed: evaluation seeds outside the fitting "
                         f"range {seeds.RANGES['DECODER_FIT']}")
    env = TactileGraspEnv(touch=touch, **env_kwargs)
    X, Y, _ = decision_point_dataset(env, n_fit, seed=seeds.DECODER_FIT)
    model = NearestNeighbours.fit(X, Y, informative_columns(env)) if model == "knn" else RidgeModel.fit(X, Y)
    X_test, Y_test, _ = decision_point_dataset(env, max(n_eval, 50), seed=seed)
    return {
        "r2": tuple(r_squared(Y_test, model.predict(X_test))),
        "success": success_rates(RecenterController(model), env, env.objects, n_eval, seed=seed),
        "model": model,
    }
