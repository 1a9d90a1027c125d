"""Checker for notebook 10 (where touch pays): where a success curve falls to a given rate."""
from __future__ import annotations

from tactile_tutorial.exercises.checking import is_number, run_cases, shown_number
from tactile_tutorial.learn.statistics import crossing_level


def crossing_reference(levels, success, target):
    """``statistics.crossing_level``: the first level where the curve falls to ``target`` (linear between levels)."""
    return crossing_level(levels, success, target)


def _cases():
    """Named (levels, success, target) cases; each catches a mistake a wrong answer tends to make."""
    return {
        "between two levels": ([0.5, 1.0, 2.0, 3.0], [0.99, 0.95, 0.80, 0.60], 0.89),
        "a third of the way between two levels": ([0.5, 1.0, 2.0], [0.99, 0.95, 0.80], 0.9),
        "unevenly spaced levels": ([0.25, 0.5, 1.0, 2.0, 3.0], [1.0, 0.99, 0.9, 0.7, 0.5], 0.82),
        "exactly at a level, and level after": ([0.5, 1.0, 2.0], [0.99, 0.9, 0.9], 0.9),
        "exactly at the target at the first level, then above it": ([0.5, 1.0, 2.0], [0.9, 0.95, 0.5], 0.9),
        "a curve that dips, recovers and falls again": ([0.5, 1.0, 1.5, 2.0, 3.0], [0.95, 0.85, 0.92, 0.8, 0.5], 0.88),
        "already below at the first level": ([1.0, 2.0], [0.7, 0.5], 0.8),
        "never that low": ([0.5, 1.0, 2.0], [1.0, 0.99, 0.97], 0.9),
    }


def _segments(levels, success):
    return zip(zip(levels, success), zip(levels[1:], success[1:]))


def _nearest_level(levels, success, target):
    return next((x for x, y in zip(levels, success) if y <= target), None)


def _last_crossing(levels, success, target):
    found = None
    for (x0, y0), (x1, y1) in _segments(levels, success):
        if y0 > target >= y1:
            found = x0 + (y0 - target) / (y0 - y1) * (x1 - x0)
    return found if found is not None or success[0] > target else levels[0]


def _strictly_below(levels, success, target):
    if success[0] < target:
        return levels[0]
    for (x0, y0), (x1, y1) in _segments(levels, success):
        if y1 < target:
            return x0 + (y0 - target) / (y0 - y1) * (x1 - x0)
    return None


WRONG = (
    (_nearest_level, " (interpolate linearly between the two levels the curve falls between, not the first level "
                     "at or below the target)"),
    (_last_crossing, " (the *first* time the curve reaches the target, not the last)"),
    (_strictly_below, " (reaching the target counts: at or below, also at the first level)"),
    (lambda levels, success, target: None if (r := crossing_level(levels, success, target)) is None else round(r, 2),
     " (return the crossing itself, not rounded)"),
    (lambda levels, success, target: crossing_level(levels, success, target) or levels[-1],
     " (a curve that never falls that low has no crossing: return None)"),
)
"""known wrong answers and what each gets wrong: a wrong result is matched against them, so the hint says what
this answer did, not what the case was about."""


def _hint(args, got, want) -> str:
    for formula, hint in WRONG:
        wrong = formula(*args)
        if wrong != want and (wrong is None and got is None or wrong is not None and is_number(got)
                              and abs(float(got) - wrong) <= 1e-9 * max(1.0, abs(wrong))):
            return hint
    if want is None:
        return " (a curve that never falls that low has no crossing: return None)"
    return " (the first level where the curve is at or below the target, linear between the levels around it)"


def check_crossing(fn) -> bool:
    """Compare ``fn(levels, success, target)`` with the reference on eight curves."""
    def judge(name, args, got):
        want = crossing_reference(*args)
        if want is None and got is None:
            return None
        if want is not None and is_number(got) and abs(float(got) - want) <= 1e-9 * max(1.0, abs(want)):
            return None
        if got is not None and not is_number(got):
            return f"returned {got!r}, expected one number (a level) or None"
        return f"returned {shown_number(got)}, expected {shown_number(want)}{_hint(args, got, want)}"

    return run_cases("crossing", _cases(), fn, judge)
