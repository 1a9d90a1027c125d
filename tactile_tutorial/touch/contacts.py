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

from tactile_tutorial.checks import check_instance, check_mask, check_model_data, check_name, check_number, shown


def affinity_allows(contype_a: int, conaffinity_a: int, contype_b: int, conaffinity_b: int) -> bool:
    """The paper's contact-affinity rule for two geoms."""
    for name, value in (("contype_a", contype_a), ("conaffinity_a", conaffinity_a), ("contype_b", contype_b),
                        ("conaffinity_b", conaffinity_b)):
        check_mask(f"affinity_allows: {name}", value)
    return bool((contype_a & conaffinity_b) or (contype_b & conaffinity_a))


def geom_name(model: mujoco.MjModel, geom_id: int) -> str:
    check_instance("geom_name: model", model, mujoco.MjModel, "a mujoco.MjModel")
    check_number("geom_name: geom_id", geom_id, low=0, high=model.ngeom - 1, integer=True)
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom_id) or f"geom{geom_id}"


def contact_pairs(model: mujoco.MjModel, data: mujoco.MjData) -> set[frozenset[str]]:
    """The set of geom-name pairs in contact now (after ``mj_forward`` or ``mj_step``)."""
    check_model_data("contact_pairs", model, data)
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
    check_model_data("contact_forces", model, data)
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
    check_model_data("total_force_between", model, data)
    check_geoms("total_force_between", model, geom_a=geom_a, geom_b=geom_b)
    normal, tangential = 0.0, np.zeros(3)
    for cf in contact_forces(model, data):
        if {cf.geom1, cf.geom2} == {geom_a, geom_b}:
            normal += cf.normal
            tangential += cf.tangential
    return normal, tangential


def check_geoms(where: str, model: mujoco.MjModel, **geoms) -> None:
    """Each ``parameter=name`` a geom of ``model``, else ``ValueError`` naming it and some of the model's geoms."""
    for parameter, name in geoms.items():
        if not isinstance(name, str) or mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) < 0:
            names = (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom))
            known = [n for n in names if n]
            listed = known[:12] + (["..."] if len(known) > 12 else [])
            raise ValueError(f"{where}: {parameter}={shown(name)} is invalid: no geom of that name in the model; "
                             f"allowed: a geom name, e.g. {listed}")


def check_masks(where: str, masks) -> None:
    """``masks``: a dict of geom name -> (contype, conaffinity), each a bit mask in [0, 2**31)."""
    if not isinstance(masks, dict):
        raise ValueError(f"{where}: masks={shown(masks)} is invalid: allowed: a dict of geom name -> (contype, "
                         "conaffinity)")
    for name, pair in masks.items():
        check_name(f"{where}: masks key", name)
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise ValueError(f"{where}: masks[{name!r}]={shown(pair)} is invalid: allowed: (contype, conaffinity)")
        for label, value in zip(("contype", "conaffinity"), pair):
            check_mask(f"{where}: masks[{name!r}] {label}", value)


def check_names_in(where: str, names, masks) -> list:
    if isinstance(names, str) or not isinstance(names, (list, tuple)):
        raise ValueError(f"{where}: names={shown(names)} is invalid: allowed: a list of names from {list(masks)}")
    unknown = [n for n in names if not isinstance(n, str) or n not in masks]
    if unknown:
        raise ValueError(f"{where}: names {shown(unknown)} are invalid: allowed: names in masks, {list(masks)}")
    return list(names)


# --- contact affinity as a matrix (notebook 02) ------------------------------------------------------------

def affinity_matrix(masks: dict[str, tuple[int, int]], names: list[str] | None = None) -> np.ndarray:
    """``allowed[a, b]``: does the bit-mask rule let geoms ``names[a]`` and ``names[b]`` collide?

    ``masks`` maps a geom name to its ``(contype, conaffinity)``. The diagonal is the rule applied to a geom
    and a copy of itself (two taxels of one pad, say).
    """
    check_masks("affinity_matrix", masks)
    names = list(masks) if names is None else check_names_in("affinity_matrix", names, masks)
    return np.array([[affinity_allows(*masks[a], *masks[b]) for b in names] for a in names])


def overlap_spec(masks: dict[str, tuple[int, int]], static: tuple[str, ...] | list[str] = (),
                 radius: float = 0.02) -> mujoco.MjSpec:
    """A model where every geom of ``masks`` overlaps every other: spheres of ``radius`` around the origin.

    Each geom gets its own body with a free joint (so no two share a body and none is another's parent),
    except the names in ``static``, which are attached to the world body. Gravity is off: call
    ``mj_forward`` and read the contacts with ``contact_pairs`` or ``contact_matrix``.
    """
    check_masks("overlap_spec", masks)
    if not masks:
        raise ValueError("overlap_spec: masks={} is invalid: allowed: at least one geom name -> (contype, "
                         "conaffinity)")
    if isinstance(static, str) or not isinstance(static, (list, tuple, set, frozenset)):
        raise ValueError(f"overlap_spec: static={shown(static)} is invalid: allowed: a list of geom names from "
                         f"{list(masks)}")
    check_number("overlap_spec: radius", radius, low=0, low_open=True)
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
    check_model_data("contact_matrix", model, data)
    if isinstance(names, str) or not isinstance(names, (list, tuple)):
        raise ValueError(f"contact_matrix: names={shown(names)} is invalid: allowed: a list of geom names")
    check_geoms("contact_matrix", model, **{f"names[{i}]": n for i, n in enumerate(names)})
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
    check_model_data("contact_force_on", model, data)
    check_geoms("contact_force_on", model, geom=geom)
    if not isinstance(others, str):
        raise ValueError(f"contact_force_on: others={shown(others)} is invalid: allowed: a geom-name prefix (a string; "
                         "'' for every contact)")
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
    check_instance("mixed_friction: model", model, mujoco.MjModel, "a mujoco.MjModel")
    check_geoms("mixed_friction", model, geom_a=geom_a, geom_b=geom_b)
    a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, geom_a)
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, geom_b)
    pa, pb = model.geom_priority[a], model.geom_priority[b]
    if pa != pb:
        mix = model.geom_friction[a if pa > pb else b]
    else:
        mix = np.maximum(model.geom_friction[a], model.geom_friction[b])
    slide, spin, roll = mix
    return np.array([slide, slide, spin, roll, roll])
