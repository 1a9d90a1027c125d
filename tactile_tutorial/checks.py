"""Argument checks shared by the library: a bad value raises ``ValueError`` (``TypeError`` for an object of
the wrong kind) naming the parameter, the value and what is allowed, before anything reaches numpy, MuJoCo
or SB3. ``docs/bad_inputs.md`` lists every bad input the tests try and the message each gives."""
from __future__ import annotations

import math
import numbers
import types

import numpy as np


def shown(value, limit: int = 120) -> str:
    """``repr(value)``, shortened to ``limit`` characters (a long array or dict stays readable in a message)."""
    text = f"<module {value.__name__!r}>" if isinstance(value, types.ModuleType) else " ".join(repr(value).split())
    return text if len(text) <= limit else text[: limit - 5] + " ...)"


def check_number(name: str, value, low: float | None = None, high: float | None = None,
                 low_open: bool = False, integer: bool = False) -> None:
    """Raise unless ``value`` is a finite real number (an integer if ``integer``) within the bounds.

    ``low`` is inclusive unless ``low_open``; ``high`` is inclusive. Booleans are not numbers here.
    """
    cls = type(value)
    if cls is int or (cls is float and not integer):   # the common case, without the ABCs and numpy (per step)
        ok = cls is int or math.isfinite(value)
    else:
        ok = (isinstance(value, numbers.Integral if integer else numbers.Real)
              and not isinstance(value, (bool, np.bool_)) and bool(np.isfinite(value)))
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:       # the message is built only now: checks sit on the env's per-step path
        kind = "an integer" if integer else "a finite number"
        bounds = []
        if low is not None:
            bounds.append(f"{'>' if low_open else '>='} {low:g}")
        if high is not None:
            bounds.append(f"<= {high:g}" if not integer or abs(high) < 1e6 else f"<= {int(high):,}")
        allowed = f"allowed: {kind}" + (" " + " and ".join(bounds) if bounds else "")
        raise ValueError(f"{name}={shown(value)} is invalid: {allowed}")


def check_vector(name: str, value, size: int, low: float | None = None, allowed: str | None = None) -> np.ndarray:
    """``value`` as a float array of ``size`` finite numbers (each >= ``low`` if given), else ``ValueError``
    (saying ``allowed`` is allowed, if given)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = None
    ok = array is not None and not isinstance(value, str) and array.shape == (size,) and bool(np.isfinite(array).all())
    if ok and low is not None:
        ok = bool((array >= low).all())
    if not ok:
        bound = f", each >= {low:g}" if low is not None else ""
        allowed = allowed or f"{size} finite number{'s' if size != 1 else ''}{bound}"
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: {allowed}")
    return array


def check_array(name: str, value, ndim: int | None = None, min_ndim: int | None = None, low: float | None = None,
                what: str = "numbers") -> np.ndarray:
    """``value`` as a float array of finite numbers (of ``ndim`` dimensions, or at least ``min_ndim``; each >=
    ``low`` if given), else ``ValueError`` saying which of these it is not."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: an array of finite {what}") from None
    if isinstance(value, str):
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: an array of finite {what}")
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name} of shape {array.shape} is invalid: allowed: a {ndim}-D array of {what}")
    if min_ndim is not None and array.ndim < min_ndim:
        raise ValueError(f"{name} of shape {array.shape} is invalid: allowed: an array of at least {min_ndim} "
                         f"dimensions (..., rows, cols) of {what}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: finite {what} (it holds NaN or inf)")
    if low is not None and array.size and array.min() < low:
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: {what} >= {low:g} (its minimum is "
                         f"{array.min():g})")
    return array


def check_choice(name: str, value, allowed) -> None:
    try:
        ok = value in allowed
    except TypeError:  # an unhashable value asked of a dict or set
        ok = False
    if not ok:
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: one of {list(allowed)}")


def check_flag(name: str, value) -> None:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: True or False")


def check_name(name: str, value) -> None:
    """A name MuJoCo or a registry will hold: a non-empty string."""
    if not isinstance(value, str) or not value:
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: a non-empty string")


def check_mask(name: str, value) -> None:
    """A MuJoCo contact bit mask (``contype``, ``conaffinity``): an integer in [0, 2**31)."""
    if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)) or not 0 <= value < 2**31:
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: an integer bit mask in [0, 2**31)")


def check_instance(name: str, value, cls, allowed: str | None = None) -> None:
    """``TypeError`` unless ``value`` is a ``cls`` (``allowed`` says what that is, for the message)."""
    if not isinstance(value, cls):
        raise TypeError(f"{name}={shown(value)} is invalid: allowed: {allowed or cls.__name__}")


def check_rng(name: str, value) -> None:
    """A seeded ``np.random.Generator`` (the global ``np.random`` or a ``RandomState`` would not repeat)."""
    check_instance(name, value, np.random.Generator, "a np.random.Generator, e.g. np.random.default_rng(seed)")


def check_model_data(where: str, model, data) -> None:
    """``model`` an ``MjModel`` and ``data`` an ``MjData`` made from it (checked by its array sizes)."""
    import mujoco

    check_instance(f"{where}: model", model, mujoco.MjModel, "a mujoco.MjModel")
    check_instance(f"{where}: data", data, mujoco.MjData, "a mujoco.MjData (mujoco.MjData(model))")
    sizes = {"nq": (data.qpos.size, model.nq), "nv": (data.qvel.size, model.nv), "nu": (data.ctrl.size, model.nu),
             "nbody": (data.xpos.shape[0], model.nbody), "ngeom": (data.geom_xpos.shape[0], model.ngeom),
             "nsensordata": (data.sensordata.size, model.nsensordata)}
    differ = {k: v for k, v in sizes.items() if v[0] != v[1]}
    if differ:
        detail = ", ".join(f"{k} {d} in data, {m} in model" for k, (d, m) in differ.items())
        raise ValueError(f"{where}: data is invalid: it was made for another model ({detail}); allowed: "
                         "mujoco.MjData(model) of this model")
