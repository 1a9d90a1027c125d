"""Checker for notebook 03 (friction): the block on an incline."""
from __future__ import annotations

import numpy as np

from tactile_tutorial.exercises.checking import compare


def incline_acceleration_reference(theta: float, mu: float, g: float = 9.81) -> float:
    """Down-slope acceleration (m/s^2) of a block released at rest on a slope of angle ``theta`` (rad).

    Coulomb friction: the block stays put while the down-slope pull ``m g sin(theta)`` is at most the
    largest friction ``mu m g cos(theta)``, i.e. while ``tan(theta) <= mu``; beyond that it slides with the
    kinetic friction ``mu F_n`` opposing its motion, so ``a = g (sin(theta) - mu cos(theta))``.
    """
    if np.tan(theta) <= mu:
        return 0.0
    return float(g * (np.sin(theta) - mu * np.cos(theta)))


CASES = [
    (float(np.radians(10.0)), 0.5),       # well below the onset
    (float(np.radians(26.0)), 0.5),       # just below atan(0.5) = 26.57 deg
    (float(np.radians(27.0)), 0.5),       # just above
    (float(np.radians(40.0)), 0.5),
    (float(np.radians(30.0)), 0.0),       # frictionless: g sin(theta)
    (float(np.radians(45.0)), 1.0),       # exactly at the onset: stays put
    (float(np.radians(60.0)), 1.2, 1.62),  # on the Moon
]


def check_incline_acceleration(fn) -> bool:
    """Compare ``fn(theta, mu[, g])`` with the reference on slopes below, at and above the onset."""
    return compare("incline_acceleration", fn, incline_acceleration_reference, CASES, rtol=1e-6, atol=1e-9)
