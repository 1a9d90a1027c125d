"""The one fast-mode switch of the tutorial.

Tests and CI set ``TACTILE_TUTORIAL_FAST=1``; a reader who opens JupyterLab gets the full budgets. Fast mode
only shrinks budgets (trials, steps, frames); it never skips an assertion. Every expensive knob in a notebook
is one visible line, ``n = budget(full=..., fast=..., name="n")``, that prints which value it took.
"""
from __future__ import annotations

import os

FAST_ENV = "TACTILE_TUTORIAL_FAST"
_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"", "0", "false", "no", "off"}


def fast_mode() -> bool:
    """True when ``TACTILE_TUTORIAL_FAST`` is set to 1/true/yes/on."""
    value = os.environ.get(FAST_ENV, "").strip().lower()
    if value in _TRUE:
        return True
    if value in _FALSE:
        return False
    raise ValueError(
        f"{FAST_ENV}={os.environ[FAST_ENV]!r} is not understood; use one of "
        f"{sorted(_TRUE)} for fast mode or {sorted(_FALSE - {''})} for full mode"
    )


def budget(full, fast, name: str | None = None, verbose: bool = True):
    """Return ``fast`` in fast mode and ``full`` otherwise, and say which one was taken.

    >>> n_steps = budget(full=2000, fast=200, name="n_steps")   # doctest: +SKIP
    n_steps = 200  (fast mode; full value 2000)
    """
    _check_budget(full, fast, name, verbose)
    is_fast = fast_mode()
    value = fast if is_fast else full
    if verbose and name:
        mode = f"fast mode; full value {full!r}" if is_fast else f"full mode; fast value {fast!r}"
        print(f"{name} = {value!r}  ({mode})")
    return value


def _check_budget(full, fast, name, verbose) -> None:
    """``full`` and ``fast`` of one kind (two finite numbers, two flags, or two values of one type such as two
    lists), ``name`` a string or None, ``verbose`` a flag; else ``ValueError`` naming them."""
    import math
    import numbers

    def kind(value):
        if isinstance(value, bool):
            return "flag"
        if isinstance(value, numbers.Real):
            return "number" if math.isfinite(value) else None
        return type(value)

    kinds = (kind(full), kind(fast))
    if None in kinds or kinds[0] != kinds[1]:
        raise ValueError(f"budget: full={full!r}, fast={fast!r} are invalid: allowed: the same kind of value for "
                         "both: two finite numbers, two flags (True/False) or two values of one type (two lists)")
    if name is not None and (not isinstance(name, str) or not name):
        raise ValueError(f"budget: name={name!r} is invalid: allowed: None or the knob's name, a string")
    if not isinstance(verbose, bool):
        raise ValueError(f"budget: verbose={verbose!r} is invalid: allowed: True or False")
