"""A three-fingered tactile hand, after the Robotiq 3-Finger Adaptive Gripper, built with ``MjSpec``.

Layout (hand frame: z up, fingers pointing down towards the table):

- the **thumb** (Robotiq's "finger A") on the +y side of the palm, facing -y;
- two **fingers** ("B" and "C") side by side on the -y side, at x = +/- 1.25 cm (``ROBOTIQ_FINGERS``), facing +y.

So the grasp *closes along y*, and the two opposing fingertips' pads lie *along x*. Each finger has a
proximal and a distal hinge about the x axis, like the Robotiq's first two phalanges (its third, the
fingertip's own hinge, is fused here to keep the model small), driven by joint-position actuators. The thumb
works against two fingers, so its actuator gain is twice theirs: equal gains shove the object towards the
lone thumb's opposite side (``docs/why.md#notebook-05-the-hand-and-the-objects``). The fingertip's sensor (``HandConfig.sensor``, a design from
``tactile_tutorial.touch.sensors``: the slide-joint taxel pad by default) sits on the inner face of every distal link.
The fingers themselves are ``HandConfig.fingers``: how many there are, where and which way they face, so a
fourth finger is one more ``FingerConfig``.

The wrist is a Cartesian stage: slide joints x, y, z and a yaw hinge, position-controlled, with gravity
compensation, so "hand pose increments" are increments of these four targets.

The fingertip (the distal link's lower part, under the pad) does not collide: its skin is its taxel pad, so
every force the fingertip exerts passes through a taxel and is sensed (a colliding fingertip would carry
part of the grasp unseen, since its edge meets a round object before the pad does).

Contact bits: taxels and the object share bit 1, the fingers' links use bit 2 and collide with the object
(bit 2 in its affinity) but not with their own taxels, and the table uses bit 1 | 2 so nothing sinks in it.
Notebook 05 compares this with notebook 02's scheme (taxels 2/0, links 1/1, objects 1/3), measured.

Friction cone: ``HandConfig.cone`` and ``HandConfig.impratio`` set MuJoCo's ``opt.cone`` and ``opt.impratio``
for the whole scene. The defaults (pyramidal, 1: MuJoCo's own) are what the shipped policies were trained on;
notebook 05 measures the elliptic cone with ``impratio`` 10 that notebook 03 recommends for grasping.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import mujoco
import numpy as np

from tactile_tutorial.checks import check_choice, check_instance, check_number, check_vector, shown
from tactile_tutorial.touch.pads import configure_for_taxels
from tactile_tutorial.touch.sensors import TaxelPad, sensor_from_dict

WRIST_JOINTS = ("hand_x", "hand_y", "hand_z", "hand_yaw")
TAXEL_BIT, LINK_BIT = 1, 2
CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
"""``HandConfig.cone`` names and the MuJoCo friction cones they select."""
PAD_CLEARANCE = 0.002
"""how far the fingertip sensor's lower edge sits above the end of the distal link (m)."""


def finger_joints(finger: str) -> tuple[str, str]:
    """The two hinge joints of a finger (proximal, distal); their actuators carry the same names."""
    return (f"{finger}_proximal", f"{finger}_distal")


def pad_name(finger: str) -> str:
    """The name of a finger's fingertip sensor (its pad body and the prefix of its sensors)."""
    return f"{finger}_pad"


@dataclass(frozen=True)
class FingerConfig:
    """One finger: where it hangs from the palm and which way it closes."""

    name: str
    x: float
    """x offset of its base from the palm centre (m)."""
    side: int
    """+1: on the palm's +y side, closing towards -y (the thumb); -1: on the -y side, closing towards +y."""
    gain_scale: float = 1.0
    """its actuators' gain, damping and armature relative to ``finger_kp`` (the thumb works against two
    fingers, so it has twice theirs)."""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"FingerConfig.name={self.name!r} is invalid: allowed: an identifier")
        if isinstance(self.side, (bool, np.bool_)) or not isinstance(self.side, (int, float, np.number)) \
                or self.side not in (-1, 1):
            raise ValueError(f"FingerConfig.side={shown(self.side)} is invalid: allowed: +1 or -1")
        check_number("FingerConfig.x", self.x)
        check_number("FingerConfig.gain_scale", self.gain_scale, low=0, low_open=True)


