"""Taxel pads built with MuJoCo's model-editing API (``mujoco.MjSpec``).

A *taxel* is the paper's tactile element: a small body on a spring-damper ``slide`` joint along the pad
normal, with a collision geom, a site around it and a MuJoCo ``touch`` sensor on that site. When an object
presses the taxel, the contact force pushes it in against its spring; the touch sensor reports the normal
force of the contacts inside the site volume. A pad is a ``rows x cols`` grid of taxels on a backing plate.

Why these defaults (measured on this machine, see ``docs/why.md#notebook-01-the-slide-joint-taxel``):

- **Sphere taxels**, not boxes: a sphere makes one contact against a flat object, a box about four, and a
  50-taxel box pad stepped ~5x slower.
- **Slide joints**, not touch sites on a rigid plate: a rigid plate touches the object at the few points
  MuJoCo's collision finds, so most sites read zero; compliant taxels each find their own contact and the
  pad reads a distributed force map (``mount="rigid"`` builds the rigid pad for comparison).
- **The inertia scale alpha = 10** (the paper's sim2real factor) and a **stiff contact** ``solref``: a bare
  0.5 g taxel sank ~3 mm into the object and its spring sat at the edge of stability at a 2 ms step; at 5 g
  the sink is ~0.5 mm (``tests/test_pads.py`` checks it). Armature would also slow the spring,
  but MuJoCo's constraint softness estimate for a simple body ignores armature, which makes the contact
  *softer* than its solref (notebook 01 measures it).
- **Sparse Jacobian and radian angles** (``configure_for_taxels``): MuJoCo's automatic choice turns dense
  below 60 degrees of freedom, and a 50-taxel gripper ran up to 8x slower dense.

Frames: the pad's local ``+z`` is its outward normal; taxels are pressed towards ``-z``. Row ``i`` runs
along local ``y`` and column ``j`` along local ``x``, so the tactile image ``image[i, j]`` looks like the
pad seen from outside, from above its ``+z`` axis.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import mujoco
import numpy as np

from tactile_tutorial.checks import (check_choice, check_flag, check_instance, check_mask, check_name, check_number,
                                     check_vector, shown)

GEOM_TYPES = {"sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "box": mujoco.mjtGeom.mjGEOM_BOX,
              "mesh": mujoco.mjtGeom.mjGEOM_MESH}
MOUNTS = ("slide", "rigid")
SURFACES = ("flat", "cylinder", "sphere")
READOUTS = ("touch", "force")
#: a taxel's site is this much larger than its geom, so the contact point (half-way into the
#: penetration) always lies inside the site that the touch sensor integrates over.
SITE_MARGIN = 1.25


def check_solimp(name: str, solimp, rising: bool = True) -> np.ndarray:
    """MuJoCo's ``solimp = (dmin, dmax, width, midpoint, power)``: 0 < dmin, dmax < 1 (dmin <= dmax if
    ``rising``: a taxel's contact stiffens as it sinks), width > 0, 0 < midpoint < 1 and power >= 1 (MuJoCo
    clamps anything else without a word)."""
    order = "0 < dmin <= dmax < 1" if rising else "0 < dmin < 1, 0 < dmax < 1"
    allowed = f"(dmin, dmax, width, midpoint, power), finite, with {order}, width > 0, 0 < midpoint < 1 and power >= 1"
    value = check_vector(name, solimp, 5, allowed=allowed)
    dmin, dmax, width, mid, power = value
    ordered = dmin <= dmax if rising else True
    if not (0 < dmin < 1 and 0 < dmax < 1 and ordered and width > 0 and 0 < mid < 1 and power >= 1):
        raise ValueError(f"{name}={shown(solimp)} is invalid: allowed: {allowed}")
    return value


def check_solref(name: str, solref) -> np.ndarray:
    """MuJoCo's ``solref``: ``(timeconst > 0, dampratio > 0)`` or ``(-stiffness < 0, -damping <= 0)``."""
    allowed = "(timeconst > 0, dampratio > 0) or (-stiffness < 0, -damping <= 0), finite"
    value = check_vector(name, solref, 2, allowed=allowed)
    if not ((value[0] > 0 and value[1] > 0) or (value[0] < 0 and value[1] <= 0)):
        raise ValueError(f"{name}={shown(solref)} is invalid: allowed: {allowed}")
    return value


