"""The paper's comparative experiment: seeded, deterministic success per object, and loading a trained policy.

- ``evaluate`` runs episodes on seeds ``seed .. seed + n_trials - 1`` per object through ``rollout.rollout``
  (the same seeds give the same table, exactly); ``success_rates`` is its mean per object; ``evaluate_many``
  gives several policies the same outcomes at less cost, playing each episode's idle prefix once;
- ``load_policy`` loads a checkpoint as a policy and refuses an env whose observation does not match it;
- ``success_table``: rates with Wilson intervals (``statistics``);
- ``evaluate_errors`` on a ``pose_error_grid``: success at forced pose errors, e.g. the large errors across the
  pads where the learned grasps fail (notebook 08, ``benchmarks/pose_error_tail.py``); ``drawn_pose_errors``: the
  errors a table's seeds draw.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from tactile_tutorial import seeds
from tactile_tutorial.checks import check_array, check_flag, check_number, shown
from tactile_tutorial.extras import require
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.rollout import as_policy, idle_policy, rollout
from tactile_tutorial.learn.records import recorded_step
from tactile_tutorial.learn.runs import resolve_checkpoint
from tactile_tutorial.learn.statistics import success_cell

PAPER_TABLE = {
    "touch": {"column": 0.95, "capsule": 0.96, "ellipsoid": 0.92, "sphere": 0.93},
    "no_touch": {"column": 0.87, "capsule": 0.88, "ellipsoid": 0.89, "sphere": 0.82},
}
"""the paper's Table I: success rates with and without tactile feedback."""


def evaluate(policy, env: TactileGraspEnv, objects, n_trials: int = 100, seed: int = 0,
             stagger: int = 0) -> dict[str, list[bool]]:
    """Success of ``policy`` per object on seeds ``seed .. seed + n_trials - 1`` (object i's shifted by
    ``i * stagger``: validation uses it, so its objects do not share pose errors)."""
    return evaluate_many({"policy": policy}, env, objects, n_trials, seed, stagger)["policy"]


def evaluate_many(policies: dict, env: TactileGraspEnv, objects, n_trials: int = 100, seed: int = 0,
                  stagger: int = 0) -> dict[str, dict[str, list[bool]]]:
    """``evaluate`` for several policies on the same env and seeds, ``{name: {object: outcomes}}``, with each
    outcome exactly ``evaluate``'s. Each episode's first ``env.schedule.idle_steps`` steps (the probe and the
    release: the env ignores every action there) are played once, and every policy continues from that state
    (``rollout(start=...)``): with the shipped schedule an episode of n policies costs 13 + 23 n control steps
    instead of 36 n (``benchmarks/shared_prefix.py``). The policies must keep no memory of steps they did not see
    (none in the package does: a ``RecenterController`` renews its target at the first recenter step)."""
    if isinstance(objects, str) or not isinstance(objects, (list, tuple)):
        raise ValueError(f"objects={objects!r} is invalid: allowed: a list of object names, e.g. ['sphere']")
    if not isinstance(policies, dict) or not policies:
        raise ValueError(f"policies={shown(policies)} is invalid: allowed: a non-empty dict {{name: policy}}")
    check_number("n_trials", n_trials, low=1, integer=True)
    check_number("seed", seed, low=0, integer=True)
    check_number("stagger", stagger, low=0, integer=True)
    policies = {name: as_policy(p) for name, p in policies.items()}
    shared = len(policies) > 1 and env.unwrapped is env and env.schedule.idle_steps > 0
    outcomes = {name: {o: [] for o in objects} for name in policies}
    for i, name in enumerate(objects):
        for s in range(seed + i * stagger, seed + i * stagger + n_trials):
            start = (rollout(env, idle_policy, s, {"object": name}, stop_at=env.schedule.idle_steps, keep_state=True)
                     if shared else None)
            for label, policy in policies.items():
                out = (rollout(env, policy, start=start) if shared else rollout(env, policy, s, {"object": name}))
                outcomes[label][name].append(bool(out["info"]["is_success"]))
    return outcomes


