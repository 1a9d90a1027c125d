"""Checker for notebook 06's exercise (reward design): the paper's contact term (its T, N_c in the
notebooks) from the pad forces.

The reference calls the library's own ``reward.fingertips_in_contact``; the analysis the notebook does around
it (raw terms, re-weighting, where the policy may act) lives in ``tactile_tutorial.grasp.reward``,
``tactile_tutorial.grasp.schedule`` and ``tactile_tutorial.grasp.rollout``.
"""
from __future__ import annotations

import numpy as np

from tactile_tutorial.exercises.checking import run_cases, scalar_judgement
from tactile_tutorial.grasp.reward import RewardConfig, fingertips_in_contact

CONTACT_THRESHOLD = RewardConfig().contact_threshold
"""the threshold the env uses (N)."""


# --------------------------------------------------------------------------------------------- exercise
def contact_term_reference(pad_forces, beta: float = 1.0) -> float:
    """The paper's contact term beta * N_c (the paper's T): N_c counts the fingertips whose pad's *total* normal
    force exceeds the reward's ``contact_threshold`` (strictly). ``pad_forces``: (pads, rows, cols) taxel forces in newtons."""
    return float(beta * fingertips_in_contact(np.asarray(pad_forces, dtype=float), CONTACT_THRESHOLD))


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
    one_pad_many[1] = 0.5                   # one pad fully lit: N_c = 1, not 9
    split = np.zeros((3, 3, 3))
    split[:, 0, 0] = 0.6 * t                # every pad below, all three together above: N_c = 0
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
    """Check ``fn(pad_forces, beta) -> beta * N_c`` on edge cases and, when given, on an episode's logged pad
    forces (``episode_forces``: (steps, 3, rows, cols)) against the env's logged contact term."""
    cases = dict(_cases())
    if episode_forces is not None:
        for k, forces in enumerate(episode_forces):
            cases[f"step {k} of the logged episode"] = (forces, beta)

    hints = (("taxels are each below", " (threshold each pad's total force, not single taxels)"),
             ("exactly at", " (in contact means strictly above the threshold)"),
             ("every taxel lit", " (N_c counts fingertips, not taxels)"),
             ("their sum above", " (sum over each pad's taxels, not over all pads)"))

    def judge(name, args, got):
        want = contact_term_reference(*args)
        if episode_contact is not None and name.startswith("step "):
            want = float(episode_contact[int(name.split()[1])])
        return scalar_judgement(name, got, want, hints)

    return run_cases("contact_term", cases, lambda forces, b: fn(np.array(forces), b), judge)
