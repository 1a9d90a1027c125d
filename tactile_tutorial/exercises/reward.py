"""Notebook 06 (reward design): log an episode's reward terms once, re-weight them offline, and the exercise's
checker (the paper's contact term T from the pad forces).

The physics never reads the reward, so one episode logged with unit weights and no caps (``RAW_WEIGHTS``)
holds every raw quantity the reward is built from; ``reweight`` turns it into the terms of any
``RewardWeights`` exactly (the notebook asserts this against the env), which makes weight sweeps free.
``acting_phases``/``effective_actions`` say where the env let the policy's actions act (``hand_phases``,
``finger_phases``), and ``action_rate`` measures jitter, which the reward does not price.
"""
from __future__ import annotations

import numpy as np

from tactile_tutorial.exercises._check import _check_cases, _scalar_judgement
from tactile_tutorial.grasp_env import CONTACT_THRESHOLD, PHASES, RewardWeights, TactileGraspEnv

TERMS = ("contact", "hand_displacement", "finger_deviation", "object_position", "object_orientation", "lift",
         "success")
"""the order of the columns of a logged ``terms`` array (the keys of ``info["reward_terms"]``)."""

RAW_WEIGHTS = RewardWeights(beta=1.0, gamma=1.0, fjoint=1.0, position=1.0, orientation=1.0, cap=np.inf,
                            lift=1.0, success=1.0)
"""unit weights and no cap: each logged term is then the raw quantity (count, metres, radians, 0/1)."""


