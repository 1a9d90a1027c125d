"""Checker for notebook 07's exercise (PPO training): the clipped surrogate objective.

Reading a run's logs is ``tactile_tutorial.learn.runs``; binning, seed curves, the paper's training phases and its
convergence criterion are ``tactile_tutorial.learn.learning_curves``.
"""
from __future__ import annotations

import numpy as np

from tactile_tutorial.exercises.checking import run_cases, scalar_judgement


# --------------------------------------------------------------------------------------------- exercise
def clipped_surrogate_reference(ratio, advantage, clip_range: float = 0.2) -> float:
    """PPO's clipped surrogate objective (to be *maximised*), the mean over the samples of
    ``min(r A, clip(r, 1 - eps, 1 + eps) A)``; ``ratio`` r = pi_new(a|s) / pi_old(a|s)."""
    r, a = np.asarray(ratio, dtype=float), np.asarray(advantage, dtype=float)
    return float(np.mean(np.minimum(r * a, np.clip(r, 1 - clip_range, 1 + clip_range) * a)))


def _sb3_loss(ratio, advantage, clip_range):
    """The policy loss exactly as stable-baselines3's PPO.train writes it (torch): minus the surrogate."""
    import torch

    r = torch.as_tensor(np.asarray(ratio, dtype=float))
    a = torch.as_tensor(np.asarray(advantage, dtype=float))
    loss_1 = a * r
    loss_2 = a * torch.clamp(r, 1 - clip_range, 1 + clip_range)
    return float(-torch.min(loss_1, loss_2).mean())


def _surrogate_cases():
    rng = np.random.default_rng(7)
    return {
        "ratios inside the clip range, positive advantages": ([0.9, 1.0, 1.1], [1.0, 2.0, 0.5], 0.2),
        "a large ratio with a positive advantage (clipped at 1 + eps)": ([1.5], [2.0], 0.2),
        "a small ratio with a positive advantage (not clipped: min keeps r A)": ([0.5], [2.0], 0.2),
        "a small ratio with a negative advantage (clipped at 1 - eps)": ([0.5], [-1.0], 0.2),
        "a large ratio with a negative advantage (not clipped: min keeps r A)": ([1.6], [-1.0], 0.2),
        "clip_range 0.1": ([0.7, 1.05, 1.3], [1.0, -1.0, 1.0], 0.1),
        "random ratios and advantages, eps 0.2": (np.exp(rng.normal(0, 0.3, 64)), rng.normal(0, 1, 64), 0.2),
    }


def check_clipped_surrogate(fn) -> bool:
    """Check ``fn(ratio, advantage, clip_range) -> float`` (the mean clipped surrogate) on cases that each
    catch one mistake, against the reference and against stable-baselines3's own formula."""
    cases = _surrogate_cases()
    for r, a, eps in cases.values():
        assert np.isclose(clipped_surrogate_reference(r, a, eps), -_sb3_loss(r, a, eps), rtol=1e-12, atol=1e-12)

    hints = (("not clipped", " (take the min of r A and clip(r) A: the clip only ever removes an incentive)"),
             ("clipped at", " (clip the ratio to [1 - eps, 1 + eps] before multiplying by A)"))

    def judge(name, args, got):
        return scalar_judgement(name, got, clipped_surrogate_reference(*args), hints,
                                 not_a_number_hint=" (return the mean over the samples, a single number)")

    return run_cases("clipped_surrogate", cases,
                        lambda r, a, eps: fn(np.array(r, dtype=float), np.array(a, dtype=float), eps), judge)
