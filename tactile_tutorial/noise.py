"""The pose-noise model: how wrong the object's pose estimate is, per episode and per step.

Like a camera whose depth error lies along its viewing axis, the default puts most of the error along x,
across the fingertip pads, which the finger joints see only as a small angle difference and the taxels see
directly. ``scale`` widens every sigma at once (training draws 1.5x wider errors than evaluation; the noise
sweeps vary it); it is given at construction and validated like the rest.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_tutorial.checks import check_number, check_vector


@dataclass(frozen=True)
class PoseNoise:
    """Per-episode estimate error ~ N(0, scale * sigma) per axis and N(0, scale * yaw_sigma) in yaw."""

    sigma: tuple[float, float, float] = (0.01, 0.003, 0.003)
    """standard deviation of the position error along x, y, z (m)."""
    yaw_sigma: float = 0.1
    """standard deviation of the yaw error (rad), for objects that have a yaw."""
    scale: float = 1.0
    """multiplies every sigma (1.0: the env's noise; training uses 1.5)."""
    jitter: float = 0.0
    """standard deviation of fresh noise added to the *observed* position estimate at every step (m)."""

    def __post_init__(self):
        object.__setattr__(self, "sigma", tuple(float(v) for v in check_vector("pose_noise", self.sigma, 3, low=0.0)))
        check_number("yaw_noise", self.yaw_sigma, low=0)
        check_number("noise_scale", self.scale, low=0)
        check_number("estimate_jitter", self.jitter, low=0)

    @property
    def position_sigma(self) -> np.ndarray:
        """The scaled per-axis sigma (m)."""
        return self.scale * np.asarray(self.sigma)

    @property
    def scaled_yaw_sigma(self) -> float:
        return self.scale * self.yaw_sigma

    def sample(self, rng: np.random.Generator, has_yaw: bool) -> np.ndarray:
        """One episode's error (x, y, z in m, yaw in rad; yaw 0 for an object without one)."""
        error = rng.normal(0.0, self.position_sigma)
        yaw = rng.normal(0.0, self.scaled_yaw_sigma) if has_yaw else 0.0
        return np.array([*error, yaw])

    def observe(self, estimate: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The estimate as observed at one step: with ``jitter`` on its position, else unchanged."""
        estimate = estimate.copy()
        if self.jitter:
            estimate[:3] += rng.normal(0.0, self.jitter, 3)
        return estimate
