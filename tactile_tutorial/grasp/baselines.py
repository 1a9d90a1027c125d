"""Scripted policies that frame the learning problem: the floor and the ceiling a learned policy sits between.

- ``planned_pose_policy``: trusts the estimate; the default motion grasps where the object is believed to be.
- ``oracle_policy``: knows the true pose error and uses the recenter window to move the hand onto the true
  pose before the full grasp. It is what perfect information is worth with this hand and schedule.

Both follow the policy protocol of ``tactile_tutorial.grasp.rollout``: ``policy(obs, env) -> action``; score them with
``evaluation.success_rates``.
"""
from __future__ import annotations

import numpy as np


def planned_pose_policy(obs, env) -> np.ndarray:
    """No correction: close at the planned (noisy) pose."""
    return np.zeros(env.action_space.shape, dtype=np.float32)


def oracle_policy(obs, env) -> np.ndarray:
    """During the recenter phase, move the hand onto the object's true pose *now*, as fast as allowed.

    "Now", not at the start: the probe may have nudged the object, and the oracle knows where it went.
    """
    env = env.unwrapped
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    if env.phase == "recenter":
        remaining = env.grasp_correction_to_truth() - env.hand_correction
        action[:4] = np.clip(remaining / env.action_scale[:4], -1.0, 1.0)
    return action


def with_oracle_recenter(policy):
    """``policy`` everywhere but in the recenter phase, where the oracle's hand actions (entries 0-3) replace its
    own: perfect information for that one decision (notebooks 08 and 10). ``policy(obs, env) -> action``."""
    if not callable(policy):
        raise TypeError(f"with_oracle_recenter: policy={policy!r} is invalid: allowed: a policy, policy(obs, env) -> action")

    def act(obs, env):
        action = np.array(policy(obs, env), dtype=np.float32)
        if env.unwrapped.phase == "recenter":
            action[:4] = oracle_policy(obs, env)[:4]
        return action
    return act
