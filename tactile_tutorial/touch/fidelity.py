"""One standard rig for every sensor design: a sphere indenter pressed onto a pad with a known load, then
dragged sideways (issue 13, notebook 09, ``benchmarks/sensor_designs.py``).

The rig is a pad of the design (``design.build``) at the origin facing up (+z), without gravity, and a rigid
sphere on three slide joints above it: x and y held by stiff position servos (the contact point is where they
hold it), z pushed down by a motor with exactly the load. So the applied load is known exactly and the true
contact point is the indenter's measured position, and a design's reading can be scored against both:

- ``press``: the total reading against the load, the force-weighted centroid against the contact point, how
  many cells light and how far the lit patch reaches;
- ``drag``: after a press, the indenter moves sideways; what the design reports meanwhile (its shear or slip
  channel if it has one, and how its centroid follows);
- ``winkler_patch_radius``: the contact radius that a bed of independent springs predicts (the taxel pad's
  counterpart of Hertz's elastic half-space, which assumes a continuum the taxels are not).
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from tactile_tutorial.checks import check_number, check_vector
from tactile_tutorial.touch.pads import check_timestep, configure_for_taxels

PAD = "pad"
RIG_PAD = {"rows": 5, "cols": 5, "pitch": 0.004}
"""the rig's pad for every design (``sensor_from_dict({**design, **RIG_PAD})``): 5 x 5 cells 4 mm apart, so a 5 mm
indenter's patch has room on every side."""
INDENTER_RADIUS = 0.005
"""the indenter sphere's radius (m): smaller than the default pad, larger than a taxel pitch."""
INDENTER_MASS = 0.02
"""the indenter's mass (kg). It does not change a force reading at rest, but it does change MuJoCo's soft-contact
depth (set by force over effective mass), which the native tactile sensor reports."""
LIT = 0.01
"""a cell reads a touch above this force (N), or above this fraction of the pad's largest cell for designs that
report another unit."""


def rig_spec(design, indenter_radius: float = INDENTER_RADIUS, timestep: float = 0.002, start_gap: float = 0.004,
             offset=(0.0, 0.0), indenter_mass: float = INDENTER_MASS) -> mujoco.MjSpec:
    """The rig: ``design`` built as pad ``"pad"`` at the origin facing up, the indenter ``start_gap`` above the
    pad's origin plane plus its radius, at ``offset`` (x, y in m) over the pad, no gravity."""
    check_number("rig_spec: indenter_radius", indenter_radius, low=0, low_open=True)
    check_number("rig_spec: indenter_mass", indenter_mass, low=0, low_open=True)
    check_timestep("rig_spec: timestep", timestep)
    check_number("rig_spec: start_gap", start_gap, low=0, low_open=True)
    offset = check_vector("rig_spec: offset", offset, 2)
    spec = configure_for_taxels(mujoco.MjSpec(), timestep=timestep)
    spec.modelname = f"rig_{type(design).__name__}"
    spec.option.gravity = [0.0, 0.0, 0.0]          # the load is the motor's force alone
    world = spec.worldbody
    world.add_light(name="top", pos=[0, 0, 0.3], dir=[0, 0, -1], diffuse=[0.8, 0.8, 0.8])
    design.build(spec, world, PAD, pos=[0, 0, 0], quat=[1, 0, 0, 0])
    indenter = world.add_body(name="indenter", pos=[0, 0, start_gap + indenter_radius])
    for axis, name in ((0, "x"), (1, "y"), (2, "z")):
        direction = [0.0, 0.0, 0.0]
        direction[axis] = 1.0
        indenter.add_joint(name=f"indenter_{name}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=direction,
                           damping=20.0)                  # implicit in Euler: stable at any step
        if axis < 2:
            spec.add_actuator(name=f"hold_{name}", target=f"indenter_{name}", trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[2000.0] + [0] * 9,
                              biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0, -2000.0, 0] + [0] * 7)
    spec.add_actuator(name="load", target="indenter_z", trntype=mujoco.mjtTrn.mjTRN_JOINT, gear=[-1, 0, 0, 0, 0, 0])
    indenter.add_geom(name="indenter_geom", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[indenter_radius] * 3,
                      mass=indenter_mass, rgba=[0.8, 0.3, 0.2, 1], friction=[1.0, 0.005, 0.0001],
                      solref=[0.004, 1.0], solimp=[0.9, 0.95, 0.001, 0.5, 2.0])
    return spec


@dataclass
class Press:
    """What one press reads: ``image`` (the design's cells, averaged over the last ``average`` s), its
    ``total``, the ``centroid`` (x, y in m, force-weighted over the cells' positions; NaN when nothing reads),
    ``lit`` (cells reading a touch), ``patch_radius`` (the farthest lit cell from the contact point, m),
    ``contact`` (the true contact point's x, y: the indenter's measured position, averaged), ``load`` (N) and
    ``shear`` (the design's tangential channel, summed over the cells, or None when it has none)."""

    image: np.ndarray
    total: float
    centroid: np.ndarray
    lit: int
    patch_radius: float
    contact: np.ndarray
    load: float
    shear: np.ndarray | None


def _build(design, offset, timestep, indenter_mass=INDENTER_MASS):
    spec = rig_spec(design, timestep=timestep, offset=offset, indenter_mass=indenter_mass)
    model = spec.compile()
    data = mujoco.MjData(model)
    joints = [model.joint(f"indenter_{a}").qposadr[0] for a in "xy"]
    data.qpos[joints] = offset
    data.ctrl[model.actuator("hold_x").id], data.ctrl[model.actuator("hold_y").id] = offset
    return model, data, design.reader(model, PAD)


