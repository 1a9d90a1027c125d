"""PPO with and without touch (stable-baselines3), sized for a 2-core laptop CPU.

``train(TrainConfig(touch=True, seed=0), "runs/touch_seed0")`` trains one arm into a run folder (its layout:
``tactile_tutorial.learn.runs``), resuming from its latest checkpoint after an interruption, and keeps the
checkpoint with the best success on *validation* seeds, which are disjoint from the evaluation seeds.

Every hyper-parameter is a ``TrainConfig`` field with the reason for its value.
"""
from __future__ import annotations

import csv
import dataclasses
import inspect
import json
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

from tactile_tutorial import seeds
from tactile_tutorial.checks import check_number
from tactile_tutorial.extras import require
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.objects import PAPER_OBJECTS, object_names
from tactile_tutorial.grasp.rollout import idle_policy, rollout
from tactile_tutorial.learn import resume, runs
from tactile_tutorial.learn.evaluation import LearnedPolicy, success_rates
from tactile_tutorial.learn.records import (LOG_STD_RANGE, MAX_LAYER, MAX_LAYERS, physics_step, run_env,
                                            with_legacy_fields)


@dataclass(frozen=True)
class TrainConfig:
    touch: bool = True
    """the arm: observe the taxels (True) or not (False); everything else is shared."""
    seed: int = 0
    """seeds PPO, the policy's initial weights and every training env."""
    total_steps: int = 120_000
    """PPO's steps (rounded up to whole rollouts: 120,320), 23 an episode with ``fold_idle_prefix``: about 5,230
    episodes, as many as 188k steps of whole 36-step episodes. With the fold and the mask, touch seed 0 reached
    98.8 % pooled on ``seeds.SWEEP`` at 128k (the recipe before them: 99.1 % at 250k steps, 97.6 % at 150k), and
    no touch 96.5 % (96.9 %); at 120k both arms' three seeds read as the 250k runs did on seeds 0-99, and a run
    took 4.9-5.2 minutes here, two side by side, by `reproduce` (docs/why.md#notebook-07-ppo-training)."""
    objects: tuple[str, ...] = PAPER_OBJECTS
    """objects sampled per episode during training."""
    n_envs: int = 8
    """DummyVecEnv size: batches policy inference; SubprocVecEnv never paid on 2 cores."""
    n_steps: int = 320
    """rollout length per env: 8 x 320 = 2,560 steps (~111 23-step episodes) per update, as many episodes as the
    recipe before ``fold_idle_prefix`` had in its 8 x 512 steps of 36-step episodes."""
    batch_size: int = 320
    """minibatch size: 8 minibatches a rollout, as before the fold (its 512 held ~327 steps that act)."""
    n_epochs: int = 8
    """passes over each rollout."""
    learning_rate: float = 3e-4
    """initial Adam step size, decayed linearly to 0 (stabilises the end of training)."""
    gamma: float = 0.99
    """discount: PPO sees 23 steps an episode (36 without ``fold_idle_prefix``), so the success bonus is worth ~0.80
    of itself at its first step (~0.70)."""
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
    """validation episodes per object at each checkpoint, on seeds ``seeds.VALIDATION`` + i (object k's shifted
    by k x ``seeds.VALIDATION_STAGGER``)."""
    env_kwargs: dict = field(default_factory=dict)
    """extra TactileGraspEnv arguments (noise, phase lengths, ...), the same for both arms."""
    train_noise_scale: float = 1.5
    """training envs draw pose errors this many times wider than the env's (``noise_scale`` of the env,
    multiplied into any the env arguments give; validation and evaluation do not): at 1.0 errors beyond 2
    sigma are 5 % of the episodes, and the policies re-centred only ~60 % of them (every sphere failure of the
    touch arm); at 1.5 (with the held finger joints) touch seed 0 went from 91 % to 97 % on the sphere, and no
    touch from 39 % to 49 % on the column (docs/why.md#notebook-07-ppo-training)."""
    normalize_observation: bool = False
    """VecNormalize on observations too (running mean and std, saved beside each checkpoint)."""
    fold_idle_prefix: bool = True
    """the training envs play each episode's idle prefix (the probe and the release: ``PhaseSchedule.idle_steps``,
    13 steps in which the env ignores every action) inside ``reset`` (``IdlePrefixInReset``), so PPO sees 23 steps
    an episode instead of 36 and spends no policy call, buffer slot or gradient on the 13 whose action changed
    nothing; the episodes are the same. The prefix's reward does not depend on the policy and is left out of the
    training returns (``episodes.csv``). Validation and evaluation play whole episodes. Measured, it is neutral:
    the same episodes per second (``benchmarks/recipe_speed.py``: the prefix's physics still runs, and what it
    saves is a few per cent) and the same success at the same episodes as the mask alone (docs/why.md#notebook-07-ppo-training); the
    shipped runs were trained with it. Runs recorded before the field existed trained without it
    (``LEGACY_FIELDS``)."""
    mask_ignored_actions: bool = True
    """PPO's log-probability of an action counts only the entries the env applies in its phase
    (``PhaseSchedule.acts``: the hand in the recenter, everything in the grasp, the fingers in the lift;
    ``AppliedActionsPolicy``). The entries it ignores only add noise to the policy gradient (an advantage times
    the score of an action entry that changed nothing). The actions the policy takes are the same (its mean, when
    evaluated). Touch seed 0 on ``seeds.SWEEP``, unmasked against masked: 97.6 against 98.2 % at 150k steps;
    masked at 200k 98.9 %, the shipped unmasked 250k run 99.1 % (docs/why.md#notebook-07-ppo-training)."""

    def __post_init__(self):
        for name in ("total_steps", "n_envs", "n_steps", "batch_size", "n_epochs", "checkpoint_every"):
            check_number(f"TrainConfig.{name}", getattr(self, name), low=1, integer=True)
        check_number("TrainConfig.train_noise_scale", self.train_noise_scale, low=0, low_open=True)
        rollout = self.n_envs * self.n_steps
        if self.batch_size > rollout or rollout % self.batch_size:
            raise ValueError(f"TrainConfig.batch_size={self.batch_size!r} is invalid: allowed: a divisor of the rollout, "
                             f"n_envs x n_steps = {rollout} (each PPO epoch splits it into whole minibatches)")
        # objects' validation seeds must not run into each other's, nor training seeds into the next range
        check_number("TrainConfig.n_validation", self.n_validation, low=0, high=seeds.VALIDATION_STAGGER,
                     integer=True)
        check_number("TrainConfig.seed", self.seed, low=0, high=999, integer=True)
        check_number("TrainConfig.learning_rate", self.learning_rate, low=0, high=1, low_open=True)  # Adam: a step
        check_number("TrainConfig.gamma", self.gamma, low=0, high=1)
        check_number("TrainConfig.gae_lambda", self.gae_lambda, low=0, high=1)
        check_number("TrainConfig.clip_range", self.clip_range, low=0, low_open=True)
        check_number("TrainConfig.ent_coef", self.ent_coef, low=0, high=1)   # beyond 1 the bonus is all PPO sees
        check_number("TrainConfig.log_std_init", self.log_std_init, *LOG_STD_RANGE)
        for name in ("touch", "normalize_reward", "normalize_observation", "fold_idle_prefix", "mask_ignored_actions"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"TrainConfig.{name}={getattr(self, name)!r} is invalid: allowed: True or False")
        widths = self.net_arch
        if not isinstance(widths, (tuple, list)) or not 1 <= len(widths) <= MAX_LAYERS or not all(
                isinstance(w, (int, np.integer)) and not isinstance(w, bool) and 1 <= w <= MAX_LAYER for w in widths):
            raise ValueError(f"TrainConfig.net_arch={widths!r} is invalid: allowed: a tuple of 1 to {MAX_LAYERS} layer "
                             f"widths, integers from 1 to {MAX_LAYER}, e.g. (128, 128)")
        if not isinstance(self.objects, (tuple, list)):
            raise ValueError(f"TrainConfig.objects={self.objects!r} is invalid: allowed: a tuple of object names, "
                             "e.g. ('column', 'sphere')")
        try:
            object_names(list(self.objects))
        except ValueError as exc:
            raise ValueError(f"TrainConfig.objects={list(self.objects)!r} is invalid: {str(exc).split(': ', 1)[1]}") from None
        if not isinstance(self.env_kwargs, dict):
            raise ValueError(f"TrainConfig.env_kwargs={self.env_kwargs!r} is invalid: allowed: a dict of env arguments")
        allowed = [p for p in inspect.signature(TactileGraspEnv).parameters if p not in ("object", "touch")]
        unknown = sorted(set(self.env_kwargs) - set(allowed))
        if unknown:
            raise ValueError(f"TrainConfig.env_kwargs={self.env_kwargs!r} is invalid: unknown TactileGraspEnv arguments "
                             f"{unknown} (objects and touch are TrainConfig fields); allowed: {allowed}")

    def to_json(self) -> dict:
        """The config as a run records it (``state.json``, the model card, every checkpoint): the fields, plus
        ``"physics"``, the physics step its env arguments resolve to (``physics_step``), so that the record still
        says what the run trained at after a default changes."""
        fields = {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}
        return {**fields, "physics": physics_step(self.env_kwargs)}

    @classmethod
    def from_json(cls, record: dict) -> "TrainConfig":
        """The config a run recorded (``to_json``); its ``"physics"`` is derived, not a field, and is dropped:
        build the run's env with ``run_env_kwargs(record)``, which keeps it. A field the record lacks (it was
        written before the field existed) takes its ``LEGACY_FIELDS`` value, not today's default."""
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in with_legacy_fields(record).items()
                      if k != "physics"})