ROBOTIQ_FINGERS = (FingerConfig("thumb", 0.0, +1, gain_scale=2.0), FingerConfig("finger_b", +0.0125, -1),
                   FingerConfig("finger_c", -0.0125, -1))
"""Robotiq's basic mode: finger A (the thumb) opposes fingers B and C, 2.5 cm apart."""
FINGERS = tuple(f.name for f in ROBOTIQ_FINGERS)
FINGER_JOINTS = tuple(j for f in FINGERS for j in finger_joints(f))


@dataclass(frozen=True)
class HandConfig:
    """Geometry and control gains of the hand (SI units)."""

    sensor: object = field(default_factory=TaxelPad)
    """the fingertip sensor design (``tactile_tutorial.touch.sensors``; a dict is decoded by
    ``sensor_from_dict``): by default a 3x5 slide-joint taxel pad."""
    fingers: tuple[FingerConfig, ...] = ROBOTIQ_FINGERS
    """the fingers, in the order of the actions, observations and pads."""
    palm_half: tuple[float, float, float] = (0.045, 0.05, 0.01)
    """palm half-sizes."""
    finger_base_y: float = 0.042
    """``|y|`` of the proximal hinges (m)."""
    proximal_length: float = 0.05
    distal_length: float = 0.04
    link_half_width: float = 0.0085
    finger_kp: float = 2.0
    """finger joint-position gain (N m / rad); the thumb gets twice this."""
    joint_range: tuple[float, float] = (-0.6, 1.2)
    """finger hinge range (rad); positive closes."""
    wrist_kp: float = 2000.0
    wrist_yaw_kp: float = 20.0
    cone: str = "pyramidal"
    """MuJoCo's friction cone for every contact of the scene (``opt.cone``): "pyramidal" (MuJoCo's default, the
    shipped runs') or "elliptic" (isotropic; notebook 03 recommends it for grasping, notebook 05 measures it)."""
    impratio: float = 1.0
    """MuJoCo's ``opt.impratio``, friction-to-normal impedance ratio (> 0): 1 is MuJoCo's default and the shipped
    runs'; larger values make friction stiffer (less creep, notebook 03)."""
    timestep: float = 0.004
    """the physics step (s, ``opt.timestep``). The env's control step stays 40 ms: its ``frame_skip`` follows
    (10 substeps at 4 ms, the shipped runs'; 20 at 2 ms, the step of every run trained before issue 12, which
    each run's config records as ``"physics"``). 4 ms kept the 2 ms task for the touch arm: six runs per step
    agreed pooled within a point, as did validation, the floor and the oracle (the no-touch arm lost on the
    sphere, one seed most), with PPO 1.3-1.5x faster (``env.step`` 1.6-1.7x); 5 ms did not (touch success on
    seeds 0-99 fell 1.4 points, the floor moved) and 6.67 ms broke the capsule (``docs/why.md#notebook-05-the-hand-and-the-objects``).
    The taxel spring stays stable: h omega = 1.13 < 2 (notebook 01)."""

    def __post_init__(self):
        object.__setattr__(self, "sensor", sensor_from_dict(self.sensor))
        if not hasattr(self.sensor, "build") or not hasattr(self.sensor, "reader"):
            raise ValueError(f"HandConfig.sensor={self.sensor!r} is invalid: allowed: a sensor design "
                             "(tactile_tutorial.touch.sensors) or a dict for sensor_from_dict")
        if isinstance(self.fingers, (str, dict)) or not isinstance(self.fingers, (tuple, list)):
            raise ValueError(f"HandConfig.fingers={shown(self.fingers)} is invalid: allowed: one or more FingerConfig "
                             "with distinct names")
        fingers = tuple(_finger(i, f) for i, f in enumerate(self.fingers))
        names = [getattr(f, "name", None) for f in fingers]
        if not fingers or not all(isinstance(f, FingerConfig) for f in fingers) or len(set(names)) != len(names):
            raise ValueError(f"HandConfig.fingers={self.fingers!r} is invalid: allowed: one or more FingerConfig "
                             "with distinct names")
        object.__setattr__(self, "fingers", fingers)
        for name in ("finger_kp", "wrist_kp", "wrist_yaw_kp", "finger_base_y", "proximal_length",
                     "distal_length", "link_half_width"):
            check_number(f"HandConfig.{name}", getattr(self, name), low=0, low_open=True)
        half = np.asarray(self.palm_half, dtype=float) if np.ndim(self.palm_half) == 1 else None
        if half is None or half.shape != (3,) or not np.isfinite(half).all() or (half <= 0).any():
            raise ValueError(f"HandConfig.palm_half={self.palm_half!r} is invalid: allowed: three numbers > 0 (m)")
        lo, hi = (self.joint_range + (None, None))[:2] if isinstance(self.joint_range, tuple) else (None, None)
        if not all(isinstance(v, (int, float)) and np.isfinite(v) for v in (lo, hi)) or not lo < hi:
            raise ValueError(f"HandConfig.joint_range={self.joint_range!r} is invalid: allowed: (low, high) in rad, "
                             "low < high")
        check_choice("HandConfig.cone", self.cone, list(CONES))
        check_number("HandConfig.timestep", self.timestep, low=0, low_open=True, high=0.02)
        check_number("HandConfig.impratio", self.impratio, low=0, low_open=True)
        if hasattr(self.sensor, "footprint"):     # a design without one fails where the hand is built, as before
            _check_pad_fits(self)

    @property
    def finger_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fingers)

    @property
    def finger_joints(self) -> tuple[str, ...]:
        """Every finger joint, two per finger in finger order (the order of actions and observations)."""
        return tuple(j for f in self.fingers for j in finger_joints(f.name))

    @property
    def pad_names(self) -> tuple[str, ...]:
        return tuple(pad_name(f.name) for f in self.fingers)

    @classmethod
    def from_dict(cls, value) -> "HandConfig":
        """A config from JSON (the CLI's ``--env-kwargs``): fields by name, ``sensor`` as for
        ``sensor_from_dict``, ``fingers`` as a list of FingerConfig fields."""
        if isinstance(value, cls):
            return value
        allowed = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(value) - set(allowed)) if isinstance(value, dict) else None
        if unknown is None or unknown:
            raise ValueError(f"hand={value!r} is invalid: allowed: a HandConfig or a dict of its fields {allowed}")
        return cls(**{k: tuple(v) if isinstance(v, list) and k != "fingers" else v for k, v in value.items()})