@dataclass(frozen=True)
class TaxelPadConfig:
    """Every parameter of a taxel pad, with SI units. Invalid values raise ``ValueError`` at construction."""

    rows: int = 3
    """taxels along the pad's local y axis."""
    cols: int = 3
    """taxels along the pad's local x axis."""
    pitch: float = 0.004
    """centre-to-centre spacing of neighbouring taxels (m); must exceed the taxel's width."""
    geom: str = "sphere"
    """taxel collision shape: "sphere" (one contact each, fast), "box" (about four contacts, slow) or "mesh" (the
    paper's mesh-based taxel: a rounded-square cap, ``taxel_cap_vertices``, one contact each)."""
    size: float = 0.0015
    """taxel radius (sphere) or half-width (box, mesh cap), in m."""
    mass: float = 0.0005
    """taxel mass before the inertia scale alpha (kg)."""
    stiffness: float = 400.0
    """slide-joint spring stiffness k_j (N/m): a steady force F deflects the taxel by F / k_j."""
    damping: float = 1.0
    """slide-joint damping b_j (N s/m); the default damps the 5 g taxel at a ratio of about 0.35."""
    range: tuple[float, float] = (-0.0015, 0.0005)
    """slide-joint travel (m) along the normal: the paper's "motion constraint"; must contain 0."""
    armature: float = 0.0
    """extra inertia along the slide joint (kg). MuJoCo's contact softness estimate ignores it for a
    taxel body, so armature makes contacts softer than their solref says (notebook 01); prefer alpha."""
    alpha: float = 10.0
    """the paper's sim2real inertia scale: multiplies the taxel body's mass and inertia tensor. A real
    taxel is ~0.5 g; simulated at 10x that, its spring is stable at a 2 ms step (h omega = 0.57) and an
    object sinks ~0.5 mm into it instead of ~3 mm, while its force reading is unchanged at rest."""
    contype: int = 1
    """contact type bits of the taxel geoms (see notebook 02)."""
    conaffinity: int = 1
    """contact affinity bits of the taxel geoms."""
    friction: tuple[float, float, float] = (1.0, 0.005, 0.0001)
    """sliding, torsional and rolling friction of the taxel geoms."""
    solref: tuple[float, float] = (0.004, 1.0)
    """contact reference (timeconst, dampratio) or (-stiffness, -damping) of the taxel geoms."""
    solimp: tuple[float, float, float, float, float] = (0.9, 0.95, 0.001, 0.5, 2.0)
    """contact impedance (dmin, dmax, width, midpoint, power) of the taxel geoms."""
    readout: str = "touch"
    """what each taxel's sensor reports: "touch" (MuJoCo's touch sensor on its site: the summed magnitude of the
    contact normal forces, along the *contact's* normal: the paper's) or "force" (a 3-axis force sensor on its
    site: the force through the taxel's mount, along its own axis, plus two shear components, as a real
    load cell reads; it includes the taxel's own weight and inertia)."""
    mount: str = "slide"
    """"slide": each taxel on its own spring joint; "rigid": the same sites and sensors on a rigid plate."""
    backing_thickness: float = 0.002
    """thickness of the backing plate the taxels sit on (m)."""
    surface: str = "flat"
    """the fingertip's shape under the taxels: "flat", "cylinder" (curved across the pad, about its local y axis:
    a finger's rounded side) or "sphere" (curved both ways: a fingertip's dome). On a curved surface each taxel
    stands on it with its slide axis along the local normal; the pitch is measured along the surface."""
    surface_radius: float = 0.02
    """radius of the curved surface (m; unused when flat); the pad must span less than a quarter turn."""

    def __post_init__(self):
        def fail(name, value, allowed):
            raise ValueError(f"TaxelPadConfig.{name}={shown(value)} is invalid: {allowed}")

        for name in ("rows", "cols"):
            check_number(f"TaxelPadConfig.{name}", getattr(self, name), low=1, integer=True)
        check_choice("TaxelPadConfig.geom", self.geom, sorted(GEOM_TYPES))
        check_choice("TaxelPadConfig.mount", self.mount, list(MOUNTS))
        check_choice("TaxelPadConfig.surface", self.surface, list(SURFACES))
        check_choice("TaxelPadConfig.readout", self.readout, list(READOUTS))
        check_number("TaxelPadConfig.surface_radius", self.surface_radius, low=0, low_open=True)
        for name in ("size", "mass", "alpha", "backing_thickness"):
            check_number(f"TaxelPadConfig.{name}", getattr(self, name), low=0, low_open=True)
        for name in ("stiffness", "damping", "armature"):
            check_number(f"TaxelPadConfig.{name}", getattr(self, name), low=0)
        check_number("TaxelPadConfig.pitch", self.pitch, low=0, low_open=True)
        if self.pitch <= 2 * self.size * SITE_MARGIN:
            fail("pitch", self.pitch, f"allowed: > 2 * size * {SITE_MARGIN} = "
                 f"{2 * self.size * SITE_MARGIN:g} m, so neighbouring taxels and their sites do not overlap")
        travel = ("(low, high) in m with low < 0 <= high, so the rest position 0 lies inside the travel and the "
                  "taxel can be pressed in")
        lo, hi = check_vector("TaxelPadConfig.range", self.range, 2, allowed=travel)
        if not lo < 0 <= hi:
            fail("range", self.range, f"allowed: {travel}")
        # a cylinder curves across the columns only; a sphere both ways
        span = (self.cols if self.surface == "cylinder" else max(self.rows, self.cols)) * self.pitch
        if self.surface != "flat" and span / self.surface_radius > np.pi / 2:
            fail("surface_radius", self.surface_radius, f"allowed: > {2 * span / np.pi:g} m for a {self.rows}x{self.cols} "
                 f"{self.surface} pad of pitch {self.pitch:g} m (it spans at most a quarter turn)")
        for name in ("contype", "conaffinity"):
            check_mask(f"TaxelPadConfig.{name}", getattr(self, name))
        check_vector("TaxelPadConfig.friction", self.friction, 3, low=0.0,
                     allowed="three finite numbers >= 0 (sliding, torsional, rolling)")
        check_solref("TaxelPadConfig.solref", self.solref)
        check_solimp("TaxelPadConfig.solimp", self.solimp)

    def replace(self, **changes) -> "TaxelPadConfig":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the tactile image."""
        return (self.rows, self.cols)


def taxel_name(pad: str, row: int, col: int) -> str:
    """Name of the taxel body (and, with suffixes, of its joint, geom, site and sensor)."""
    return f"{pad}_taxel_{row}_{col}"


def touch_sensor_name(pad: str, row: int, col: int) -> str:
    return f"{taxel_name(pad, row, col)}_touch"


def force_sensor_name(pad: str, row: int, col: int) -> str:
    """The 3-axis force sensor of a taxel of a pad with ``readout="force"``."""
    return f"{taxel_name(pad, row, col)}_force"


def taxel_positions(config: TaxelPadConfig) -> np.ndarray:
    """(rows, cols, 2) local (x, y) of each taxel centre, the grid centred on the pad origin."""
    xs = (np.arange(config.cols) - (config.cols - 1) / 2) * config.pitch
    ys = (np.arange(config.rows) - (config.rows - 1) / 2) * config.pitch
    grid_x, grid_y = np.meshgrid(xs, ys)
    return np.stack([grid_x, grid_y], axis=-1)


def taxel_frames(config: TaxelPadConfig) -> tuple[np.ndarray, np.ndarray]:
    """``(positions, normals)``, each ``(rows, cols, 3)``: where each taxel's base sits in the pad's frame and its
    outward normal (its slide axis). Flat: the grid of ``taxel_positions`` on z = 0, normals +z. Curved: the same
    grid wrapped onto the surface (arc length = the flat coordinate), whose top is the pad's origin."""
    xy = taxel_positions(config)
    if config.surface == "flat":
        normals = np.zeros(xy.shape[:2] + (3,))
        normals[..., 2] = 1.0
        return np.concatenate([xy, np.zeros(xy.shape[:2] + (1,))], axis=-1), normals
    radius = config.surface_radius
    a = xy[..., 0] / radius                                       # angle across the pad (about y)
    b = xy[..., 1] / radius if config.surface == "sphere" else np.zeros_like(a)
    normals = np.stack([np.sin(a) * np.cos(b), np.sin(b), np.cos(a) * np.cos(b)], axis=-1)
    positions = radius * normals - np.array([0.0, 0.0, radius])
    if config.surface == "cylinder":
        positions[..., 1] = xy[..., 1]                            # straight along the cylinder's axis
    return positions, normals


