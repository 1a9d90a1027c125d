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