def _finger(index: int, value):
    """``HandConfig.fingers[index]``: a FingerConfig, or a dict of its fields (JSON)."""
    if not isinstance(value, dict):
        return value
    allowed = [f.name for f in dataclasses.fields(FingerConfig)]
    required = [f.name for f in dataclasses.fields(FingerConfig) if f.default is dataclasses.MISSING]
    unknown, missing = sorted(set(value) - set(allowed)), [k for k in required if k not in value]
    if unknown or missing:
        problem = f"unknown fields {unknown}" if unknown else f"missing fields {missing}"
        raise ValueError(f"HandConfig.fingers[{index}]={shown(value)} is invalid: {problem}; allowed: the "
                         f"FingerConfig fields {allowed} ({required} required)")
    return FingerConfig(**value)


def _check_pad_fits(cfg: HandConfig) -> None:
    """Raise unless the sensor's footprint fits every fingertip: shorter along the finger than the distal link
    less ``PAD_CLEARANCE`` (the link's colliding upper part keeps the rest), and no wider than the distance between
    two fingers on one side of the palm (wider pads overlap and press on each other with nothing in the hand).
    For a grid design (rows and columns at a pitch) the message says how many rows and columns fit."""
    width, height = (float(v) for v in cfg.sensor.footprint)
    along = cfg.distal_length - PAD_CLEARANCE
    pairs = [(abs(a.x - b.x), a.name, b.name) for k, a in enumerate(cfg.fingers) for b in cfg.fingers[k + 1:]
             if a.side == b.side]
    across, first, second = min(pairs) if pairs else (np.inf, None, None)
    if height < along and width <= across:
        return
    grid = getattr(cfg.sensor, "config", cfg.sensor)          # a taxel pad's TaxelPadConfig, or a grid design
    if all(hasattr(grid, k) for k in ("rows", "cols", "pitch")):
        pitch = grid.pitch
        fit_rows = max(int(np.ceil(along / pitch - 1e-9)) - 1, 0)    # n * pitch < along
        fit_cols = int(np.floor(across / pitch + 1e-9)) if pairs else None
        fits = (f"at most {fit_rows} rows" + ("" if fit_cols is None else f" and {fit_cols} columns")
                + f" at this {1e3 * pitch:g} mm pitch, a smaller pitch")
        given = (f"rows={grid.rows}" if height >= along else f"cols={grid.cols}") + f" at pitch={pitch:g}"
    else:
        fits = (f"a footprint shorter than {1e3 * along:g} mm along the finger"
                + ("" if not pairs else f" and at most {1e3 * across:g} mm wide"))
        given = f"footprint={tuple(round(v, 6) for v in (width, height))} (m)"
    if height >= along:
        why = (f"the pad would be {1e3 * height:g} mm long, and the {1e3 * cfg.distal_length:g} mm distal link holds "
               f"a pad shorter than {1e3 * along:g} mm (its lower edge {1e3 * PAD_CLEARANCE:g} mm above the tip)")
        fix = "or a longer HandConfig.distal_length"
    else:
        why = (f"the pad would be {1e3 * width:g} mm wide, and the pads of {first} and {second}, "
               f"{1e3 * across:g} mm apart on one side of the palm, would overlap and press on each other")
        fix = "or fingers further apart (FingerConfig.x)"
    raise ValueError(f"HandConfig.sensor: {given} is invalid on this hand: {why}; allowed: {fits}, {fix}")