def success_rates(policy, env: TactileGraspEnv, objects, n_trials: int = 100, seed: int = 0,
                  stagger: int = 0) -> dict[str, float]:
    """Mean success per object of ``evaluate``."""
    return {name: float(np.mean(wins)) for name, wins in evaluate(policy, env, objects, n_trials, seed,
                                                                   stagger).items()}


MAX_FORCED_ERROR = 0.1
"""the largest forced position error ``pose_error_grid`` and ``evaluate_errors`` take, per axis (m): ten times the
env's x noise, and far past the 40 mm the hand can move in the recenter phase (a yaw error may be up to pi)."""


def _check_object(env: TactileGraspEnv, object: str) -> None:
    if object not in env.unwrapped.objects:
        raise ValueError(f"object={shown(object)} is invalid: allowed: one of this env's {env.unwrapped.objects}")


def pose_error_grid(levels, per_level: int, spread: float = 0.003, seed: int = 12) -> np.ndarray:
    """Forced pose errors (x, y, z, yaw) for ``evaluate_errors``: at each ``levels`` value (m) of the error across
    the pads (x), ``per_level`` errors at +x, then ``per_level`` at -x; y and z drawn from N(0, ``spread``) (the
    env's default noise on those axes) by a generator seeded with ``seed``, no yaw error. Shape
    ``(len(levels), 2, per_level, 4)``."""
    grid_levels = check_array("levels", levels)
    if (grid_levels.ndim != 1 or not len(grid_levels) or not np.isfinite(grid_levels).all() or (grid_levels < 0).any()
            or (grid_levels > MAX_FORCED_ERROR).any()):
        raise ValueError(f"levels={shown(levels)} is invalid: allowed: a list of |x| errors >= 0 and <= "
                         f"{MAX_FORCED_ERROR:g} (m), e.g. [0.018, 0.024, 0.030]")
    check_number("per_level", per_level, low=1, integer=True)
    check_number("spread", spread, low=0, high=MAX_FORCED_ERROR)
    check_number("seed", seed, low=0, integer=True)
    rng = np.random.default_rng(seed)
    grid = np.zeros((len(grid_levels), 2, per_level, 4))
    for i, level in enumerate(grid_levels):
        for j, sign in enumerate((1.0, -1.0)):
            for k in range(per_level):
                grid[i, j, k, :3] = (sign * level, *rng.normal(0.0, spread, 2))
    return grid


def drawn_pose_errors(env: TactileGraspEnv, object: str, first_seed: int, count: int) -> np.ndarray:
    """The pose errors (estimate minus truth: x, y, z, yaw) that seeds ``first_seed .. first_seed + count - 1`` draw
    for ``object`` (``reset(seed=s)``; no episode is played), ``(count, 4)``: e.g. how many of a table's seeds lie
    in the tail of the error across the pads."""
    _check_object(env, object)
    check_number("first_seed", first_seed, low=0, integer=True)
    check_number("count", count, low=1, integer=True)
    drawn = []
    for s in range(first_seed, first_seed + count):
        env.reset(seed=s, options={"object": object})
        drawn.append(env.unwrapped.true_pose_error())
    return np.array(drawn)


def evaluate_errors(policy, env: TactileGraspEnv, object: str, errors, seed: int = seeds.EXPERIMENTS + 800_000,
                    probe_force: bool = False):
    """Success of ``policy`` on ``object`` with each pose error of ``errors`` (``(..., 4)``, e.g.
    ``pose_error_grid``) forced at reset, on seeds ``seed, seed + 1, ..`` (a seed places the object; the error is
    forced). Returns a bool array of ``errors.shape[:-1]``; with ``probe_force``, also the pads' summed force (N)
    after the probe's last step: the reading the env holds for the policy."""
    forced = check_array("errors", errors)
    if (forced.ndim < 1 or forced.shape[-1] != 4 or not forced.size or not np.isfinite(forced).all()
            or (np.abs(forced[..., :3]) > MAX_FORCED_ERROR).any() or (np.abs(forced[..., 3]) > np.pi).any()):
        raise ValueError(f"errors of shape {forced.shape} is invalid: allowed: at least one finite pose error (x, y, "
                         f"z within +/- {MAX_FORCED_ERROR:g} m, yaw within +/- pi), shape (..., 4), e.g. "
                         "pose_error_grid(...)")
    _check_object(env, object)
    check_number("seed", seed, low=0, integer=True)
    policy = as_policy(policy)
    held = env.unwrapped.schedule.end("probe")     # forces[k] is the state after k steps: the env holds this one
    wins, forces = [], []
    for i, error in enumerate(forced.reshape(-1, 4)):
        out = rollout(env, policy, seed + i, {"object": object, "pose_error": error.tolist()},
                      record=["forces"] if probe_force else ())
        wins.append(bool(out["info"]["is_success"]))
        if probe_force:
            forces.append(float(out["forces"][held].sum()))
    wins = np.array(wins).reshape(forced.shape[:-1])
    return (wins, np.array(forces).reshape(forced.shape[:-1])) if probe_force else wins


