"""Argument checks shared by the configs: a bad value raises ``ValueError`` naming the parameter, the value
and what is allowed, before anything reaches numpy, MuJoCo or SB3."""
from __future__ import annotations

import numbers

import numpy as np


def check_number(name: str, value, low: float | None = None, high: float | None = None,
                 low_open: bool = False, integer: bool = False) -> None:
    """Raise unless ``value`` is a finite real number (an integer if ``integer``) within the bounds.

    ``low`` is inclusive unless ``low_open``; ``high`` is inclusive. Booleans are not numbers here.
    """
    kind = "an integer" if integer else "a finite number"
    bounds = []
    if low is not None:
        bounds.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        bounds.append(f"<= {high:g}")
    allowed = f"allowed: {kind}" + (" " + " and ".join(bounds) if bounds else "")
    ok = isinstance(value, numbers.Integral if integer else numbers.Real) and not isinstance(value, bool)
    ok = ok and bool(np.isfinite(value))
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        raise ValueError(f"{name}={value!r} is invalid: {allowed}")


def check_vector(name: str, value, size: int, low: float | None = None) -> np.ndarray:
    """``value`` as a float array of ``size`` finite numbers (each >= ``low`` if given), else ``ValueError``."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = None
    ok = array is not None and array.shape == (size,) and bool(np.isfinite(array).all())
    if ok and low is not None:
        ok = bool((array >= low).all())
    if not ok:
        bound = f", each >= {low:g}" if low is not None else ""
        raise ValueError(f"{name}={value!r} is invalid: allowed: {size} finite numbers{bound}")
    return array


def check_choice(name: str, value, allowed) -> None:
    if value not in allowed:
        raise ValueError(f"{name}={value!r} is invalid: allowed: one of {list(allowed)}")