ARM_TUNING: dict[bool, dict] = {True: {}, False: {"normalize_observation": True}}
"""each arm's own changes to ``TrainConfig`` (``reproduce`` trains with them), chosen on validation seeds
(``docs/why.md#notebook-08-the-comparative-experiment``); both arms share everything else. The no-touch arm reads the pose error from finger
joint angles that vary by a few hundredths of a radian: with its observation normalised, its seed-0
validation success at 100k steps rose from 0.66 to 0.97, and its success on seeds 0-99 from 47/98/82/46/99 %
to 90/99/93/94/100 % (3 seeds, at the 2 ms step of then; the 4 ms runs shipped since: 89/99/94/87/100 %). The touch arm's taxel features are of order one; it reaches 96-100 % without."""


def make_env(config: TrainConfig, index: int = 0):
    """Factory for one training env (a named function, not a lambda, so checkpoints pickle cleanly)."""
    Monitor = require("stable_baselines3", purpose="training PPO").common.monitor.Monitor

    def _init():
        kwargs = dict(config.env_kwargs)
        # training envs only (see the field); the noise model validates the product
        kwargs["noise_scale"] = config.train_noise_scale * kwargs.get("noise_scale", 1.0)
        base = TactileGraspEnv(object=list(config.objects), touch=config.touch, **kwargs)
        env = Monitor(IdlePrefixInReset(base) if config.fold_idle_prefix else base, info_keywords=("is_success",))
        env.reset(seed=seeds.TRAINING + 1000 * config.seed + index)
        return env

    return _init


