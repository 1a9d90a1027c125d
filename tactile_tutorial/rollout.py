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
from tactile_tutorial.recording import EpisodeRecorder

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


def rollout(env, policy, seed: int | None, options: dict | None = None, record: Sequence[str] | bool = (),
            frames=None, stop_at: int | None = None) -> dict:
    """Run one episode of ``policy`` on ``env`` from ``env.reset(seed=seed, options=options)``.

    Returns ``{"return", "info" (the last), "steps", "terminated", "truncated", "observation" (the last)}``,
    plus, when ``record`` names quantities of ``recording.RECORDABLE`` (``True``: all but frames), their
    arrays (see ``EpisodeRecorder``); ``frames`` (an int n: every n-th step, or a list of steps) records
    rendered frames too (``render_mode="rgb_array"``). ``stop_at`` ends the rollout early, after that many
    steps (the state is then left as it is, for analysis at a decision point).
    """
    check_instance("rollout: env", env, gym.Env, "a Gymnasium env (a TactileGraspEnv, maybe wrapped)")
    policy = as_policy(policy)
    if stop_at is not None:
        check_number("rollout: stop_at", stop_at, low=0, integer=True)
    if isinstance(record, (int, float)) and not isinstance(record, bool):
        raise ValueError(f"record={record!r} is invalid: allowed: True (all but frames), or a list of names from "
                         "recording.RECORDABLE")
    recorder = EpisodeRecorder(env, record, frames) if (record or frames is not None) else None
    stepper = recorder if recorder is not None else env
    task = env.unwrapped
    obs, info = stepper.reset(seed=seed, options=options)
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated) and (stop_at is None or steps < stop_at):
        obs, reward, terminated, truncated, info = stepper.step(policy(obs, task))
        total += reward
        steps += 1
    out = {"return": total, "info": info, "steps": steps, "terminated": bool(terminated),
           "truncated": bool(truncated), "observation": obs}
    if recorder is not None:
        out.update(recorder.arrays())
    return out