def _quat_z_to(normal: np.ndarray) -> list[float]:
    """The unit quaternion turning +z onto ``normal``."""
    z = np.array([0.0, 0.0, 1.0])
    axis, cos = np.cross(z, normal), float(np.dot(z, normal))
    if np.linalg.norm(axis) < 1e-12:
        return [1.0, 0.0, 0.0, 0.0]
    half = np.arccos(np.clip(cos, -1.0, 1.0)) / 2
    return [float(np.cos(half)), *(np.sin(half) * axis / np.linalg.norm(axis))]


def taxel_cap_vertices(size: float, n: int = 5) -> np.ndarray:
    """The mesh taxel's vertices (its geom frame, m): a rounded-square cap ``2 size`` wide, its flat bottom at
    z = -size and its dome from z = 0.4 size at the corners to z = +size on top, so it fills the same column as
    the sphere taxel of radius ``size`` (tip at +size). ``n x n`` points span the dome; MuJoCo collides with
    the convex hull of the vertices."""
    check_number("taxel_cap_vertices: size", size, low=0, low_open=True)
    check_number("taxel_cap_vertices: n", n, low=2, integer=True)
    u = np.linspace(-size, size, n)
    x, y = np.meshgrid(u, u)
    dome = size - 0.3 * (x**2 + y**2) / size                        # 0.4 size at the corners
    top = np.stack([x.ravel(), y.ravel(), dome.ravel()], axis=1)
    bottom = np.array([[sx * size, sy * size, -size] for sx in (-1, 1) for sy in (-1, 1)])
    return np.concatenate([top, bottom])


