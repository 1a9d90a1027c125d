"""Checker for notebook 09 (sensor designs): the contact radius of a sphere pressed into a bed of taxel springs."""
from __future__ import annotations

import numpy as np

from tactile_tutorial.exercises.checking import is_number, run_cases
from tactile_tutorial.touch.fidelity import winkler_patch_radius


def patch_radius_reference(load: float, stiffness: float, pitch: float, radius: float) -> float:
    """``fidelity.winkler_patch_radius``: ``(4 R F / (pi kappa))^(1/4)`` with ``kappa = stiffness / pitch^2``."""
    return winkler_patch_radius(load, stiffness, pitch, radius)


def _cases():
    """Named (load, stiffness, pitch, radius) cases; each catches a mistake a wrong answer tends to make."""
    return {
        "the default pad, 2 N, 5 mm sphere": (2.0, 400.0, 0.004, 0.005),
        "a light touch, 0.1 N": (0.1, 400.0, 0.004, 0.005),        # the exponent shows at small loads
        "stiffer springs (4000 N/m)": (2.0, 4000.0, 0.004, 0.005),
        "a finer pitch (2 mm)": (2.0, 400.0, 0.002, 0.005),         # catches stiffness used as kappa
        "a big sphere (R = 5 cm)": (2.0, 400.0, 0.004, 0.05),
    }


def check_patch_radius(fn) -> bool:
    """Compare ``fn(load, stiffness, pitch, radius)`` (m) with the reference on five rigs."""
    def judge(name, args, got):
        want = patch_radius_reference(*args)
        if not is_number(got):          # text, None, several numbers: not a radius, even if it parses as one
            return f"returned {got!r}, expected one number, a radius in m"
        got = float(got)
        if np.isclose(got, want, rtol=1e-6):
            return None
        load, stiffness, pitch, radius = args
        hint = ""
        if np.isclose(got, (3 * load * radius / (4 * stiffness / pitch**2)) ** (1 / 3), rtol=1e-3):
            hint = " (that is Hertz's cube root for a half-space: springs that do not pull on their neighbours "\
                   "give a fourth root)"
        elif np.isclose(got, (4 * radius * load / (np.pi * stiffness)) ** 0.25, rtol=1e-3):
            hint = " (the bed's modulus is the stiffness per cell area, stiffness / pitch^2)"
        return f"returned {got:.6g} m, expected {want:.6g} m{hint}"

    return run_cases("patch_radius", _cases(), fn, judge)
