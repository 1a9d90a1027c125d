"""Checker for notebook 02's exercise: choose contact bit masks that produce a required contact matrix.

The scene has five kinds of geom: a static ``table``, ``object``\\ s to grasp, ``finger`` links, ``taxel``\\ s
and a calibration ``indenter`` (a probe that presses a pad wherever it is, passing through everything else).
``REQUIRED`` says which kinds must touch. The checker tests a reader's masks twice: with the bit-mask rule
(``tactile_tutorial.touch.contacts.affinity_allows``) for every pair of kinds, and in MuJoCo, where two geoms of
each kind (one table) all overlap and ``mj_forward`` reports who actually touches.
"""
from __future__ import annotations

import itertools

import mujoco
import numpy as np

from tactile_tutorial.exercises.checking import report
from tactile_tutorial.touch.contacts import affinity_allows, contact_pairs, overlap_spec

KINDS = ("table", "object", "finger", "taxel", "indenter")

#: which kinds must touch; every pair not listed here must NOT touch. ``table``-``table`` is not asked:
#: there is only one table, and two static geoms never collide anyway.
REQUIRED = {
    frozenset(("table", "object")),
    frozenset(("table", "finger")),
    frozenset(("object",)),               # object-object: two objects collide with each other
    frozenset(("object", "finger")),
    frozenset(("object", "taxel")),
    frozenset(("finger",)),               # finger-finger: fingers of a hand do not pass through each other
    frozenset(("taxel", "indenter")),
}


def required_matrix() -> np.ndarray:
    """``REQUIRED`` as a boolean matrix over ``KINDS`` (the table-table entry is False)."""
    return np.array([[frozenset((a, b)) in REQUIRED for b in KINDS] for a in KINDS])


def choose_masks_solution() -> dict[str, tuple[int, int]]:
    """Reference: bit 1 = "solid things", bit 2 = "felt by taxels", bit 4 = "taxels listen to the indenter".

    Taxels emit bit 2, which only objects listen to; they listen to bit 4, which only the indenter emits.
    The indenter listens to nothing and emits only bit 4; the table emits bit 1 but is not listened to by
    taxels. Everything solid emits and listens to bit 1.
    """
    return {
        "table": (1, 1),
        "object": (1, 3),
        "finger": (1, 1),
        "taxel": (2, 4),
        "indenter": (4, 0),
    }


def _valid(masks) -> list[str]:
    if not isinstance(masks, dict):
        return [f"return a dict {{kind: (contype, conaffinity)}}, got {type(masks).__name__}"]
    problems = []
    missing = [k for k in KINDS if k not in masks]
    if missing:
        problems.append(f"missing kinds {missing}; allowed keys: {list(KINDS)}")
    for kind, value in masks.items():
        try:
            contype, conaffinity = value
        except (TypeError, ValueError):
            problems.append(f"{kind!r}: {value!r} is not a (contype, conaffinity) pair")
            continue
        for label, bits in (("contype", contype), ("conaffinity", conaffinity)):
            if not isinstance(bits, (int, np.integer)) or isinstance(bits, bool) or not 0 <= bits < 2**31:
                problems.append(f"{kind!r}: {label}={bits!r} is not an integer bit mask in [0, 2**31)")
    return problems


def _mujoco_matrix(masks) -> np.ndarray:
    """Who touches in MuJoCo: one static table, two overlapping geoms of every other kind."""
    geoms = {"table": masks["table"]}
    for kind in KINDS[1:]:
        geoms[f"{kind}_a"] = masks[kind]
        geoms[f"{kind}_b"] = masks[kind]
    model = overlap_spec(geoms, static=("table",)).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    pairs = contact_pairs(model, data)

    def instances(kind):
        return ["table"] if kind == "table" else [f"{kind}_a", f"{kind}_b"]

    touching = np.zeros((len(KINDS), len(KINDS)), dtype=bool)
    for (i, a), (j, b) in itertools.product(enumerate(KINDS), repeat=2):
        names = [(x, y) for x in instances(a) for y in instances(b) if x != y]
        touching[i, j] = any(frozenset(p) in pairs for p in names)
    return touching


def check_choose_masks(choose_masks) -> bool:
    """Call ``choose_masks()`` and check its masks against ``REQUIRED``, with the rule and in MuJoCo."""
    name = "choose_masks"
    try:
        masks = choose_masks()
    except Exception as exc:  # the reader's code may raise anything; report it, do not crash
        return report(name, [f"choose_masks() raised {type(exc).__name__}: {exc}"])
    problems = _valid(masks)
    if problems:
        return report(name, problems)
    want = required_matrix()
    failures = []
    for i, j in itertools.combinations_with_replacement(range(len(KINDS)), 2):
        a, b = KINDS[i], KINDS[j]
        if a == b == "table":
            continue
        got = affinity_allows(*masks[a], *masks[b])
        if got != want[i, j]:
            pair = f"{a}-{b}" if a != b else f"two {a}s"
            failures.append(f"{pair} {'touch' if got else 'do not touch'} by the rule, but they "
                            f"{'must' if want[i, j] else 'must not'}")
    if failures:
        n_pairs = len(KINDS) * (len(KINDS) + 1) // 2 - 1
        return report(name, [f"{len(failures)} of {n_pairs} pairs wrong"] + failures)
    actual = _mujoco_matrix(masks)
    disagree = [f"{KINDS[i]}-{KINDS[j]}" for i, j in zip(*np.nonzero(actual != want)) if i <= j
                and not (KINDS[i] == KINDS[j] == "table")]
    if disagree:
        return report(name, [f"MuJoCo disagrees with the rule for {disagree}"])
    return report(name, [])
