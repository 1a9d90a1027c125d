"""Scripted policies that frame the learning problem: the floor and the ceiling a learned policy sits between.

- ``planned_pose_policy``: trusts the estimate; the default motion grasps where the object is believed to be.
- ``oracle_policy``: knows the true pose error and uses the recenter window to move the hand onto the true
  pose before the full grasp. It is what perfect information is worth with this hand and schedule.

Both are callables ``policy(obs, env) -> action`` for ``run_episode`` and ``success_rate``.
"""
from __future__ import annotations

import numpy as np

from tactile_tutorial.grasp_env import TactileGraspEnv


def planned_pose_policy(obs, env: TactileGraspEnv) -> np.ndarray:
    """No correction: close at the planned (noisy) pose."""
    return np.zeros(env.action_space.shape, dtype=np.float32)


def oracle_policy(obs, env: TactileGraspEnv) -> np.ndarray:
    """During the recenter phase, move the hand onto the object's true pose *now*, as fast as allowed.

    "Now", not at the start: the probe may have nudged the object, and the oracle knows where it went.
    """
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    base = env.unwrapped
    if base.phase_of_step[base._step] == 2:  # recenter
        remaining = base.grasp_correction_to_truth() - base._hand_correction
        action[:4] = np.clip(remaining / base.action_scale[:4], -1.0, 1.0)
    return action


def run_episode(env: TactileGraspEnv, policy, seed: int, options: dict | None = None) -> dict:
    """One episode; returns its final ``info`` with the episode return added under ``"return"``."""
    obs, info = env.reset(seed=seed, options=options)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs, env))
        total += reward
        done = terminated or truncated
    return {**info, "return": total}


def success_rate(env: TactileGraspEnv, policy, objects, n_trials: int = 100, seed: int = 0) -> dict[str, float]:
    """Success over ``n_trials`` seeded episodes per object (seeds ``seed .. seed + n_trials - 1``)."""
    return {
        name: float(np.mean([run_episode(env, policy, seed + i, {"object": name})["is_success"]
                             for i in range(n_trials)]))
        for name in objects
    }
