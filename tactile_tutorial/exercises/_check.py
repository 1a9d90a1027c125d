"""Shared comparison and reporting for the exercise checkers."""
from __future__ import annotations

import numpy as np


def _report(name: str, failures: list[str]) -> bool:
    if failures:
        print(f"{name}: not yet. " + "; ".join(failures[:3]))
        return False
    print(f"{name}: correct!")
    return True


def _compare(name, fn, reference, cases, rtol=1e-6, atol=1e-12) -> bool:
    """Run ``fn`` and ``reference`` on each argument tuple in ``cases`` and compare the results."""
    failures = []
    for args in cases:
        try:
            got = fn(*args)
        except Exception as exc:  # the reader's code may raise anything; report it, do not crash
            failures.append(f"{name}{args} raised {type(exc).__name__}: {exc}")
            continue
        want = reference(*args)
        if got is None or not np.allclose(np.asarray(got, dtype=float), want, rtol=rtol, atol=atol):
            failures.append(f"{name}{args} returned {got!r}, expected {want!r}")
    return _report(name, failures)


def _check_cases(label: str, cases: dict, call, judge) -> bool:
    """Run the reader's ``call(*args)`` on each named case; ``judge(name, args, got)`` returns ``None`` when
    the result is right, else what is wrong (with a hint). A raising ``call`` is reported, never a crash."""
    failures = []
    for name, args in cases.items():
        try:
            got = call(*args)
        except Exception as exc:  # the reader's code may raise anything; report it, do not crash
            failures.append(f"{name}: raised {type(exc).__name__}: {exc}")
            continue
        problem = judge(name, args, got)
        if problem:
            failures.append(f"{name}: {problem}")
    return _report(label, failures)
