"""The paper's test objects: column, capsule, ellipsoid, sphere (and cuboid), with matched mass and volume.

The paper matches the objects' mass (within 0.01 kg) and volume (within 5 cm^3) so that *shape* is the only
thing that changes between them. Here every object has the volume of a 2.5 cm sphere (65.4 cm^3) and a mass
of 0.1 kg; MuJoCo computes both from the geometry (a test checks them). Each object rests stably on a
table in the pose given here: an upright capsule or an upright prolate ellipsoid would topple, so those lie
on their side, their long axis along the world x axis.

A new object is one ``SHAPES`` entry (``ObjectShape``): the env, the hand scene and the notebooks take
everything from it (``docs/extending.md``).
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from tactile_tutorial.checks import (check_choice, check_instance, check_mask, check_name, check_number, check_vector,
                                     shown)

MASS = 0.1
"""mass of every object (kg)."""


VOLUMES = {
    "cylinder": lambda s: np.pi * s[0] ** 2 * 2 * s[1],
    "capsule": lambda s: np.pi * s[0] ** 2 * 2 * s[1] + 4 / 3 * np.pi * s[0] ** 3,
    "ellipsoid": lambda s: 4 / 3 * np.pi * s[0] * s[1] * s[2],
    "sphere": lambda s: 4 / 3 * np.pi * s[0] ** 3,
    "box": lambda s: 8 * s[0] * s[1] * s[2],
}
"""volume (m^3) from a MuJoCo geom size, for every geom type an object may have."""
SIZES = {"cylinder": 2, "capsule": 2, "ellipsoid": 3, "sphere": 1, "box": 3}
"""how many numbers a MuJoCo geom size has, per geom type (radius, half-length, half-sizes)."""


@dataclass(frozen=True)
class ObjectShape:
    name: str
    geom: str
    """MuJoCo geom type name."""
    size: tuple[float, ...]
    """MuJoCo geom size (m): half-sizes, radius, half-length, as the geom type defines."""
    rest_height: float
    """height of the geom centre above the table when the object rests in its pose (m)."""
    yaw_period: float | None = np.pi
    """the turn about the vertical after which the grasp meets the same object again (rad): pi for a
    shape the grasp sees the same after a half turn (capsule, ellipsoid; the cuboid too, whose quarter-turn
    symmetry is not exploited), ``None`` for a body of revolution about the vertical (column, sphere), whose
    yaw is never drawn, estimated or corrected. The true yaw is drawn uniformly over one period."""
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    """orientation of the geom in the object's body frame (a capsule lies along x)."""

    def __post_init__(self):
        check_name("ObjectShape.name", self.name)
        check_choice("ObjectShape.geom", self.geom, sorted(VOLUMES))
        count = SIZES.get(self.geom, np.size(self.size) or 1)  # a geom type added to VOLUMES: any length
        allowed = f"{count} finite number{'s' if count > 1 else ''} > 0 (m) for a {self.geom}"
        size = check_vector("ObjectShape.size", self.size, count, allowed=allowed)
        if (size <= 0).any():
            raise ValueError(f"ObjectShape.size={shown(self.size)} is invalid: allowed: {allowed}")
        check_number("ObjectShape.rest_height", self.rest_height, low=0, low_open=True)
        if self.yaw_period is not None:
            try:
                check_number("ObjectShape.yaw_period", self.yaw_period, low=0, low_open=True)
            except ValueError:
                raise ValueError(f"ObjectShape.yaw_period={shown(self.yaw_period)} is invalid: allowed: None or a "
                                 "number > 0") from None
        quat = check_vector("ObjectShape.quat", self.quat, 4)
        if not np.linalg.norm(quat) > 0:
            raise ValueError(f"ObjectShape.quat={shown(self.quat)} is invalid: allowed: 4 finite numbers, not all zero")

    @property
    def has_yaw(self) -> bool:
        """False for a body of revolution: no yaw is drawn, estimated or corrected."""
        return self.yaw_period is not None


_LYING = (np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0)  # z axis turned onto x: lying along x

