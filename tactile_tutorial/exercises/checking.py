"""Shared comparison and reporting for the exercise checkers: ``report`` prints and returns a verdict,
``compare`` runs the reader's function against a reference, ``run_cases`` runs named cases,
``scalar_judgement`` judges one number, ``is_number`` and ``shown_number`` read and show one."""
from __future__ import annotations

import numpy as np


def report(name: str, failures: list[str]) -> bool:
    if failures:
        print(f"{name}: not yet. " + "; ".join(failures[:3]))
        return False
    print(f"{name}: correct!")
    return True


def compare(name, fn, reference, cases, rtol=1e-6, atol=1e-12) -> bool:
    """Run ``fn`` and ``reference`` on each argument tuple in ``cases`` and compare the results."""
    failures = []
    for args in cases:
        try:
            got = fn(*args)
        except Exception as exc:  # the reader's code may raise anything; report it, do not crash
            failures.append(f"{name}{args} raised {type(exc).__name__}: {exc}")
            continue
        want = reference(*args)
        if not _close(got, want, rtol, atol):
            failures.append(f"{name}{args} returned {got!r}, expected {want!r}")
    return report(name, failures)


def _close(got, want, rtol, atol) -> bool:
    """``got`` is numbers of ``want``'s shape, each close to it (an array never passes for a scalar, nor
    does text, None or a complex number: anything that is not real numbers is simply not close)."""
    if got is None or isinstance(got, (str, bytes)):
        return False
    try:
        got = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return False
    return got.shape == np.shape(want) and bool(np.allclose(got, want, rtol=rtol, atol=atol))


def run_cases(label: str, cases: dict, call, judge) -> bool:
    """Run the reader's ``call(*args)`` on each named case; ``judge(name, args, got)`` returns ``None`` when
    the result is right, else what is wrong (with a hint). A raising ``call`` is reported, never a crash."""
    failures = []
    for name, args in cases.items():
        try:
            got = call(*args)
        except Exception as exc:  # the reader's code may raise anything; report it, do not crash
            failures.append(f"{name}: raised {type(exc).__name__}: {exc}")
            continue
        try:
            problem = judge(name, args, got)
        except Exception as exc:  # a result the judge cannot even compare (wrong type, shape, ...)
            problem = f"returned {got!r}, which cannot be compared with the answer ({type(exc).__name__}: {exc})"
        if problem:
            failures.append(f"{name}: {problem}")
    return report(label, failures)


def is_number(value) -> bool:
    """``value`` is one finite real number (not text, not None, not a bool, not an array of several)."""
    if value is None or isinstance(value, (str, bytes, bool, np.bool_)):
        return False
    try:
        return np.ndim(value) == 0 and bool(np.isfinite(float(value)))
    except (TypeError, ValueError):
        return False


def shown_number(value) -> str:
    """A number as a message shows it, without float noise (``1.4``, not ``1.4000000000000004``)."""
    return f"{float(value):.6g}" if is_number(value) else repr(value)


def scalar_judgement(name: str, got, want: float, name_hints=(), not_a_number_hint: str = ""):
    """A judge's answer for a scalar exercise: ``None`` when ``got`` is one number close to ``want``, else
    what is wrong, with the hint of the first ``(substring, hint)`` in ``name_hints`` found in the case's
    name, or ``not_a_number_hint`` when ``got`` is not a single number."""
    if _close(got, want, rtol=1e-9, atol=1e-12):
        return None
    hint = next((text for key, text in name_hints if key in name), "")
    if not hint and got is not None and not isinstance(got, (str, bytes)) and np.ndim(got) != 0:
        hint = not_a_number_hint
    return f"returned {got!r}, expected {want!r}{hint}"