def success_table(results: dict[str, dict[str, list[bool]]]) -> dict[str, dict[str, dict]]:
    """``{arm: {object: {"rate", "low", "high", "n"}}}`` from ``{arm: {object: outcomes}}``."""
    table = {}
    for arm, per_object in results.items():
        table[arm] = {}
        for name, outcomes in per_object.items():
            table[arm][name] = success_cell(int(np.sum(outcomes)), len(outcomes), rate="rate")
    return table


class LearnedPolicy:
    """A trained SB3 policy plus the observation statistics it was trained with (a ``checkpoints.Normalization``
    or None), as a policy on raw env observations: ``policy(obs, env) -> action`` (deterministic)."""

    def __init__(self, model, normalization=None):
        self.model = model
        self.normalization = normalization if normalization is not None and normalization.norm_obs else None
        self.observation_space = model.observation_space

    def predict(self, obs, deterministic=True):
        if self.normalization is not None:
            obs = self.normalization.normalize_obs(obs)
        return self.model.predict(obs, deterministic=deterministic)

    def __call__(self, obs, env=None):
        """The deterministic action for an observation (or a batch of them): ``predict(obs, deterministic=True)[0]``,
        bit for bit (``tests/test_shipped_runs.py``), without SB3's ``predict`` wrapping: the actor's mean, clipped
        to the action space, 2.7-2.8x cheaper a call (``benchmarks/policy_call.py``)."""
        import torch

        want = tuple(self.observation_space.shape)
        allowed = f"allowed: an observation of shape {want} (or a batch of them, (n, {', '.join(map(str, want))}))"
        try:
            obs = np.asarray(obs, dtype=np.float32)
        except (TypeError, ValueError):
            raise ValueError(f"obs={shown(obs)} is invalid: {allowed}") from None
        if obs.shape != want and obs.shape[1:] != want:
            raise ValueError(f"obs of shape {obs.shape} is invalid: {allowed}")
        if self.normalization is not None:
            obs = self.normalization.normalize_obs(obs)
        policy, space = self.model, self.model.action_space
        with torch.no_grad():
            features = policy.extract_features(torch.as_tensor(obs).reshape(-1, *want))
            mean = policy.action_net(policy.mlp_extractor.forward_actor(features)).numpy()
        shape = space.shape if obs.shape == want else (len(obs), *space.shape)
        return np.clip(mean.reshape(shape), space.low, space.high)


class ObservationMismatch(ValueError):
    """A checkpoint was loaded into an env whose observation it was not trained on."""


class PhysicsMismatch(ValueError):
    """A checkpoint was loaded into an env whose physics step is not the one it was trained at."""