def _summary(design, reader, images, shears, contact, load) -> Press:
    image = np.mean(images, axis=0)
    positions = reader.cell_positions()                  # (rows, cols, 2), m, in the pad's frame
    total = float(image.sum())
    weights = np.clip(image, 0, None)
    if weights.sum() > 0:
        centroid = (weights[..., None] * positions).sum(axis=(0, 1)) / weights.sum()
    else:
        centroid = np.full(2, np.nan)
    threshold = LIT if reader.unit == "N" else LIT * max(image.max(), 1e-30)
    lit = image > threshold
    reach = np.linalg.norm(positions[lit] - contact, axis=-1)
    return Press(image=image, total=total, centroid=centroid, lit=int(lit.sum()),
                 patch_radius=float(reach.max()) if len(reach) else 0.0, contact=np.asarray(contact, float),
                 load=float(load), shear=None if shears is None else np.mean(shears, axis=0))


def press(design, load: float, offset=(0.0, 0.0), settle: float = 0.4, average: float = 0.1,
          timestep: float = 0.002, indenter_mass: float = INDENTER_MASS) -> Press:
    """Press the indenter (``indenter_mass`` kg) onto the pad of ``design`` with ``load`` N at ``offset`` (m) and
    read it."""
    check_number("press: load", load, low=0, low_open=True, high=50)
    check_number("press: settle", settle, low=0, low_open=True)
    check_number("press: average", average, low=0, low_open=True)
    check_timestep("press: timestep", timestep)
    offset = check_vector("press: offset", offset, 2)
    model, data, reader = _build(design, offset, timestep, indenter_mass)
    data.ctrl[model.actuator("load").id] = load
    n_settle, n_average = round(settle / timestep), max(1, round(average / timestep))
    mujoco.mj_step(model, data, n_settle)
    images, shears, where = [], [], []
    joints = [model.joint(f"indenter_{a}").qposadr[0] for a in "xy"]
    for _ in range(n_average):
        mujoco.mj_step(model, data)
        images.append(reader.read(data))
        where.append(data.qpos[joints].copy())      # the true contact point: where the indenter is
        shear = reader.shear(data)
        if shear is not None:
            shears.append(shear.reshape(-1, shear.shape[-1]).sum(axis=0))
    return _summary(design, reader, images, shears or None, np.mean(where, axis=0), load)


def drag(design, load: float, distance: float = 0.004, speed: float = 0.02, settle: float = 0.4,
         timestep: float = 0.002) -> dict:
    """Press with ``load`` N at the pad's centre, then move the indenter along +x by ``distance`` m at ``speed``
    m/s. Returns the time series ``{"t", "x" (the indenter), "centroid_x", "total", "shear" (or None)}``."""
    check_number("drag: load", load, low=0, low_open=True, high=50)
    check_number("drag: distance", distance, low=0, low_open=True, high=0.02)
    check_number("drag: speed", speed, low=0, low_open=True, high=1.0)
    check_timestep("drag: timestep", timestep)
    model, data, reader = _build(design, (0.0, 0.0), timestep)
    data.ctrl[model.actuator("load").id] = load
    mujoco.mj_step(model, data, round(settle / timestep))
    positions = reader.cell_positions()
    rows = {"t": [], "x": [], "centroid_x": [], "total": [], "shear": []}
    hold_x, x_joint = model.actuator("hold_x").id, model.joint("indenter_x").qposadr[0]
    n = round(distance / speed / timestep)
    for k in range(n + round(0.1 / timestep)):
        data.ctrl[hold_x] = min(k + 1, n) * speed * timestep
        mujoco.mj_step(model, data)
        image = np.clip(reader.read(data), 0, None)
        rows["t"].append(data.time)
        rows["x"].append(data.qpos[x_joint])
        rows["total"].append(image.sum())
        rows["centroid_x"].append((image * positions[..., 0]).sum() / image.sum() if image.sum() > 0 else np.nan)
        shear = reader.shear(data)
        rows["shear"].append(None if shear is None else shear.reshape(-1, shear.shape[-1]).sum(axis=0))
    out = {k: np.asarray(v, dtype=float) for k, v in rows.items() if k != "shear"}
    out["shear"] = None if rows["shear"][0] is None else np.asarray(rows["shear"], dtype=float)
    return out


def winkler_patch_radius(load: float, stiffness: float, pitch: float, radius: float = INDENTER_RADIUS) -> float:
    """The contact radius (m) of a rigid sphere of ``radius`` pressed with ``load`` N into a bed of independent
    springs of ``stiffness`` N/m each, one per ``pitch`` x ``pitch`` cell (a Winkler foundation of modulus
    kappa = stiffness / pitch^2): pressure kappa (delta - r^2 / 2R) gives load = pi kappa R delta^2 and
    a = sqrt(2 R delta) = (4 R load / (pi kappa))^(1/4). Hertz's half-space formula does not apply to
    springs that do not pull on their neighbours."""
    for name, value in (("load", load), ("stiffness", stiffness), ("pitch", pitch), ("radius", radius)):
        check_number(f"winkler_patch_radius: {name}", value, low=0, low_open=True)
    kappa = stiffness / pitch**2
    return float((4 * radius * load / (np.pi * kappa)) ** 0.25)