def check_timestep(name: str, timestep) -> None:
    """A simulation time step: a finite number of seconds > 0 (MuJoCo takes 0, NaN or a negative step silently)."""
    check_number(name, timestep, low=0, low_open=True)


def configure_for_taxels(spec: mujoco.MjSpec, timestep: float = 0.002) -> mujoco.MjSpec:
    """Model-wide options that taxel models need: radian angles, sparse Jacobian, a stable time step."""
    check_instance("configure_for_taxels: spec", spec, mujoco.MjSpec, "a mujoco.MjSpec")
    check_timestep("timestep", timestep)
    spec.compiler.degree = False
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_SPARSE
    spec.option.timestep = timestep
    return spec


def add_taxel_pad(
    spec: mujoco.MjSpec,
    parent: mujoco.MjsBody,
    config: TaxelPadConfig = TaxelPadConfig(),
    name: str = "pad",
    pos=(0.0, 0.0, 0.0),
    quat=(1.0, 0.0, 0.0, 0.0),
) -> mujoco.MjsBody:
    """Add a pad body under ``parent`` (``spec.worldbody`` or a fingertip body of ``spec``) and return it.

    The pad body holds a backing plate whose outer face is the pad's ``z = 0`` plane; the taxels stand on it,
    their tips at ``z = 2 * size``. One touch sensor per taxel is added to ``spec``, named
    ``touch_sensor_name(name, i, j)``, in row-major order.
    """
    check_instance("add_taxel_pad: spec", spec, mujoco.MjSpec, "a mujoco.MjSpec")
    check_instance("add_taxel_pad: parent", parent, mujoco.MjsBody, "a body of spec (spec.worldbody or a fingertip)")
    check_instance("add_taxel_pad: config", config, TaxelPadConfig, "a TaxelPadConfig")
    check_name("add_taxel_pad: name", name)
    if spec.body(name) is not None:
        raise ValueError(f"add_taxel_pad: name={name!r} is invalid: the spec already has a body of that name; "
                         "allowed: a name not yet in the spec (one per pad)")
    pos = list(check_vector("add_taxel_pad: pos", pos, 3))
    given = quat
    try:
        quat = np.asarray(quat, dtype=float)
    except (TypeError, ValueError):
        quat = np.full(1, np.nan)
    if quat.shape != (4,) or not np.isfinite(quat).all() or np.linalg.norm(quat) == 0:
        raise ValueError(f"add_taxel_pad: quat={shown(given)} is invalid: allowed: 4 finite numbers, not all zero")
    pad = parent.add_body(name=name, pos=pos, quat=list(quat / np.linalg.norm(quat)))
    half_x = config.cols * config.pitch / 2
    half_y = config.rows * config.pitch / 2
    sag = -float(taxel_frames(config)[0][..., 2].min())           # how far a curved surface falls at its edges
    pad.add_geom(
        name=f"{name}_backing",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_x, half_y, config.backing_thickness / 2],
        pos=[0, 0, -config.backing_thickness / 2 - sag],
        rgba=[0.25, 0.25, 0.3, 1],
        mass=0.002,
        # the backing is structure, not skin: it does not collide, so only taxels carry contact forces
        contype=0,
        conaffinity=0,
    )
    geom_type = GEOM_TYPES[config.geom]
    mesh = None
    if config.geom == "mesh":
        mesh = f"{name}_taxel_cap"
        spec.add_mesh(name=mesh, uservert=taxel_cap_vertices(config.size).ravel().tolist())
    mass = config.mass * config.alpha
    # inertia of the taxel body (solid sphere or cube), scaled by alpha like its mass
    if config.geom == "sphere":
        inertia = 0.4 * mass * config.size**2
    else:
        inertia = mass * (2 * config.size) ** 2 / 6
    sensors = []
    bases, normals = taxel_frames(config)
    for i, j in np.ndindex(config.rows, config.cols):
        centre = bases[i, j] + config.size * normals[i, j]        # the taxel's centre, ``size`` above its base
        frame = _quat_z_to(normals[i, j])
        tname = taxel_name(name, i, j)
        holder = pad if config.mount == "rigid" else pad.add_body(
            name=tname, pos=centre.tolist(), quat=frame, mass=mass, inertia=[inertia] * 3, explicitinertial=True,
            ipos=[0, 0, 0], iquat=[1, 0, 0, 0],
        )
        local = centre.tolist() if config.mount == "rigid" else [0, 0, 0]
        local_quat = frame if config.mount == "rigid" else [1, 0, 0, 0]
        if config.mount == "slide":
            holder.add_joint(
                name=f"{tname}_slide",
                type=mujoco.mjtJoint.mjJNT_SLIDE,
                axis=[0, 0, 1],
                stiffness=config.stiffness,
                damping=config.damping,
                armature=config.armature,
                range=list(config.range),
                limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            )
        holder.add_geom(
            name=f"{tname}_geom",
            type=geom_type,
            size=[config.size] * 3,
            pos=local,
            quat=local_quat,
            **({"meshname": mesh} if mesh else {}),
            contype=config.contype,
            conaffinity=config.conaffinity,
            condim=3,
            friction=list(config.friction),
            solref=list(config.solref),
            solimp=list(config.solimp),
            rgba=[0.85, 0.85, 0.9, 1],
            mass=mass if config.mount == "rigid" else 0,
        )
        site_type = mujoco.mjtGeom.mjGEOM_SPHERE if config.geom == "sphere" else mujoco.mjtGeom.mjGEOM_BOX
        holder.add_site(
            name=f"{tname}_site",
            type=site_type,
            size=[config.size * SITE_MARGIN] * 3,
            pos=local,
            quat=local_quat,
            rgba=[0, 0, 0, 0],
        )
        sensors.append(((touch_sensor_name if config.readout == "touch" else force_sensor_name)(name, i, j),
                        f"{tname}_site"))
    kind = mujoco.mjtSensor.mjSENS_TOUCH if config.readout == "touch" else mujoco.mjtSensor.mjSENS_FORCE
    for sensor_name, site_name in sensors:
        spec.add_sensor(
            name=sensor_name,
            type=kind,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname=site_name,
        )
    return pad


