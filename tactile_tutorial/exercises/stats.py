"""Checker for notebook 08's exercise (the comparative experiment): the Wilson score interval.

Loading the shipped runs is ``tactile_tutorial.learn.runs.load_runs``; recording decisions is
``tactile_tutorial.grasp.recording.DecisionRecorder``; the tests are ``tactile_tutorial.learn.statistics``.
"""
from __future__ import annotations

import math

import numpy as np

from tactile_tutorial.exercises.checking import report
from tactile_tutorial.learn.statistics import wilson_interval


# ------------------------------------------------------------------------------------------------ exercise
def wilson_interval_reference(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The reference: ``tactile_tutorial.learn.statistics.wilson_interval``."""
    return wilson_interval(successes, n, z)


def _wald(successes, n, z=1.959964):
    p = successes / n
    half = z * math.sqrt(p * (1 - p) / n)
    return p - half, p + half


def check_wilson_interval(fn) -> bool:
    """Compare ``fn(successes, n, z)`` with ``statistics.wilson_interval`` near 0 %, 50 % and 100 % and at
    several n and z; says so when the answer is the Wald interval instead."""
    cases = [(0, 10, 1.959964), (10, 10, 1.959964), (100, 100, 1.959964), (0, 100, 1.959964),
             (5, 10, 1.959964), (93, 100, 1.959964), (1, 3, 1.959964), (250, 300, 1.959964),
             (97, 100, 2.575829), (40, 50, 1.0)]
    failures = []
    for k, n, z in cases:
        want = wilson_interval(k, n, z)
        try:
            answer = fn(k, n, z)
        except Exception as exc:  # the reader's code may raise anything; report it, do not crash
            failures.append(f"wilson_interval({k}, {n}, z={z:g}) raised {type(exc).__name__}: {exc}")
            continue
        try:
            if isinstance(answer, (str, bytes)):
                raise TypeError
            got = tuple(float(v) for v in answer)
        except Exception:  # None, a single number, text, ...: not numbers to compare
            failures.append(f"wilson_interval({k}, {n}, z={z:g}) returned {answer!r}, expected two numbers "
                            f"(low, high) = ({want[0]:.4f}, {want[1]:.4f})")
            continue
        if len(got) != 2 or not np.allclose(got, want, rtol=1e-6, atol=1e-9):
            hint = ""
            if len(got) == 2 and np.allclose(got, _wald(k, n, z), atol=1e-9):
                hint = " (that is the Wald interval p +/- z sqrt(p(1-p)/n): it collapses to a point at 0 and n)"
            elif len(got) == 2 and np.allclose(got, wilson_interval(k, n, 1.959964), atol=1e-9):
                hint = " (use the z you are given, not always 1.96)"
            elif len(got) != 2:
                hint = f" (return two numbers, (low, high), not {len(got)})"
            shown = "(" + ", ".join(f"{v:.4f}" for v in got) + ")"
            failures.append(f"wilson_interval({k}, {n}, z={z:g}) returned {shown}, "
                            f"expected ({want[0]:.4f}, {want[1]:.4f}){hint}")
    return report("wilson_interval", failures)