class ShallowInfos(list):
    """A ``DummyVecEnv``'s info buffer whose deep copy is a shallow one. SB3 deep-copies the buffer after every
    vector step, to protect infos the env might reuse; ``TactileGraspEnv.step`` builds new dicts and arrays every
    step, so there is nothing to protect, and the copy cost about 2 % of a run (docs/lab_log.md#issue-12-the-same-episodes-with-less-python-where-the-physics-goes-per-object-the-floor-is-the-hosts). The infos, and so
    the run, are the same."""

    def __deepcopy__(self, memo):
        return list(self)


class IdlePrefixInReset(gym.Wrapper):
    """A training env whose ``reset`` also plays the episode's idle prefix (``PhaseSchedule.idle_steps``: the
    probe and the release, where the env ignores every action) with ``rollout.idle_policy``, and returns the
    observation at the first step the policy acts in (``TrainConfig.fold_idle_prefix``). A physics error in the
    prefix (the episode ends there whatever a policy would do) starts the next episode instead."""

    def reset(self, *, seed=None, options=None):
        prefix = rollout(self.env, idle_policy, seed, options, stop_at=self.env.unwrapped.schedule.idle_steps)
        if prefix["terminated"] or prefix["truncated"]:
            return self.reset()
        return prefix["observation"], prefix["info"]


