"""PPO with and without touch (stable-baselines3), sized for a 2-core laptop CPU.

``train(TrainConfig(touch=True, seed=0), "runs/touch_seed0")`` trains one arm into a run folder (its layout:
``tactile_tutorial.runs``), resuming from its latest checkpoint after an interruption, and keeps the
checkpoint with the best success on *validation* seeds, which are disjoint from the evaluation seeds.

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

from tactile_tutorial import runs
from tactile_tutorial.evaluation import LearnedPolicy, success_rates
from tactile_tutorial.extras import require
from tactile_tutorial.grasp_env import TactileGraspEnv
from tactile_tutorial.checks import check_number
from tactile_tutorial.objects import PAPER_OBJECTS, object_names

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
    """training envs draw pose errors this many times wider than the env's (``noise_scale`` of the env,
    multiplied into any the env arguments give; validation and evaluation do not): at 1.0 errors beyond 2
    sigma are 5 % of the episodes, and the policies re-centred only ~60 % of them (every sphere failure of the
    touch arm); at 1.5 (with the held finger joints) touch seed 0 went from 91 % to 97 % on the sphere, and no
    touch from 39 % to 49 % on the column (docs/notes.md)."""
    normalize_observation: bool = False
    """VecNormalize on observations too (running mean and std, saved beside each checkpoint)."""

    def __post_init__(self):
        for name in ("total_steps", "n_envs", "n_steps", "batch_size", "n_epochs", "checkpoint_every"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"TrainConfig.{name}={value!r} is invalid: allowed: an integer >= 1")
        if not np.isfinite(self.train_noise_scale) or self.train_noise_scale <= 0:
            raise ValueError(f"TrainConfig.train_noise_scale={self.train_noise_scale!r} is invalid: allowed: > 0")
        check_number("TrainConfig.n_validation", self.n_validation, low=0, integer=True)
        check_number("TrainConfig.seed", self.seed, low=0, integer=True)
        check_number("TrainConfig.learning_rate", self.learning_rate, low=0, low_open=True)
        check_number("TrainConfig.gamma", self.gamma, low=0, high=1)
        check_number("TrainConfig.gae_lambda", self.gae_lambda, low=0, high=1)
        check_number("TrainConfig.clip_range", self.clip_range, low=0, low_open=True)
        check_number("TrainConfig.ent_coef", self.ent_coef, low=0)
        check_number("TrainConfig.log_std_init", self.log_std_init)
        if not isinstance(self.touch, (bool, np.bool_)):
            raise ValueError(f"TrainConfig.touch={self.touch!r} is invalid: allowed: True or False")
        if not self.net_arch or not all(isinstance(w, (int, np.integer)) and w >= 1 for w in self.net_arch):
            raise ValueError(f"TrainConfig.net_arch={self.net_arch!r} is invalid: allowed: layer widths, integers >= 1")
        try:
            object_names(list(self.objects))
        except ValueError as exc:
            raise ValueError(f"TrainConfig.objects={list(self.objects)!r} is invalid: {str(exc).split(': ', 1)[1]}") from None
        if not isinstance(self.env_kwargs, dict):
            raise ValueError(f"TrainConfig.env_kwargs={self.env_kwargs!r} is invalid: allowed: a dict of env arguments")

    def to_json(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


ARM_TUNING: dict[bool, dict] = {True: {}, False: {"normalize_observation": True}}
"""each arm's own changes to ``TrainConfig`` (``reproduce`` trains with them), chosen on validation seeds
(``docs/notes.md``); both arms share everything else. The no-touch arm reads the pose error from finger
joint angles that vary by a few hundredths of a radian: with its observation normalised, its seed-0
validation success at 100k steps rose from 0.66 to 0.97, and its test success from 47/98/82/46/99 % to
90/99/93/94/100 % (3 seeds). The touch arm's taxel features are of order one; it reaches 96-100 % without."""


