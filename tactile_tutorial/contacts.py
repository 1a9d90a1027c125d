"""Which geoms touch, and with what force: contact affinity and friction, read from MuJoCo.

MuJoCo's collision filter (for geoms in different, non parent-child bodies): two geoms A and B may collide
when

    (A.contype & B.conaffinity) != 0   or   (B.contype & A.conaffinity) != 0.

A taxel pad uses it so that taxels touch objects but not their own finger. ``<exclude>`` (per body pair)
and ``<pair>`` (an explicit geom pair that bypasses the bit masks) are the two other tools.
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


def affinity_allows(contype_a: int, conaffinity_a: int, contype_b: int, conaffinity_b: int) -> bool:
    """The paper's contact-affinity rule for two geoms."""
    return bool((contype_a & conaffinity_b) or (contype_b & conaffinity_a))


def geom_name(model: mujoco.MjModel, geom_id: int) -> str:
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom_id) or f"geom{geom_id}"


def contact_pairs(model: mujoco.MjModel, data: mujoco.MjData) -> set[frozenset[str]]:
    """The set of geom-name pairs in contact now (after ``mj_forward`` or ``mj_step``)."""
    return {
        frozenset((geom_name(model, c.geom1), geom_name(model, c.geom2)))
        for c in data.contact[: data.ncon]
    }


@dataclass
class ContactForce:
    """A contact's force on ``geom2`` by ``geom1`` in world coordinates, split into normal and tangential."""

    geom1: str
    geom2: str
    normal: float
    """normal force magnitude (N), >= 0."""
    tangential: np.ndarray
    """tangential (friction) force vector in world coordinates (N)."""
    frame: np.ndarray
    """3x3 contact frame; row 0 is the normal, pointing from geom1 to geom2."""


def contact_forces(model: mujoco.MjModel, data: mujoco.MjData) -> list[ContactForce]:
    """Every active contact's force, from ``mj_contactForce`` (which rotates the solver's result)."""
    out = []
    wrench = np.zeros(6)
    for i, c in enumerate(data.contact[: data.ncon]):
        mujoco.mj_contactForce(model, data, i, wrench)
        frame = np.array(c.frame).reshape(3, 3)
        out.append(ContactForce(
            geom1=geom_name(model, c.geom1),
            geom2=geom_name(model, c.geom2),
            normal=float(wrench[0]),
            tangential=frame[1:].T @ wrench[1:3],
            frame=frame,
        ))
    return out


def total_force_between(model, data, geom_a: str, geom_b: str) -> tuple[float, np.ndarray]:
    """Summed normal force (N) and tangential force vector (N) between two named geoms."""
    normal, tangential = 0.0, np.zeros(3)
    for cf in contact_forces(model, data):
        if {cf.geom1, cf.geom2} == {geom_a, geom_b}:
            normal += cf.normal
            tangential += cf.tangential
    return normal, tangential


# --- contact affinity as a matrix (notebook 02) ------------------------------------------------------------

def affinity_matrix(masks: dict[str, tuple[int, int]], names: list[str] | None = None) -> np.ndarray:
    """``allowed[a, b]``: does the bit-mask rule let geoms ``names[a]`` and ``names[b]`` collide?

    ``masks`` maps a geom name to its ``(contype, conaffinity)``. The diagonal is the rule applied to a geom
    and a copy of itself (two taxels of one pad, say).
    """
    names = list(masks) if names is None else list(names)
    return np.array([[affinity_allows(*masks[a], *masks[b]) for b in names] for a in names])


def overlap_spec(masks: dict[str, tuple[int, int]], static: tuple[str, ...] | list[str] = (),
                 radius: float = 0.02) -> mujoco.MjSpec:
    """A model where every geom of ``masks`` overlaps every other: spheres of ``radius`` around the origin.

    Each geom gets its own body with a free joint (so no two share a body and none is another's parent),
    except the names in ``static``, which are attached to the world body. Gravity is off: call
    ``mj_forward`` and read the contacts with ``contact_pairs`` or ``contact_matrix``.
    """
    unknown = [name for name in static if name not in masks]
    if unknown:
        raise ValueError(f"overlap_spec: static={unknown!r} are not geoms; allowed: names in {list(masks)}")
    spec = mujoco.MjSpec()
    spec.option.gravity = [0, 0, 0]
    n = len(masks)
    for k, (name, (contype, conaffinity)) in enumerate(masks.items()):
        # centres on a small circle: every pair is closer than 2 * radius, so all spheres overlap
        angle = 2 * np.pi * k / max(n, 1)
        pos = [0.3 * radius * np.cos(angle), 0.3 * radius * np.sin(angle), 0.0]
        if name in static:
            holder = spec.worldbody
        else:
            holder = spec.worldbody.add_body(name=f"{name}_body", pos=pos)
            holder.add_freejoint()
            pos = [0.0, 0.0, 0.0]
        holder.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0, 0], pos=pos,
                        contype=contype, conaffinity=conaffinity, mass=0.1)
    return spec


def contact_matrix(model: mujoco.MjModel, data: mujoco.MjData, names: list[str]) -> np.ndarray:
    """``touching[a, b]``: is there at least one contact between geoms ``names[a]`` and ``names[b]`` now?

    The diagonal is always False (a geom never touches itself); compare it with ``affinity_matrix`` off the
    diagonal, or give the model two geoms with the same masks.
    """
    pairs = contact_pairs(model, data)
    return np.array([[frozenset((a, b)) in pairs for b in names] for a in names])


# --- friction (notebook 03) -------------------------------------------------------------------------------

def contact_force_on(model, data, geom: str, others: str = "") -> tuple[float, np.ndarray]:
    """Summed normal force (N) and tangential (friction) force vector (world, N) acting *on* ``geom``.

    Only contacts whose other geom's name starts with ``others`` count (``""``: every contact of ``geom``;
    ``"pad_taxel_"``: all taxels of the pad named ``pad``). ``mj_contactForce`` reports the force on a
    contact's ``geom2``; where ``geom`` is ``geom1`` the tangential part is flipped, so the result is the
    friction ``geom`` feels whichever order MuJoCo's collision put the two geoms in.
    """
    normal, tangential = 0.0, np.zeros(3)
    for cf in contact_forces(model, data):
        if cf.geom2 == geom and cf.geom1.startswith(others):
            sign = 1.0
        elif cf.geom1 == geom and cf.geom2.startswith(others):
            sign = -1.0
        else:
            continue
        normal += cf.normal
        tangential += sign * cf.tangential
    return normal, tangential


def mixed_friction(model: mujoco.MjModel, geom_a: str, geom_b: str) -> np.ndarray:
    """The five friction coefficients (slide, slide, spin, roll, roll) of a contact between two geoms.

    MuJoCo's rule for a geom pair without ``<pair>``: the geom with the higher ``priority`` gives its
    ``friction``; at equal priority (the default) each of sliding, torsional and rolling friction is the
    larger of the two geoms' values. Compare with ``data.contact[i].friction`` of a live contact.
    """
    a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, geom_a)
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, geom_b)
    for name, gid in ((geom_a, a), (geom_b, b)):
        if gid < 0:
            raise ValueError(f"mixed_friction: no geom named {name!r} in the model")
    pa, pb = model.geom_priority[a], model.geom_priority[b]
    if pa != pb:
        mix = model.geom_friction[a if pa > pb else b]
    else:
        mix = np.maximum(model.geom_friction[a], model.geom_friction[b])
    slide, spin, roll = mix
    return np.array([slide, slide, spin, roll, roll])