def _add_finger(spec, palm, cfg: HandConfig, f: FingerConfig):
    """One finger hanging from the palm at (x, side * base_y); ``side`` +1 for the thumb (faces -y)."""
    finger, x, side = f.name, f.x, float(f.side)
    proximal, distal = finger_joints(finger)
    # hinge axis chosen so that a positive angle swings the fingertip towards the palm's centre line
    axis = [-side, 0, 0]
    w = cfg.link_half_width
    # the thumb works against two fingers: twice their gain, and twice their damping and armature so
    # that it closes at the same speed (a faster thumb reaches the object first and shoves it)
    scale = f.gain_scale
    base = palm.add_body(name=f"{finger}_base", pos=[x, side * cfg.finger_base_y, -cfg.palm_half[2]])
    base.add_joint(name=proximal, type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis, range=list(cfg.joint_range),
                   damping=0.05 * scale, armature=0.001 * scale)
    base.add_geom(name=f"{finger}_proximal_link", type=mujoco.mjtGeom.mjGEOM_BOX,
                  size=[w, w * 0.8, cfg.proximal_length / 2], pos=[0, 0, -cfg.proximal_length / 2],
                  mass=0.03, rgba=[0.3, 0.3, 0.35, 1], contype=LINK_BIT, conaffinity=0)
    tip = base.add_body(name=f"{finger}_tip", pos=[0, 0, -cfg.proximal_length])
    tip.add_joint(name=distal, type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis, range=list(cfg.joint_range),
                  damping=0.05 * scale, armature=0.001 * scale)
    # the distal link's upper half collides; its lower half carries the pad and is visual only, so what
    # the fingertip touches it touches through taxels (the pad is the fingertip's skin)
    pad_height = cfg.sensor.footprint[1]
    pad_z = -cfg.distal_length + pad_height / 2 + PAD_CLEARANCE
    upper = -pad_z - pad_height / 2
    tip.add_geom(name=f"{finger}_distal_link", type=mujoco.mjtGeom.mjGEOM_BOX,
                 size=[w, w * 0.8, upper / 2], pos=[0, 0, -upper / 2],
                 mass=0.015, rgba=[0.3, 0.3, 0.35, 1], contype=LINK_BIT, conaffinity=0)
    tip.add_geom(name=f"{finger}_fingertip", type=mujoco.mjtGeom.mjGEOM_BOX,
                 size=[w, w * 0.8, (cfg.distal_length - upper) / 2],
                 pos=[0, 0, -(cfg.distal_length + upper) / 2],
                 mass=0.005, rgba=[0.3, 0.3, 0.35, 1], contype=0, conaffinity=0)
    # pad on the inner face (towards -side * y), its normal pointing at the object
    angle = side * np.pi / 2  # rotate pad z onto -side * y: about x by +side*90 degrees
    quat = [np.cos(angle / 2), np.sin(angle / 2), 0, 0]
    cfg.sensor.build(spec, tip, pad_name(finger), pos=[0, -side * w * 0.8, pad_z], quat=quat)
    for joint in (proximal, distal):
        kp = cfg.finger_kp * f.gain_scale
        spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                          gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[kp] + [0] * 9,
                          biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0, -kp, 0] + [0] * 7,
                          ctrlrange=list(cfg.joint_range), ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE)