def applied_actions_policy():
    """``AppliedActionsPolicy``: SB3's ``ActorCriticPolicy`` whose log-probability of an action sums only the
    entries the env applies in the phase the observation shows (``TrainConfig.mask_ignored_actions``). Built on
    first use (SB3 is an optional extra). Its ``policy_kwargs``: ``phase`` (the observation's one-hot phase
    entries, ``(start, stop)``) and ``applied`` (per phase of ``schedule.PHASES``, 1 for each action entry the env
    applies, else 0). The phase is the largest of those entries, so it is read right from a normalised observation
    too (the hot entry is the only positive one). It adds no parameter: its weights load into a plain
    ``ActorCriticPolicy``, which is what evaluation rebuilds."""
    global _APPLIED_ACTIONS_POLICY
    if _APPLIED_ACTIONS_POLICY is None:
        torch = require("torch", purpose="training PPO")
        policies = require("stable_baselines3", purpose="training PPO").common.policies

        class AppliedActionsPolicy(policies.ActorCriticPolicy):
            def __init__(self, *args, phase, applied, **kwargs):
                super().__init__(*args, **kwargs)
                self.phase, self.applied = tuple(phase), torch.tensor(applied, dtype=torch.float32)

            def _mask(self, obs):
                return self.applied[obs[:, self.phase[0]:self.phase[1]].argmax(dim=1)]

            def _log_prob(self, distribution, actions, obs):
                return (distribution.distribution.log_prob(actions) * self._mask(obs)).sum(dim=1)

            def forward(self, obs, deterministic=False):
                features = self.extract_features(obs)
                latent_pi, latent_vf = self.mlp_extractor(features)
                distribution = self._get_action_dist_from_latent(latent_pi)
                actions = distribution.get_actions(deterministic=deterministic)
                log_prob = self._log_prob(distribution, actions, obs)
                return actions.reshape((-1, *self.action_space.shape)), self.value_net(latent_vf), log_prob

            def evaluate_actions(self, obs, actions):
                features = self.extract_features(obs)
                latent_pi, latent_vf = self.mlp_extractor(features)
                distribution = self._get_action_dist_from_latent(latent_pi)
                return self.value_net(latent_vf), self._log_prob(distribution, actions, obs), distribution.entropy()

        _APPLIED_ACTIONS_POLICY = AppliedActionsPolicy
    return _APPLIED_ACTIONS_POLICY


_APPLIED_ACTIONS_POLICY = None


def applied_actions(env: TactileGraspEnv) -> dict:
    """``AppliedActionsPolicy``'s ``phase`` and ``applied`` for ``env``'s observation and schedule."""
    from tactile_tutorial.grasp.schedule import PHASES

    where = env.observation_spec.positions["phase"]
    ones = np.ones((len(PHASES), env.action_space.shape[0]))
    return {"phase": (where.start, where.start + len(PHASES)), "applied": env.schedule.applied(PHASES, ones).tolist()}


def versions() -> dict:
    import gymnasium
    import mujoco
    import stable_baselines3
    import torch

    return {"python": platform.python_version(), "mujoco": mujoco.__version__, "gymnasium": gymnasium.__version__,
            "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__,
            "numpy": np.__version__}


def validate(policy, config: TrainConfig) -> dict[str, float]:
    """Success per training object on the validation seeds (the run's env, its own noise)."""
    env = TactileGraspEnv(object=list(config.objects), touch=config.touch, **config.env_kwargs)
    return success_rates(policy, env, config.objects, config.n_validation, seeds.VALIDATION,
                         seeds.VALIDATION_STAGGER)


