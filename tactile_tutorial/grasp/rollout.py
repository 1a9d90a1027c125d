"""One rollout, one policy protocol: every episode in the package (evaluation, the baselines, the
decoder baseline, training's validation, the notebooks' recordings) runs through ``rollout``.

A *policy* is a callable ``policy(obs, env) -> action``, where ``env`` is the task env (``env.unwrapped``)
for scripted policies that read its public accessors; learned policies ignore it. ``as_policy`` adapts
anything with an SB3-style ``predict(obs, deterministic=True)``.
"""
from __future__ import annotations

from typing import Callable, Sequence

import gymnasium as gym
import numpy as np

from tactile_tutorial.checks import check_instance, check_number
from tactile_tutorial.grasp.recording import EpisodeRecorder

Policy = Callable[[np.ndarray, object], np.ndarray]


class PredictPolicy:
    """``model.predict(obs, deterministic=True)`` as a policy (an SB3 model, or anything with ``predict``)."""

    def __init__(self, model):
        self.model = model

    def __call__(self, obs, env=None):
        return self.model.predict(obs, deterministic=True)[0]


def as_policy(policy) -> Policy:
    """``policy`` itself if it is callable, else its ``predict`` wrapped; a clear error otherwise."""
    if callable(policy):
        return policy
    if hasattr(policy, "predict"):
        return PredictPolicy(policy)
    raise TypeError(f"policy={policy!r} is invalid: allowed: a callable policy(obs, env) -> action or an "
                    "object with predict(obs, deterministic=True) (an SB3 model)")


def idle_policy(obs, env) -> np.ndarray:
    """All-zero actions: the hand and fingers follow the default motion (in the phases where the env ignores the
    policy, any action is the same as this one)."""
    return np.zeros(env.action_space.shape, dtype=np.float32)


def rollout(env, policy, seed: int | None = None, options: dict | None = None, record: Sequence[str] | bool = (),
            frames=None, stop_at: int | None = None, keep_state: bool = False, start: dict | None = None) -> dict:
    """Run one episode of ``policy`` on ``env`` from ``env.reset(seed=seed, options=options)``.

    Returns ``{"return", "info" (the last), "steps", "terminated", "truncated", "observation" (the last)}``,
    plus, when ``record`` names quantities of ``recording.RECORDABLE`` (``True``: all but frames), their
    arrays (see ``EpisodeRecorder``); ``frames`` (an int n: every n-th step, or a list of steps) records
    rendered frames too (``render_mode="rgb_array"``). ``stop_at`` ends the rollout early, after that many
    steps (the state is then left as it is, for analysis at a decision point); with ``keep_state`` the result
    also holds the env's ``"state"`` there (``TactileGraspEnv.get_state``).

    ``start``: such a result (of a rollout with ``keep_state``, on an env built with the same arguments, not
    wrapped): the episode continues from its state, observation, return and step count instead of a reset, so one
    prefix can be played once and continued by several policies (``evaluation.evaluate_many``). The outcome is
    the one a rollout from the reset would have had when the policy's actions in the prefix do not matter (the
    phases where the env ignores them) and the policy keeps no memory of the steps it did not see.
    """
    check_instance("rollout: env", env, gym.Env, "a Gymnasium env (a TactileGraspEnv, maybe wrapped)")
    policy = as_policy(policy)
    if stop_at is not None:
        check_number("rollout: stop_at", stop_at, low=0, integer=True)
    if isinstance(record, (int, float)) and not isinstance(record, bool):
        raise ValueError(f"record={record!r} is invalid: allowed: True (all but frames), or a list of names from "
                         "recording.RECORDABLE")
    task = env.unwrapped
    if start is not None:
        if not isinstance(start, dict) or "state" not in start:
            raise ValueError(f"rollout: start={type(start).__name__} is invalid: allowed: None or the result of a "
                             "rollout with keep_state=True")
        if env is not task or record or frames is not None:
            raise ValueError("rollout: start is invalid with a wrapped env, record or frames: allowed: the bare "
                             "TactileGraspEnv, nothing recorded (a recording begins at the reset)")
    recorder = EpisodeRecorder(env, record, frames) if (record or frames is not None) else None
    stepper = recorder if recorder is not None else env
    if start is None:
        obs, info = stepper.reset(seed=seed, options=options)
        total, steps, terminated, truncated = 0.0, 0, False, False
    else:
        task.set_state(start["state"])
        obs, info, total, steps = start["observation"], start["info"], start["return"], start["steps"]
        terminated, truncated = start["terminated"], start["truncated"]
    while not (terminated or truncated) and (stop_at is None or steps < stop_at):
        obs, reward, terminated, truncated, info = stepper.step(policy(obs, task))
        total += reward
        steps += 1
    out = {"return": total, "info": info, "steps": steps, "terminated": bool(terminated),
           "truncated": bool(truncated), "observation": obs}
    if keep_state:
        out["state"] = task.get_state()
    if recorder is not None:
        out.update(recorder.arrays())
    return out
