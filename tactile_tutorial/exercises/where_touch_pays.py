"""Checker for notebook 10 (where touch pays): where a success curve falls to a given rate."""
from __future__ import annotations

from tactile_tutorial.exercises.checking import run_cases, scalar_judgement
from tactile_tutorial.learn.statistics import crossing_level


def crossing_reference(levels, success, target):
    """``statistics.crossing_level``: the first level where the curve falls to ``target`` (linear between levels)."""
    return crossing_level(levels, success, target)


def _cases():
    """Named (levels, success, target) cases; each catches a mistake a wrong answer tends to make."""
    return {
        "between two levels": ([0.5, 1.0, 2.0, 3.0], [0.99, 0.95, 0.80, 0.60], 0.89),
        "unevenly spaced levels": ([0.25, 0.5, 1.0, 2.0, 3.0], [1.0, 0.99, 0.9, 0.7, 0.5], 0.82),
        "exactly at a level, and level after": ([0.5, 1.0, 2.0], [0.99, 0.9, 0.9], 0.9),
        "a curve that dips, recovers and falls again": ([0.5, 1.0, 1.5, 2.0, 3.0], [0.95, 0.85, 0.92, 0.8, 0.5], 0.88),
        "already below at the first level": ([1.0, 2.0], [0.7, 0.5], 0.8),
        "never that low": ([0.5, 1.0, 2.0], [1.0, 0.99, 0.97], 0.9),
    }


HINTS = (("between", " (interpolate linearly between the two levels the curve falls between, not the nearest "
                     "level)"),
         ("dips", " (the *first* time the curve reaches the target, not the last)"),
         ("already", " (a curve that starts at or below the target crosses at the first level)"),
         ("never", " (a curve that never falls that low has no crossing: return None)"),
         ("exactly", " (reaching the target counts: at or below)"))


def check_crossing(fn) -> bool:
    """Compare ``fn(levels, success, target)`` with the reference on six curves."""
    def judge(name, args, got):
        want = crossing_reference(*args)
        if want is None:
            return None if got is None else f"returned {got!r}, expected None{dict(HINTS)['never']}"
        if got is None:
            return f"returned None, expected {want!r}" + next((h for k, h in HINTS if k in name), "")
        return scalar_judgement(name, got, want, HINTS, " (one level: a number)")

    return run_cases("crossing", _cases(), fn, judge)