def build_ppo(config: TrainConfig, verbose: int = 0):
    """SB3's PPO over ``config.n_envs`` training envs (``make_env``) in one ``DummyVecEnv``, under a
    ``VecNormalize`` if the config normalises anything. Returns ``(model, venv, vecnorm, monitors)``: ``vecnorm``
    is the ``VecNormalize`` or None; ``monitors`` are the training envs' Monitors, whose envs a checkpoint keeps."""
    sb3 = require("stable_baselines3", purpose="training PPO")
    DummyVecEnv, VecNormalize = sb3.common.vec_env.DummyVecEnv, sb3.common.vec_env.VecNormalize
    envs = DummyVecEnv([make_env(config, i) for i in range(config.n_envs)])
    envs.buf_infos = ShallowInfos(envs.buf_infos)
    monitors = list(envs.envs)
    normalized = config.normalize_reward or config.normalize_observation
    venv = (VecNormalize(envs, norm_obs=config.normalize_observation, norm_reward=config.normalize_reward,
                         gamma=config.gamma) if normalized else envs)
    policy_kwargs = dict(net_arch=list(config.net_arch), log_std_init=config.log_std_init)
    if config.mask_ignored_actions:
        policy_kwargs.update(applied_actions(monitors[0].unwrapped))
    model = sb3.PPO(
        applied_actions_policy() if config.mask_ignored_actions else "MlpPolicy", venv, n_steps=config.n_steps,
        batch_size=config.batch_size, n_epochs=config.n_epochs,
        learning_rate=LinearSchedule(config.learning_rate), gamma=config.gamma, gae_lambda=config.gae_lambda,
        clip_range=config.clip_range, ent_coef=config.ent_coef, seed=config.seed, device="cpu",
        policy_kwargs=policy_kwargs, verbose=verbose,
        stats_window_size=resume.STATS_WINDOW,
    )
    return model, venv, venv if normalized else None, monitors


class Diverged(ValueError):
    """Training made the policy's weights non-finite: no checkpoint is written from them."""

    @classmethod
    def check(cls, model, out: Path, state: dict) -> None:
        """Raise if any of ``model``'s policy weights is not finite, naming them and the checkpoint that stands."""
        torch = require("torch", purpose="training PPO")
        broken = [name for name, tensor in model.policy.state_dict().items() if not bool(torch.isfinite(tensor).all())]
        if broken:
            raise cls(f"training {out} diverged: the policy's {', '.join(broken[:3])} hold non-finite values at "
                      f"step {model.num_timesteps}, so no checkpoint was written (the last one, "
                      f"{state.get('checkpoint')}, stands); lower learning_rate, ent_coef or the reward scales")


class Checkpointer:
    """Takes a run's checkpoints: validate, write the checkpoint (``checkpoints.write``), then ``state.json`` (the
    commit), then drop the checkpoints nothing points at. ``state`` is the run's state, updated in place."""

    def __init__(self, config: TrainConfig, out: Path, model, venv, vecnorm, monitors, state: dict, sums: list):
        self.config, self.out, self.model, self.venv, self.vecnorm = config, out, model, venv, vecnorm
        self.monitors, self.state, self.sums = monitors, state, sums
        self.started, self.base_wall = time.time(), state["wall_time"]

    def __call__(self):
        from tactile_tutorial.learn import checkpoints

        torch = require("torch", purpose="training PPO")
        config, out, model, state, vecnorm = self.config, self.out, self.model, self.state, self.vecnorm
        weights = model.policy.state_dict()
        Diverged.check(model, out, state)     # never a checkpoint that cannot act: the run stops at its last finite one
        state["steps"] = int(model.num_timesteps)
        state["wall_time"] = self.base_wall + time.time() - self.started
        folder = f"{runs.CHECKPOINTS}/{checkpoints.step_name(state['steps'])}"
        if config.n_validation:
            val = validate(LearnedPolicy(model.policy, vecnorm and checkpoints.Normalization.of(vecnorm)), config)
            mean = float(np.mean(list(val.values())))
            runs.append_csv(out / runs.VALIDATION, {"step": state["steps"], "mean": mean, **val})
            if mean > state["best_validation"]:
                state["best_validation"], state["best_step"], state["best"] = mean, state["steps"], folder
        elif state["best"] is None or state.get("best_step") != state["steps"]:
            state["best"], state["best_step"] = folder, state["steps"]  # no validation: the latest is the best
        arrays, extra = resume.snapshot(model, self.monitors, self.sums)
        meta = {"step": state["steps"], "config": state["config"], "versions": state["versions"],
                "observation_shape": list(self.venv.observation_space.shape),
                "action_shape": list(self.venv.action_space.shape)}
        checkpoints.write(out / folder, meta, weights, model.policy.optimizer.state_dict(),
                          vecnorm and checkpoints.Normalization.of(vecnorm), arrays, extra,
                          {"torch": torch.get_rng_state()})
        state["checkpoint"] = folder
        state["logs"] = {name: runs.count_rows(out / name) for name in (runs.EPISODES, runs.VALIDATION, runs.PROGRESS)
                         if (out / name).exists()}
        state["tensorboard"] = resume.tensorboard_sizes(out, model.logger)
        runs.atomic_write_text(out / runs.STATE, json.dumps(state, indent=1))
        runs.drop_unreferenced_checkpoints(out, state)