def make_env(config: TrainConfig, index: int = 0):
    """Factory for one training env (a named function, not a lambda, so checkpoints pickle cleanly)."""
    Monitor = require("stable_baselines3", purpose="training PPO").common.monitor.Monitor

    def _init():
        kwargs = dict(config.env_kwargs)
        # training envs only (see the field); the noise model validates the product
        kwargs["noise_scale"] = config.train_noise_scale * kwargs.get("noise_scale", 1.0)
        base = TactileGraspEnv(object=list(config.objects), touch=config.touch, **kwargs)
        env = Monitor(base, info_keywords=("is_success",))
        env.reset(seed=10**6 + 1000 * config.seed + index)
        return env

    return _init


def _atomic_save(model, vecnorm, stem: Path) -> None:
    """Write ``stem.zip`` and its ``runs.stats_path`` atomically."""
    tmp_zip = stem.with_name(stem.name + ".tmp.zip")
    model.save(tmp_zip)
    os.replace(tmp_zip, stem.with_suffix(".zip"))
    if vecnorm is not None:
        norm_path = runs.stats_path(stem)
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


VALIDATION_STAGGER = 10_000
"""object i's validation seeds start at ``VALIDATION_SEED + i * VALIDATION_STAGGER``. A seed fixes the pose
error whatever the object, so with shared seeds the 4 x 25 episodes held only 25 errors (easy draws made every
object look easy at once); staggered, they hold 100."""


def validate(policy, config: TrainConfig) -> dict[str, float]:
    """Success per training object on the validation seeds (the run's env, its own noise)."""
    env = TactileGraspEnv(object=list(config.objects), touch=config.touch, **config.env_kwargs)
    return success_rates(policy, env, config.objects, config.n_validation, VALIDATION_SEED, VALIDATION_STAGGER)


def train(config: TrainConfig, out_dir: str | Path, progress_bar: bool = True, verbose: int = 0):
    """Train one arm into ``out_dir`` (resuming if it holds a checkpoint); returns the SB3 model."""
    torch = require("torch", purpose="training PPO")
    sb3 = require("stable_baselines3", purpose="training PPO")
    PPO, BaseCallback, configure = sb3.PPO, sb3.common.callbacks.BaseCallback, sb3.common.logger.configure
    DummyVecEnv, VecNormalize = sb3.common.vec_env.DummyVecEnv, sb3.common.vec_env.VecNormalize

    torch.set_num_threads(1)  # with 2 threads and a second busy process PPO fell from 1,700 to 61 steps/s
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    state_path = out / runs.STATE
    venv = DummyVecEnv([make_env(config, i) for i in range(config.n_envs)])
    resumed = state_path.exists() and (out / runs.CHECKPOINT).exists()
    normalized = config.normalize_reward or config.normalize_observation  # a VecNormalize wraps the envs
    if resumed:
        state = json.loads(state_path.read_text())
        same = {**state["config"], "total_steps": None} == {**config.to_json(), "total_steps": None}
        if not same:  # a longer total is allowed: the run is extended
            raise ValueError(f"{out} holds a run with another config; use a new folder or the same config "
                             "(only total_steps may change).\n"
                             f"saved: {state['config']}\nasked: {config.to_json()}")
        if normalized:
            venv = VecNormalize.load(str(runs.stats_path(out / runs.CHECKPOINT)), venv)
        model = PPO.load(out / runs.CHECKPOINT, env=venv, device="cpu")
        runs.truncate_csv(out / runs.EPISODES, state["steps"])
        runs.truncate_csv(out / runs.VALIDATION, state["steps"])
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
            self.file = open(out / runs.EPISODES, "a", newline="")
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
            val = validate(LearnedPolicy(model, vecnorm), config)
            mean = float(np.mean(list(val.values())))
            runs.append_csv(out / runs.VALIDATION, {"step": state["steps"], "mean": mean, **val})
            if mean > state["best_validation"]:
                state["best_validation"], state["best_step"] = mean, state["steps"]
                _atomic_save(model, vecnorm, out / Path(runs.BEST).stem)
        _atomic_save(model, vecnorm, out / Path(runs.CHECKPOINT).stem)
        runs.atomic_write_text(state_path, json.dumps(state, indent=1))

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