SHAPES: dict[str, ObjectShape] = {
    s.name: s
    for s in (
        ObjectShape("column", "cylinder", (0.020, 0.026), 0.026, yaw_period=None),
        ObjectShape("capsule", "capsule", (0.018, 0.0201), 0.018, quat=_LYING),
        # lying on its shortest semi-axis: resting on the middle one (curvature radius b^2/c just under its
        # centre height c) it is unstable and rolls off a 3 degree tilt
        ObjectShape("ellipsoid", "ellipsoid", (0.032, 0.0222, 0.022), 0.022),
        ObjectShape("sphere", "sphere", (0.025,), 0.025, yaw_period=None),
        ObjectShape("cuboid", "box", (0.02015, 0.02015, 0.02015), 0.02015),
    )
}
OBJECT_NAMES = tuple(SHAPES)
"""the shipped objects (``SHAPES`` may gain more: "all" means every entry at the time it is asked)."""
PAPER_OBJECTS = ("column", "capsule", "ellipsoid", "sphere")
"""the paper's four objects; the cuboid is this tutorial's addition."""


def object_names(object) -> list[str]:
    """Names from ``object``: one name of ``SHAPES``, a list of them, "paper" or "all"."""
    if isinstance(object, str):
        names = {"paper": list(PAPER_OBJECTS), "all": list(SHAPES)}.get(object, [object])
    else:
        names = list(object) if isinstance(object, (list, tuple)) else [object]
    if not names or len(set(map(str, names))) != len(names) or any(not isinstance(n, str) or n not in SHAPES for n in names):
        raise ValueError(f"object={object!r} is invalid: allowed: one of {list(SHAPES)}, a list of them, "
                         "'paper' (column, capsule, ellipsoid, sphere) or 'all', each name once")
    return names


def get_shape(name: str) -> ObjectShape:
    if not isinstance(name, str) or name not in SHAPES:
        raise ValueError(f"object={shown(name)} is unknown: allowed: {list(SHAPES)}")
    return SHAPES[name]


def geom_volume(shape: ObjectShape) -> float:
    """Volume (m^3) of the object's geom, from its size (MuJoCo computes the same from the geometry)."""
    if shape.geom not in VOLUMES:
        raise ValueError(f"geom_volume: geom={shape.geom!r} is invalid: allowed: one of {sorted(VOLUMES)}")
    return VOLUMES[shape.geom](shape.size)


def add_object(spec: mujoco.MjSpec, name: str, pos=(0.0, 0.0), yaw: float = 0.0, friction=(1.0, 0.005, 0.0001),
               contype: int = 1, conaffinity: int = 1) -> mujoco.MjsBody:
    """Add object ``name`` on a free joint, resting on a table whose top is ``z = 0``, at ``pos`` and ``yaw``.

    The body is named ``"object"`` and its geom ``"object_geom"``, whatever the shape, so that environments
    and notebooks can find it without knowing which object was chosen. Density is set so MuJoCo computes a
    mass of ``MASS`` from the geometry.
    """
    check_instance("add_object: spec", spec, mujoco.MjSpec, "a mujoco.MjSpec")
    shape = get_shape(name)
    if spec.body("object") is not None:
        raise ValueError(f"add_object: name={name!r}: the spec already has an object (a body named 'object'); "
                         "allowed: one object per spec")
    pos = check_vector("add_object: pos", pos, 2)
    check_number("add_object: yaw", yaw)
    friction = check_vector("add_object: friction", friction, 3, low=0.0)
    check_mask("add_object: contype", contype)
    check_mask("add_object: conaffinity", conaffinity)
    body = spec.worldbody.add_body(
        name="object", pos=[pos[0], pos[1], shape.rest_height],
        quat=[np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)],
    )
    body.add_freejoint(name="object_free")
    size = list(shape.size) + [0.0] * (3 - len(shape.size))
    body.add_geom(
        name="object_geom", type=getattr(mujoco.mjtGeom, f"mjGEOM_{shape.geom.upper()}"), size=size,
        quat=list(shape.quat), density=MASS / geom_volume(shape), friction=list(friction),
        contype=contype, conaffinity=conaffinity, condim=4, rgba=[0.2, 0.5, 0.8, 1],
    )
    body.add_site(name="object_site", size=[0.004, 0, 0], rgba=[1, 1, 0, 0])
    return body