def log_episode(env: TactileGraspEnv, policy, seed: int, options: dict | None = None,
                frames=0) -> dict:
    """Run one episode and keep every step's reward terms.

    Returns a dict: ``terms`` (steps, 7) in the order of ``TERMS``; ``reward`` (steps,) as ``env.step``
    returned it; ``phase`` (steps,) the phase index of each step (``grasp_env.PHASES``); ``actions``
    (steps, 10); ``forces`` (steps, 3, rows, cols) the pad forces after each step; ``info`` the last
    step's info; ``terminated`` and ``truncated`` as the last ``env.step`` returned them (the env reports
    the schedule's end as ``terminated``; only ``info["physics_error"]`` marks an early end); ``return`` the
    summed reward. With ``frames`` an int n > 0 (a frame after every n-th step)
    or a sequence of step indices, also ``frames``, the rendered frames (always including the last step),
    and ``frame_steps``, their step indices (the env needs ``render_mode="rgb_array"``; a frame costs
    ~0.15 s on a CPU, far more than a step).
    """
    base = env.unwrapped
    obs, info = env.reset(seed=seed, options=options)
    every = int(frames) if np.ndim(frames) == 0 else 0
    chosen = set() if np.ndim(frames) == 0 else {int(k) for k in frames}
    terms, rewards, phases, actions, forces, pictures, picture_steps, done = [], [], [], [], [], [], [], False
    while not done:
        phases.append(int(base.phase_of_step[base._step]))
        action = np.asarray(policy(obs, env), dtype=np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        terms.append([info["reward_terms"][k] for k in TERMS])
        rewards.append(reward)
        actions.append(action)
        forces.append(base.pad_forces())
        done = terminated or truncated
        k = len(terms) - 1
        if (every or chosen) and (done or (k % every == 0 if every else k in chosen)):
            pictures.append(env.render())
            picture_steps.append(k)
    out = {"terms": np.array(terms, dtype=float), "reward": np.array(rewards), "phase": np.array(phases),
           "actions": np.array(actions), "forces": np.array(forces), "info": info,
           "return": float(np.sum(rewards)), "terminated": bool(terminated), "truncated": bool(truncated)}
    if picture_steps:
        out["frames"], out["frame_steps"] = pictures, np.array(picture_steps)
    return out


def acting_phases(env: TactileGraspEnv) -> dict[str, list[str]]:
    """The phases in which the policy's hand and finger actions take effect (``hand_phases``,
    ``finger_phases`` of the env): ``{"hand": [...], "fingers": [...]}``."""
    base = env.unwrapped
    return {"hand": [p for p, on in zip(PHASES, base._hand_mask) if on],
            "fingers": [p for p, on in zip(PHASES, base._finger_mask) if on]}


def effective_actions(env: TactileGraspEnv, episode: dict) -> np.ndarray:
    """The actions of a logged episode as the env applied them: zero where the env ignored them (the hand
    entries 0-3 outside ``hand_phases``, the finger entries 4-9 outside ``finger_phases``)."""
    acting = acting_phases(env)
    phase = np.asarray(episode["phase"])
    hand = np.isin(phase, [PHASES.index(p) for p in acting["hand"]])
    fingers = np.isin(phase, [PHASES.index(p) for p in acting["fingers"]])
    mask = np.concatenate([np.repeat(hand[:, None], 4, axis=1), np.repeat(fingers[:, None], 6, axis=1)], axis=1)
    return np.asarray(episode["actions"]) * mask


def action_rate(actions: np.ndarray) -> float:
    """How much an action sequence jitters: the summed |a_t - a_(t-1)| over steps and entries (what an
    action-rate penalty would charge, per unit weight)."""
    return float(np.abs(np.diff(np.asarray(actions, dtype=float), axis=0)).sum())


def reweight(raw: np.ndarray, weights: RewardWeights) -> np.ndarray:
    """The terms of ``weights`` from terms logged with ``RAW_WEIGHTS`` (same shape, columns as ``TERMS``).

    Every term is its weight times the raw quantity, except the object errors, which are capped first:
    the position error at ``cap`` metres and the orientation error at ``10 cap`` radians.
    """
    raw = np.asarray(raw, dtype=float)
    w = weights
    out = raw * np.array([w.beta, w.gamma, w.fjoint, 0.0, 0.0, w.lift, w.success])
    out[:, 3] = -w.position * np.minimum(-raw[:, 3], w.cap)
    out[:, 4] = -w.orientation * np.minimum(-raw[:, 4], 10 * w.cap)
    return out


# --------------------------------------------------------------------------------------------- exercise
def contact_term_reference(pad_forces, beta: float = 1.0) -> float:
    """The paper's contact term beta * T: T counts the fingertips whose pad's *total* normal force exceeds
    ``CONTACT_THRESHOLD`` (strictly). ``pad_forces``: (3, rows, cols) taxel forces in newtons."""
    totals = np.asarray(pad_forces, dtype=float).sum(axis=(1, 2))
    return float(beta * np.count_nonzero(totals > CONTACT_THRESHOLD))


def _cases():
    """Named (pad_forces, beta) cases: each catches one mistake."""
    t = CONTACT_THRESHOLD
    none = np.zeros((3, 3, 3))
    spread = np.zeros((3, 3, 3))
    spread[0] = 0.8 * t / 4                 # 9 taxels each below the threshold, their sum above it
    at_threshold = np.zeros((3, 3, 3))
    at_threshold[1, 1, 1] = t               # exactly at the threshold: not in contact (strictly greater)
    two = np.zeros((3, 3, 3))
    two[0, 1, 1], two[2, 0, 2] = 1.0, 0.3   # two pads pressed, one of them hard
    one_pad_many = np.zeros((3, 3, 3))
    one_pad_many[1] = 0.5                   # one pad fully lit: T = 1, not 9
    split = np.zeros((3, 3, 3))
    split[:, 0, 0] = 0.6 * t                # every pad below, all three together above: T = 0
    rng = np.random.default_rng(6)
    return {
        "no contact": (none, 1.0),
        "a pad whose taxels are each below the threshold but sum above it": (spread, 1.0),
        "a pad exactly at the threshold": (at_threshold, 1.0),
        "two pads pressed, beta = 2.5": (two, 2.5),
        "one pad with every taxel lit": (one_pad_many, 1.0),
        "three pads each below, their sum above": (split, 1.0),
        "random 3x4 pads, beta = 0.7": (rng.random((3, 3, 4)) * 0.03, 0.7),
    }


def check_contact_term(fn, episode_forces=None, episode_contact=None, beta: float = 1.0) -> bool:
    """Check ``fn(pad_forces, beta) -> beta * T`` on edge cases and, when given, on an episode's logged pad
    forces (``episode_forces``: (steps, 3, rows, cols)) against the env's logged contact term."""
    cases = dict(_cases())
    if episode_forces is not None:
        for k, forces in enumerate(episode_forces):
            cases[f"step {k} of the logged episode"] = (forces, beta)

    hints = (("each below", " (threshold each pad's total force, not single taxels)"),
             ("exactly at", " (in contact means strictly above the threshold)"),
             ("every taxel lit", " (T counts fingertips, not taxels)"),
             ("their sum above", " (sum over each pad's taxels, not over all pads)"))

    def judge(name, args, got):
        want = contact_term_reference(*args)
        if episode_contact is not None and name.startswith("step "):
            want = float(episode_contact[int(name.split()[1])])
        return _scalar_judgement(name, got, want, hints)

    return _check_cases("contact_term", cases, lambda forces, b: fn(np.array(forces), b), judge)