def pad_spec(
    config: TaxelPadConfig = TaxelPadConfig(),
    name: str = "pad",
    timestep: float = 0.002,
    floor: bool = False,
) -> mujoco.MjSpec:
    """A stand-alone model: one pad fixed at the origin facing up (+z), a light and a camera looking at it.

    Notebooks add the objects that press it. ``floor=True`` adds a ground plane below the pad.
    """
    check_instance("pad_spec: config", config, TaxelPadConfig, "a TaxelPadConfig")
    check_name("pad_spec: name", name)
    check_flag("pad_spec: floor", floor)
    spec = configure_for_taxels(mujoco.MjSpec(), timestep=timestep)
    spec.modelname = f"{name}_{config.rows}x{config.cols}_{config.geom}_{config.mount}"
    world = spec.worldbody
    world.add_light(name="top", pos=[0, 0, 0.5], dir=[0, 0, -1], diffuse=[0.8, 0.8, 0.8])
    extent = max(config.rows, config.cols) * config.pitch
    world.add_camera(name="oblique", pos=[0, -4 * extent, 3 * extent], xyaxes=[1, 0, 0, 0, 0.6, 0.8])
    world.add_camera(name="top", pos=[0, 0, 2.5 * extent], xyaxes=[1, 0, 0, 0, 1, 0])
    if floor:
        world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.2, 0.2, 0.01],
                       pos=[0, 0, -config.backing_thickness], rgba=[0.9, 0.9, 0.9, 1])
    add_taxel_pad(spec, world, config, name=name)
    return spec
