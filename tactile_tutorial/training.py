"""PPO with and without touch (stable-baselines3), sized for a 2-core laptop CPU.

``train(TrainConfig(touch=True, seed=0), "runs/touch_seed0")`` trains one arm and writes into its folder:

- ``checkpoint.zip`` + ``vecnormalize.pkl`` + ``state.json``: the latest periodic checkpoint, written
  atomically (temporary file, then rename); ``train`` resumes from it after an interruption;
- ``best.zip`` (+ ``best_vecnormalize.pkl``): the checkpoint with the best success on *validation* seeds,
  which are disjoint from the evaluation seeds;
- ``episodes.csv``: one row per training episode (step, object, return, is_success, every reward term);
- ``progress.csv`` and TensorBoard events (``events.out.tfevents.*``): SB3's own log plus success and
  reward-term means;
- ``validation.csv``: validation success at each checkpoint.

Every hyper-parameter is a ``TrainConfig`` field with the reason for its value.
"""
from __future__ import annotations

import csv
import dataclasses
import json
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tactile_tutorial.grasp_env import PAPER_OBJECTS, TactileGraspEnv

VALIDATION_SEED = 50_000
"""validation episodes use seeds from here on; evaluation uses 0..n-1, training envs 10**6 + ..."""


@dataclass(frozen=True)
class TrainConfig:
    touch: bool = True
    """the arm: observe the taxels (True) or not (False); everything else is shared."""
    seed: int = 0
    """seeds PPO, the policy's initial weights and every training env."""
    total_steps: int = 250_000
    """environment steps (rounded up to whole rollouts: 253,952): a run takes under 10 minutes here with two
    side by side; at 300k the touch arm's best checkpoint came at 150k-200k and the no-touch arm gained one
    validation episode in 100 after 250k (docs/notes.md)."""
    objects: tuple[str, ...] = PAPER_OBJECTS
    """objects sampled per episode during training."""
    n_envs: int = 8
    """DummyVecEnv size: batches policy inference; SubprocVecEnv never paid on 2 cores."""
    n_steps: int = 512
    """rollout length per env: 8 x 512 = 4,096 steps (~114 36-step episodes) per update."""
    batch_size: int = 512
    """minibatch size; large batches keep SB3's per-batch overhead (~1.5 ms) small."""
    n_epochs: int = 8
    """passes over each rollout."""
    learning_rate: float = 3e-4
    """initial Adam step size, decayed linearly to 0 (stabilises the end of training)."""
    gamma: float = 0.99
    """discount: an episode is 36 steps, so the success bonus is worth ~0.70 of itself at the first step."""
    gae_lambda: float = 0.95
    """GAE bias/variance trade-off (SB3 default)."""
    clip_range: float = 0.2
    """PPO's clipping of the probability ratio (SB3 default)."""
    ent_coef: float = 0.0
    """no entropy bonus: the prototype's no-touch arm did worse with 0.005."""
    log_std_init: float = -1.0
    """initial action noise std ~0.37: full-scale noise jerks the hand off the object before it learns."""
    net_arch: tuple[int, ...] = (128, 128)
    """policy and value MLP widths."""
    normalize_reward: bool = True
    """VecNormalize on rewards only; observations are already of order one (log taxel readings, metres)."""
    checkpoint_every: int = 50_000
    """steps between periodic checkpoints (and validation)."""
    n_validation: int = 25
    """validation episodes per object at each checkpoint, on seeds VALIDATION_SEED + i."""
    env_kwargs: dict = field(default_factory=dict)
    """extra TactileGraspEnv arguments (noise, phase lengths, ...), the same for both arms."""
    train_noise_scale: float = 1.5
    """training envs draw pose errors this many times wider than the env's (validation and evaluation do
    not): at 1.0 errors beyond 2 sigma are 5 % of the episodes, and the policies re-centred only ~60 % of
    them (every sphere failure of the touch arm); at 1.5 (with the held finger joints) touch seed 0 went from
    91 % to 97 % on the sphere, and no touch from 39 % to 49 % on the column (docs/notes.md)."""
    normalize_observation: bool = False
    """VecNormalize on observations too (running mean and std, saved beside each checkpoint)."""

    def __post_init__(self):
        for name in ("total_steps", "n_envs", "n_steps", "batch_size", "n_epochs", "checkpoint_every"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"TrainConfig.{name}={value!r} is invalid: allowed: an integer >= 1")
        if not np.isfinite(self.train_noise_scale) or self.train_noise_scale <= 0:
            raise ValueError(f"TrainConfig.train_noise_scale={self.train_noise_scale!r} is invalid: allowed: > 0")
        if self.n_validation < 0:
            raise ValueError(f"TrainConfig.n_validation={self.n_validation!r} is invalid: allowed: >= 0")

    def to_json(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


ARM_TUNING: dict[bool, dict] = {True: {}, False: {"normalize_observation": True}}
"""each arm's own changes to ``TrainConfig`` (``reproduce`` trains with them), chosen on validation seeds
(``docs/notes.md``); both arms share everything else. The no-touch arm reads the pose error from finger
joint angles that vary by a few hundredths of a radian: with its observation normalised, its seed-0
validation success at 100k steps rose from 0.66 to 0.97, and its test success from 47/98/82/46/99 % to
90/99/93/94/100 % (3 seeds). The touch arm's taxel features are of order one; it reaches 96-100 % without."""


def arm_name(touch: bool) -> str:
    return "touch" if touch else "no_touch"


def run_name(touch: bool, seed: int) -> str:
    """Folder name of one run, as ``reproduce`` lays them out: ``touch_seed0``, ``no_touch_seed2``."""
    return f"{arm_name(touch)}_seed{seed}"


def make_env(config: TrainConfig, index: int = 0):
    """Factory for one training env (a named function, not a lambda, so checkpoints pickle cleanly)."""
    from stable_baselines3.common.monitor import Monitor

    def _init():
        base = TactileGraspEnv(object=list(config.objects), touch=config.touch, **config.env_kwargs)
        base.pose_noise = config.train_noise_scale * base.pose_noise   # training envs only (see the field)
        base.yaw_noise = config.train_noise_scale * base.yaw_noise
        env = Monitor(base, info_keywords=("is_success",))
        env.reset(seed=10**6 + 1000 * config.seed + index)
        return env

    return _init


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file and a rename: readers never see half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def vecnormalize_path(checkpoint: Path) -> Path:
    """Where a checkpoint's VecNormalize statistics live: ``vecnormalize.pkl`` beside ``checkpoint.zip``,
    ``NAME_vecnormalize.pkl`` beside ``NAME.zip`` (``checkpoint`` may be given with or without ``.zip``)."""
    stem = Path(checkpoint).with_suffix("")
    return stem.parent / ("vecnormalize.pkl" if stem.name == "checkpoint" else f"{stem.name}_vecnormalize.pkl")


def _atomic_save(model, vecnorm, stem: Path) -> None:
    """Write ``stem.zip`` and its ``vecnormalize_path`` atomically."""
    tmp_zip = stem.with_name(stem.name + ".tmp.zip")
    model.save(tmp_zip)
    os.replace(tmp_zip, stem.with_suffix(".zip"))
    if vecnorm is not None:
        norm_path = vecnormalize_path(stem)
        tmp_norm = norm_path.with_name(norm_path.name + ".tmp")
        vecnorm.save(str(tmp_norm))
        os.replace(tmp_norm, norm_path)


def versions() -> dict:
    import gymnasium
    import mujoco
    import stable_baselines3
    import torch

    return {"python": platform.python_version(), "mujoco": mujoco.__version__, "gymnasium": gymnasium.__version__,
            "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__,
            "numpy": np.__version__}


def policy_success(model, config: TrainConfig, seeds: range, stagger: int = 0) -> dict[str, float]:
    """Deterministic success per object of ``model`` on the given (consecutive) seeds.

    A seed fixes the pose error whatever the object, so the same seeds give every object the same errors.
    ``stagger`` shifts object i's seeds by ``i * stagger``: validation uses it, so its 4 x 25 episodes hold
    100 different pose errors, not 25 (with 25 shared ones, easy draws made every object look easy at once).
    """
    from tactile_tutorial.evaluation import evaluate

    env = TactileGraspEnv(object=list(config.objects), touch=config.touch, **config.env_kwargs)
    success = {}
    for i, name in enumerate(config.objects):
        wins = evaluate(model, env, [name], n_trials=len(seeds), seed=seeds.start + i * stagger)[name]
        success[name] = float(np.mean(wins))
    return success


def train(config: TrainConfig, out_dir: str | Path, progress_bar: bool = True, verbose: int = 0):
    """Train one arm into ``out_dir`` (resuming if it holds a checkpoint); returns the SB3 model."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from tactile_tutorial.evaluation import NormalizedPolicy

    torch.set_num_threads(1)  # with 2 threads and a second busy process PPO fell from 1,700 to 61 steps/s
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    state_path = out / "state.json"
    venv = DummyVecEnv([make_env(config, i) for i in range(config.n_envs)])
    resumed = state_path.exists() and (out / "checkpoint.zip").exists()
    normalized = config.normalize_reward or config.normalize_observation  # a VecNormalize wraps the envs
    if resumed:
        state = json.loads(state_path.read_text())
        same = {**state["config"], "total_steps": None} == {**config.to_json(), "total_steps": None}
        if not same:  # a longer total is allowed: the run is extended
            raise ValueError(f"{out} holds a run with another config; use a new folder or the same config "
                             "(only total_steps may change).\n"
                             f"saved: {state['config']}\nasked: {config.to_json()}")
        if normalized:
            venv = VecNormalize.load(str(vecnormalize_path(out / "checkpoint")), venv)
        model = PPO.load(out / "checkpoint.zip", env=venv, device="cpu")
        _truncate_csv(out / "episodes.csv", state["steps"])
        _truncate_csv(out / "validation.csv", state["steps"])
    else:
        state = {"steps": 0, "wall_time": 0.0, "best_validation": -1.0,
                 "versions": versions()}
        if normalized:
            venv = VecNormalize(venv, norm_obs=config.normalize_observation, norm_reward=config.normalize_reward,
                                gamma=config.gamma)
        lr = config.learning_rate
        model = PPO(
            "MlpPolicy", venv, n_steps=config.n_steps, batch_size=config.batch_size, n_epochs=config.n_epochs,
            learning_rate=LinearSchedule(lr), gamma=config.gamma, gae_lambda=config.gae_lambda,
            clip_range=config.clip_range, ent_coef=config.ent_coef, seed=config.seed, device="cpu",
            policy_kwargs=dict(net_arch=list(config.net_arch), log_std_init=config.log_std_init), verbose=verbose,
        )
    state["config"] = config.to_json()
    model.set_logger(configure(str(out), ["csv", "tensorboard"] + (["stdout"] if verbose else [])))
    vecnorm = venv if normalized else None

    class EpisodeLog(BaseCallback):
        """Sums every reward term per episode and writes one CSV row per finished episode."""

        def _on_training_start(self):
            self.sums = [dict() for _ in range(config.n_envs)]
            self.file = open(out / "episodes.csv", "a", newline="")
            self.writer = None
            self.recent = []

        def _on_step(self):
            for i, (info, done) in enumerate(zip(self.locals["infos"], self.locals["dones"])):
                for name, value in info.get("reward_terms", {}).items():
                    self.sums[i][name] = self.sums[i].get(name, 0.0) + value
                if done:
                    row = {"step": self.num_timesteps, "object": info["object"],
                           "return": sum(self.sums[i].values()), "is_success": int(info["is_success"]),
                           "physics_error": int(info["physics_error"]), **self.sums[i]}
                    if self.writer is None:
                        self.writer = csv.DictWriter(self.file, fieldnames=list(row))
                        if self.file.tell() == 0:
                            self.writer.writeheader()
                    self.writer.writerow(row)
                    self.recent.append(row)
                    self.sums[i] = {}
            return True

        def _on_rollout_end(self):
            if self.recent:
                for key in self.recent[0]:
                    if key not in ("step", "object"):
                        self.logger.record(f"episode/{key}", float(np.mean([r[key] for r in self.recent])))
                self.recent = []
            self.file.flush()

        def _on_training_end(self):
            self.file.close()

    started, base_wall = time.time(), state["wall_time"]

    def checkpoint():
        """Validate, keep the best, and write the periodic checkpoint, all atomically."""
        state["steps"] = int(model.num_timesteps)
        state["wall_time"] = base_wall + time.time() - started
        if config.n_validation:
            seeds = range(VALIDATION_SEED, VALIDATION_SEED + config.n_validation)
            val = policy_success(NormalizedPolicy(model, vecnorm), config, seeds, stagger=10_000)
            mean = float(np.mean(list(val.values())))
            _append_csv(out / "validation.csv", {"step": state["steps"], "mean": mean, **val})
            if mean > state["best_validation"]:
                state["best_validation"], state["best_step"] = mean, state["steps"]
                _atomic_save(model, vecnorm, out / "best")
        _atomic_save(model, vecnorm, out / "checkpoint")
        atomic_write_text(state_path, json.dumps(state, indent=1))

    class Checkpoints(BaseCallback):
        """Checkpoint at every multiple of ``checkpoint_every`` steps (checked after each rollout)."""

        def _on_step(self):
            return True

        def _on_rollout_end(self):
            if self.num_timesteps // config.checkpoint_every > state["steps"] // config.checkpoint_every:
                checkpoint()

    remaining = config.total_steps - state["steps"]
    if remaining > 0:
        # one learn() call, so the linear learning-rate decay runs over the whole run (also when resumed)
        model.learn(remaining, callback=[EpisodeLog(), Checkpoints()], reset_num_timesteps=False,
                    progress_bar=progress_bar)
        if model.num_timesteps > state["steps"]:
            checkpoint()
    venv.close()
    return model


class LinearSchedule:
    """Learning rate decaying linearly from ``initial`` to 0 (a class, so saved models unpickle anywhere)."""

    def __init__(self, initial: float):
        self.initial = initial

    def __call__(self, progress_remaining: float) -> float:
        return self.initial * progress_remaining


def _append_csv(path: Path, row: dict) -> None:
    new = not path.exists()
    with open(path, "a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)


def _truncate_csv(path: Path, max_step: int) -> None:
    """Drop rows logged after the checkpoint we resume from, so a resumed log has no duplicates."""
    if not path.exists():
        return
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    keep = [r for r in rows if int(float(r["step"])) <= max_step]
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(keep)
    os.replace(tmp, path)


def converged_at(steps: np.ndarray, returns: np.ndarray, window: int = 20_000, tolerance: float = 0.05,
                 smooth: int = 200) -> int | None:
    """The paper's convergence criterion on the smoothed episode return.

    ``max over 0 <= i <= window of |(R_{t+i} - R_t) / R_t| < tolerance``, with ``window`` >= 1k steps
    and R the moving average of ``smooth`` episodes. Returns the first step t that satisfies it, or None.
    """
    if window < 1000:
        raise ValueError(f"window={window!r} is invalid: allowed: >= 1000 steps (the paper's Delta >= 1k)")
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