def load_policy(checkpoint: str | Path, env: TactileGraspEnv, expected_digest: str | None = None,
                other_physics: bool = False) -> LearnedPolicy:
    """A trained policy for ``env`` from a checkpoint folder (or a run folder: its best checkpoint).

    Safe by construction: the checkpoint's files are checked against its manifest (and the manifest against
    ``expected_digest``, a model card's ``sha256``, when given) before anything is read; the policy is rebuilt
    from the run's config and only its weights are loaded (``torch.load(weights_only=True)``); the
    normalisation statistics are arrays (``np.load(allow_pickle=False)``). Nothing is unpickled, so a file from
    someone else cannot run code. A wrong arm raises ``ObservationMismatch`` naming both shapes; an env whose
    physics step (``HandConfig.timestep``, ``frame_skip``) is not the one the run trained at raises
    ``PhysicsMismatch`` (a run recorded without one trained at 2 ms x 20), unless ``other_physics=True``: build the
    env with ``records.run_env_kwargs(config)`` from the run's ``state.json``, or say that another step is meant.
    """
    from tactile_tutorial.learn import checkpoints

    sb3 = require("stable_baselines3", purpose="loading a trained policy")     # first: the extra it needs
    gym_spaces = require("gymnasium").spaces
    if not isinstance(getattr(env, "unwrapped", None), TactileGraspEnv):
        raise TypeError(f"load_policy: env={shown(env)} is invalid: allowed: a TactileGraspEnv (or a wrapper of one) "
                        "to check the checkpoint's observation and physics step against")
    if expected_digest is not None and not (isinstance(expected_digest, str) and len(expected_digest) == 64
                                            and set(expected_digest) <= set("0123456789abcdef")):
        raise ValueError(f"load_policy: expected_digest={shown(expected_digest)} is invalid: allowed: None or a "
                         "sha256 digest, 64 hex digits (a model card's 'sha256')")
    check_flag("load_policy: other_physics", other_physics)
    path = resolve_checkpoint(checkpoint)
    if path.suffix == ".zip":
        raise checkpoints.CheckpointError(
            f"checkpoint={str(path)!r} is an SB3 .zip, which unpickles code on load: tactile_tutorial no longer reads "
            "them; convert a run you trust with `python -m tactile_tutorial convert RUN_FOLDER`")
    saved = checkpoints.read(path, expected_digest)
    manifest = saved["manifest"]
    want, got = tuple(manifest["observation_shape"]), env.observation_space.shape
    if want != got:
        shared = env.unwrapped.observation_spec.size_without_touch()
        arm = "no-touch" if want == (shared,) else "touch"  # both arms observe `shared`; touch adds to it
        if (arm == "touch") == bool(env.unwrapped.touch):
            fix = ("the env is that arm already, so its observation's layout differs from the checkpoint's: its "
                   "slices, pads or stride changed since it was trained (build the env with the run's own "
                   "env arguments, from its state.json)")
        else:
            fix = (f"load it into TactileGraspEnv(touch={arm == 'touch'}) with the same pads and stride, or pick the "
                   "other arm's checkpoint")
        raise ObservationMismatch(
            f"checkpoint {path.name} expects observations of shape {want} ({arm} arm) but the env gives "
            f"{got} (touch={env.unwrapped.touch}); {fix}")
    config = manifest["config"]
    trained = recorded_step(config)
    meets = {"timestep": float(env.unwrapped.hand_config.timestep), "frame_skip": int(env.unwrapped.frame_skip)}
    if not other_physics and (abs(trained["timestep"] - meets["timestep"]) > 1e-12
                              or trained["frame_skip"] != meets["frame_skip"]):
        raise PhysicsMismatch(
            f"checkpoint {path.name} was trained at a {1000 * trained['timestep']:g} ms step x {trained['frame_skip']} "
            f"substeps, but the env steps {1000 * meets['timestep']:g} ms x {meets['frame_skip']}; build the env with "
            f"hand={{'timestep': {trained['timestep']:g}}}, frame_skip={trained['frame_skip']} (records.run_env_kwargs "
            "of the run's config does it), or pass other_physics=True to evaluate it at another step on purpose")
    policy = sb3.common.policies.ActorCriticPolicy(
        gym_spaces.Box(-np.inf, np.inf, want, np.float32), gym_spaces.Box(-1.0, 1.0, tuple(manifest["action_shape"]),
                                                                          np.float32),
        lambda _: 0.0, net_arch=list(config["net_arch"]), log_std_init=config["log_std_init"])
    try:
        policy.load_state_dict(saved["policy"])
    except RuntimeError as exc:
        raise checkpoints.CheckpointError(f"{path / checkpoints.POLICY} does not fit the policy its manifest "
                                          f"describes ({exc})") from None
    policy.set_training_mode(False)
    return LearnedPolicy(policy, saved["normalization"])