def callbacks(out: Path, sums: list, checkpointer: Checkpointer, every: int) -> list:
    """SB3 callbacks of a run: ``EpisodeLog`` sums every reward term per episode into ``sums`` and writes one row
    of ``episodes.csv`` per finished episode; ``Checkpoints`` calls ``checkpointer`` when a multiple of ``every``
    steps has passed, at the start of the next rollout: after PPO's update on the last one, so a resumed run
    makes the same updates."""
    BaseCallback = require("stable_baselines3", purpose="training PPO").common.callbacks.BaseCallback
    state = checkpointer.state

    class EpisodeLog(BaseCallback):
        def _on_training_start(self):
            self.file = open(out / runs.EPISODES, "a", newline="")
            self.writer = None
            self.recent = []

        def _on_step(self):
            for i, (info, done) in enumerate(zip(self.locals["infos"], self.locals["dones"])):
                for name, value in info.get("reward_terms", {}).items():
                    sums[i][name] = sums[i].get(name, 0.0) + value
                if done:
                    row = {"step": self.num_timesteps, "object": info["object"],
                           "return": sum(sums[i].values()), "is_success": int(info["is_success"]),
                           "physics_error": int(info["physics_error"]), **sums[i]}
                    if self.writer is None:
                        self.writer = csv.DictWriter(self.file, fieldnames=list(row))
                        if self.file.tell() == 0:
                            self.writer.writeheader()
                    self.writer.writerow(row)
                    self.recent.append(row)
                    sums[i] = {}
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

    class Checkpoints(BaseCallback):
        def _on_step(self):
            return True

        def _on_rollout_start(self):
            if self.num_timesteps // every > state["steps"] // every:
                checkpointer()

    return [EpisodeLog(), Checkpoints()]