def add_hand(spec: mujoco.MjSpec, cfg: HandConfig = HandConfig(), pos=(0.0, 0.0, 0.15)) -> mujoco.MjsBody:
    """Add the wrist stage and the hand to ``spec``; the palm's underside centre starts at ``pos``."""
    check_instance("add_hand: spec", spec, mujoco.MjSpec, "a mujoco.MjSpec")
    check_instance("add_hand: cfg", cfg, HandConfig, "a HandConfig (HandConfig.from_dict for a dict)")
    if spec.body("hand") is not None:
        raise ValueError("add_hand: spec already has a hand (a body named 'hand'); allowed: one hand per spec")
    pos = tuple(check_vector("add_hand: pos", pos, 3))
    stage = spec.worldbody.add_body(name="hand", pos=list(pos), gravcomp=1.0)
    for name, axis in (("hand_x", [1, 0, 0]), ("hand_y", [0, 1, 0]), ("hand_z", [0, 0, 1])):
        stage.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis, damping=70.0, armature=0.1)
    stage.add_joint(name="hand_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1], damping=2.0,
                    armature=0.01)
    stage.add_geom(name="palm", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(cfg.palm_half), mass=0.3,
                   rgba=[0.5, 0.5, 0.55, 1], contype=LINK_BIT, conaffinity=0)
    stage.add_site(name="palm_site", pos=[0, 0, -cfg.palm_half[2]], size=[0.003, 0, 0])
    for finger in cfg.fingers:
        _add_finger(spec, stage, cfg, finger)
    for name in WRIST_JOINTS:
        kp = cfg.wrist_yaw_kp if name == "hand_yaw" else cfg.wrist_kp
        spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                          gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[kp] + [0] * 9,
                          biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0, -kp, 0] + [0] * 7)
    return stage


def geom_class(model: mujoco.MjModel, geom: int) -> str:
    """The contact class of geom ``geom`` of a hand scene: "taxel", "link" (the palm and the finger links),
    "object", "table", or "inert" (geoms that collide with nothing). For counting contacts and candidate pairs
    by class (notebook 05, ``benchmarks/``)."""
    name = model.geom(geom).name
    if "_taxel_" in name:
        return "taxel"
    if name == "palm" or name.endswith("_link"):
        return "link"
    return {"object_geom": "object", "table": "table"}.get(name, "inert")


def hand_scene(cfg: HandConfig = HandConfig()) -> mujoco.MjSpec:
    """A table (top at z = 0), light, cameras and the hand above the table's centre, stepped at
    ``cfg.timestep``. Add an object next."""
    check_instance("hand_scene: cfg", cfg, HandConfig, "a HandConfig (HandConfig.from_dict for a dict)")
    spec = configure_for_taxels(mujoco.MjSpec(), timestep=cfg.timestep)
    spec.modelname = "tactile_hand"
    spec.option.cone, spec.option.impratio = CONES[cfg.cone], cfg.impratio
    world = spec.worldbody
    # no shadows: they hide the force-coloured taxels and make a frame ~5x slower to render
    world.add_light(name="top", pos=[0, 0, 1.0], dir=[0, 0, -1], diffuse=[0.7, 0.7, 0.7], castshadow=False)
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.4, 0.4, 0.01],
                   rgba=[0.85, 0.82, 0.75, 1], friction=[1, 0.005, 0.005], condim=6,
                   contype=TAXEL_BIT | LINK_BIT, conaffinity=TAXEL_BIT | LINK_BIT)
    world.add_camera(name="front", pos=[0.18, -0.3, 0.2], xyaxes=[0.86, 0.5, 0, -0.22, 0.38, 0.9])
    world.add_camera(name="side", pos=[0.32, 0.0, 0.16], xyaxes=[0, 1, 0, -0.45, 0, 0.9])
    # condim 6 on the table gives object-table contacts rolling friction (a contact takes the larger
    # condim of its two geoms), so a ball nudged by a finger stops instead of rolling away; the
    # fingertip contacts keep the object's condim 4, which grips better under MuJoCo's pyramidal cone (the
    # default ``cfg.cone``; notebook 05 measures the elliptic cone too)
    add_hand(spec, cfg)
    return spec