def train(config: TrainConfig, out_dir: str | Path, progress_bar: bool = True, verbose: int = 0,
          overwrite: bool = False):
    """Train one arm into ``out_dir``, resuming from its last checkpoint if it holds one; returns the model.

    A checkpoint (``checkpoints.write``) is taken at every ``checkpoint_every`` steps, after PPO's update, and
    at the end: the weights, Adam, the normalisation statistics and everything a resumed run needs to continue
    *exactly* (``learn.resume``: every training env's physics and RNG mid-episode, the torch and numpy RNGs, the
    pending log values). ``state.json``, renamed into place last, points at the latest checkpoint and the best
    one; a kill at any instant leaves the previous consistent state. A folder holding a run that cannot be
    resumed (a finished or shipped one) is refused unless ``overwrite``.
    """
    from tactile_tutorial.learn import checkpoints

    torch = require("torch", purpose="training PPO")
    sb3 = require("stable_baselines3", purpose="training PPO")
    torch.set_num_threads(1)  # with 2 threads and a second busy process PPO fell from 1,700 to 61 steps/s
    out = runs.make_folder(out_dir, "out_dir")
    with runs.locked(out):
        if overwrite:
            resume.check_only_run_files(out, "overwrite")
            runs.clear_run(out)
        saved = resume.resumable_state(out)
        if saved is not None:
            resume.check_same_run(out, saved, config.to_json())
        model, venv, vecnorm, monitors = build_ppo(config, verbose)
        state = {"steps": 0, "wall_time": 0.0, "best_validation": -1.0, "versions": versions(), "checkpoint": None,
                 "best": None, "logs": {}}
        sums, pending = [dict() for _ in range(config.n_envs)], {}
        if saved is not None:
            state.update(saved)
            saved_checkpoint = checkpoints.read(out / saved["checkpoint"], resume=True)
            sums, pending = resume.restore(model, vecnorm, monitors, saved_checkpoint, out / saved["checkpoint"])
            if state["steps"] >= config.total_steps:     # nothing to do: the folder is left byte for byte
                venv.close()
                return model
            resume.cut_logs(out, saved)                  # what was written after the checkpoint is written again
        state["config"] = config.to_json()
        progress = type("ProgressWriter", (resume.ProgressCSV, sb3.common.logger.KVWriter), {})(out / runs.PROGRESS)
        logger = sb3.common.logger.Logger(str(out), [progress, sb3.common.logger.TensorBoardOutputFormat(str(out))])
        model.set_logger(logger)
        resume.restore_pending_log(logger, pending)
        checkpointer = Checkpointer(config, out, model, venv, vecnorm, monitors, state, sums)
        # one learn() call, so the linear learning-rate decay runs over the whole run (also when resumed)
        try:
            model.learn(config.total_steps - state["steps"], callback=callbacks(out, sums, checkpointer,
                                                                                config.checkpoint_every),
                        reset_num_timesteps=False, progress_bar=progress_bar)
        except ValueError:         # torch refusing a distribution of NaNs mid-update: say that the run diverged
            Diverged.check(model, out, state)
            raise
        if model.num_timesteps > state["steps"]:
            checkpointer()
        venv.close()
    return model


def convert_run(run_dir: str | Path) -> Path:
    """Convert a run folder of an older version (``best.zip`` + ``best_vecnormalize.pkl``, SB3 zips that
    unpickle on load) into this version's checkpoint format, in place; returns the best checkpoint's folder.

    Only the best checkpoint is converted (the run is finished: it cannot be resumed); nothing in the old files
    is executed (``checkpoints.convert_sb3``). The old files are removed once the new checkpoint and
    ``state.json`` are written.
    """
    from tactile_tutorial.learn import checkpoints

    run_dir = Path(run_dir)
    state = runs.read_state(run_dir)
    legacy = run_dir / "best.zip"
    if not legacy.exists():
        raise FileNotFoundError(f"{run_dir} holds no best.zip: nothing to convert")
    missing = [name for name in ("config", "best_step", "versions") if name not in state]
    if missing:
        raise ValueError(f"{run_dir / runs.STATE} lacks {missing}: the state of an older run names its config, the "
                         "step of its best checkpoint and the versions it ran; convert only a run folder written by "
                         "an older `python -m tactile_tutorial train`")
    config = TrainConfig.from_json(state["config"])
    env = run_env(state["config"], objects=config.objects)
    folder = f"{runs.CHECKPOINTS}/{checkpoints.step_name(state['best_step'])}"
    meta = {"step": state["best_step"], "config": state["config"], "versions": state["versions"],
            "observation_shape": list(env.observation_space.shape), "action_shape": list(env.action_space.shape)}
    checkpoints.convert_sb3(legacy, run_dir / "best_vecnormalize.pkl", run_dir / folder, meta)
    state.update(best=folder, checkpoint=None)
    runs.atomic_write_text(run_dir / runs.STATE, json.dumps(state, indent=1))
    for name in ("best.zip", "best_vecnormalize.pkl", "checkpoint.zip", "vecnormalize.pkl"):
        (run_dir / name).unlink(missing_ok=True)
    return run_dir / folder


class LinearSchedule:
    """Learning rate decaying linearly from ``initial`` to 0 (a named class, not a lambda: SB3 keeps it on the model)."""

    def __init__(self, initial: float):
        self.initial = initial

    def __call__(self, progress_remaining: float) -> float:
        return self.initial * progress_remaining
