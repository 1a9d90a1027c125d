"""The grasp reward: raw terms computed once, then scaled (and capped) by one config keyed by term name.

As in MuJoCo Playground, each term's *raw* quantity (a count, metres, radians, a fraction, 0/1) is computed
once per step from the physics (``DEFINITIONS``: a new term is one ``Term`` there, or ``add_term``), and
``RewardConfig.weigh`` turns them into the reward's terms: ``scale * min(raw, cap)``.
Penalties have negative scales. The env returns both (``info["raw_terms"]``, ``info["reward_terms"]``), so an
episode logged once can be re-weighted offline under any config (``weigh_array``), exactly.

The paper's reward is ``R_grasp = beta T - gamma |G_diff[:3]| - |G_diff[7:]| - D_diff - O_diff``. Its beta is
the ``contact`` scale and its gamma minus the ``hand_displacement`` scale. The notebooks write ``N_c`` for the
paper's T and ``w_h`` for its gamma, so that T and gamma keep one meaning each (notebook 07's episode length and
PPO's discount, ``TrainConfig.gamma``).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Callable

import numpy as np

from tactile_tutorial.checks import check_name, check_number, shown


@dataclass(frozen=True)
class StepState:
    """What a raw term may look at after a step (the env fills it; terms read, never write)."""

    physics: object
    """the scene's named getters (``physics.GraspPhysics``), after the step."""
    forces: np.ndarray
    """the pads' force images after the step (N)."""
    phase: str
    """the phase of the step just taken."""
    finger_target: np.ndarray
    """the finger joint targets of this step (default motion + the policy's correction, rad)."""
    plan: np.ndarray
    """the planned wrist pose the hand heads for next (x, y, z, yaw; raised during the lift)."""
    planned_start: np.ndarray
    """the planned wrist pose at the start of the episode."""
    object_start: np.ndarray
    """the object's position after the reset (m)."""
    object_start_quat: np.ndarray
    success: bool
    """the episode ended with the object held (only ever True on the last step)."""
    config: "RewardConfig"


@dataclass(frozen=True)
class Term:
    """One reward term: its raw quantity, what it measures, and its shipped scale."""

    name: str
    unit: str
    scale: float
    """the shipped scale (negative for a penalty)."""
    raw: Callable[[StepState], float]

    def __post_init__(self):
        check_name("Term.name", self.name)
        if not isinstance(self.unit, str):
            raise ValueError(f"Term.unit={shown(self.unit)} is invalid: allowed: a string (what the raw value "
                             "measures)")
        check_number("Term.scale", self.scale)
        if not callable(self.raw):
            raise TypeError(f"Term.raw={shown(self.raw)} is invalid: allowed: a callable raw(state: StepState) -> "
                            "float")


def _length(vector: np.ndarray) -> float:
    """``np.linalg.norm`` of a vector, bit for bit (numpy's is sqrt(v . v) too), without its per-call overhead."""
    return math.sqrt(vector.dot(vector))


def _object_target(s: StepState) -> np.ndarray:
    target = s.object_start.copy()  # where the object should be: at rest, then carried up with the hand
    if s.phase == "lift":
        target[2] += s.plan[2] - s.planned_start[2]
    return target


DEFINITIONS: dict[str, Term] = {t.name: t for t in (
    # the paper's terms: beta T - gamma |G_diff[:3]| - |G_diff[7:]| - D_diff - O_diff
    Term("contact", "fingertips in contact (the paper's T)", 1.0,
         lambda s: fingertips_in_contact(s.forces, s.config.contact_threshold)),
    Term("hand_displacement", "m, |hand position - planned position| (the plan includes the lift)", -20.0,
         lambda s: _length(s.physics.wrist_pose()[:3] - s.plan[:3])),
    Term("finger_deviation", "rad, |finger joints - default motion's targets|_1", -1.0,
         lambda s: float(np.abs(s.physics.finger_angles() - s.finger_target).sum())),
    Term("object_position", "m, |object position - where it should be| (at rest, carried up in the lift)", -20.0,
         lambda s: _length(s.physics.object_position() - _object_target(s))),
    Term("object_orientation", "rad, angle from its start orientation", -1.0,
         lambda s: object_angle(s.physics.object_quat(), s.object_start_quat)),
    # departures: the paper's terms alone never pay for lifting, and a success that pays more than touching
    # costs rules out the "don't touch" optimum (docs/why.md#notebook-06-reward-design)
    Term("lift", "fraction of lift_full_height the object is above its rest, in the lift phase (else 0)", 2.0,
         lambda s: min(max(s.physics.object_height(), 0.0) / s.config.lift_full_height, 1.0)
         if s.phase == "lift" else 0.0),
    Term("success", "1 on the last step of a successful episode, else 0", 15.0,
         lambda s: 1.0 if s.success else 0.0),
)}
"""every term, in the order the reward sums them: a new term is one more entry (``add_term``)."""

TERMS = tuple(DEFINITIONS)
"""the shipped terms' names, in order (the columns of a recorded episode's ``reward_terms``)."""
PAPER_SCALES = {t.name: t.scale for t in DEFINITIONS.values()}
"""the shipped scales: beta = 1, gamma = 20, a unit weight on the finger deviation, 20 per metre of object
error; ``lift`` and ``success`` are departures from the paper."""
PAPER_CAPS = {"object_position": 0.05, "object_orientation": 0.5}
"""caps on the object errors (m, rad): a rolled-away object costs a bounded amount, so not touching it is never
cheaper than trying (the "don't touch" optimum of an unbounded penalty)."""
MAX_SCALE = 1e6
"""the largest ``|scale|`` a ``RewardConfig`` takes. The shipped scales are at most 20; a raw term is a count of
fingertips, metres, radians or a fraction, so with ``|scale| <= 1e6`` a step's reward stays within about 1e7 and an
episode's (at most ``grasp.env.MAX_EPISODE_STEPS`` steps) within about 1e10, finite in float32 (SB3's buffers) and
in its running return statistics (which square returns). A scale like 1e308 turned a reward into inf silently."""


def add_term(term: Term) -> None:
    """Register a new term (after the others); configs made afterwards include it at ``term.scale``."""
    if not isinstance(term, Term) or term.name in DEFINITIONS:
        raise ValueError(f"term={term!r} is invalid: allowed: a Term whose name is not one of {list(DEFINITIONS)}")
    DEFINITIONS[term.name] = term


def raw_terms(state: StepState) -> dict[str, float]:
    """Every registered term's raw quantity after a step, computed once."""
    return {name: term.raw(state) for name, term in DEFINITIONS.items()}


@dataclass(frozen=True)
class RewardConfig:
    """Every reward knob: scales and caps keyed by term name, and the thresholds the raw terms use."""

    scales: dict = field(default_factory=dict)
    """``{term: scale}``; terms not named keep their ``Term.scale``. A term's reward is ``scale * min(raw, cap)``."""
    caps: dict = field(default_factory=lambda: dict(PAPER_CAPS))
    """``{term: cap}`` on the raw value before scaling (terms without a cap are not capped)."""
    contact_threshold: float = 0.05
    """a fingertip is "in contact" (counts in T) when its pad's total normal force exceeds this (N)."""
    lift_full_height: float = 0.05
    """the lift term reaches 1 when the object is this far above its rest (m)."""

    def __post_init__(self):
        defaults = {t.name: t.scale for t in DEFINITIONS.values()}
        given = _mapping("reward scales", self.scales)
        for name, table in (("scales", given), ("caps", _mapping("reward caps", self.caps))):
            unknown = sorted(set(table) - set(defaults))
            if unknown:
                raise ValueError(f"RewardConfig.{name}: unknown terms {unknown}; allowed: {list(defaults)}")
        scales = {name: given.get(name, scale) for name, scale in defaults.items()}
        for name, table in (("scales", scales), ("caps", self.caps)):
            for term, value in table.items():
                check_number(f"RewardConfig.{name}[{term!r}]", value, low=0 if name == "caps" else None)
        for term, value in scales.items():
            if abs(value) > MAX_SCALE:
                raise ValueError(f"RewardConfig.scales[{term!r}]={shown(value)} is invalid: allowed: a finite number "
                                 f">= {-MAX_SCALE:g} and <= {MAX_SCALE:g} (a larger scale can make a step's or an "
                                 "episode's reward overflow to inf, silently)")
        object.__setattr__(self, "scales", MappingProxyType(dict(scales)))
        object.__setattr__(self, "caps", MappingProxyType(dict(self.caps)))
        check_number("RewardConfig.contact_threshold", self.contact_threshold, low=0)
        check_number("RewardConfig.lift_full_height", self.lift_full_height, low=0, low_open=True)

    @classmethod
    def from_dict(cls, value) -> "RewardConfig":
        """From JSON (the CLI's ``--env-kwargs``): term names set scales (``{"hand_displacement": -5}``);
        ``caps``, ``contact_threshold`` and ``lift_full_height`` set those fields."""
        if isinstance(value, cls):
            return value
        if not isinstance(value, dict):
            raise ValueError(f"reward={value!r} is invalid: allowed: a RewardConfig or a dict of term scales "
                             f"{list(TERMS)} and fields {[f.name for f in dataclasses.fields(cls)]}")
        fields, terms = {f.name for f in dataclasses.fields(cls)}, list(DEFINITIONS)
        unknown = sorted(set(value) - set(terms) - fields)
        if unknown:
            raise ValueError(f"reward={value!r} is invalid: unknown keys {unknown}; allowed: the terms "
                             f"{terms} (their scales) and {sorted(fields)}")
        scales = {**value.get("scales", {}), **{k: v for k, v in value.items() if k in terms}}
        rest = {k: v for k, v in value.items() if k in fields and k != "scales"}
        return cls(scales=scales, **rest)

    def replace(self, **scales) -> "RewardConfig":
        """A copy with some terms' scales changed: ``config.replace(hand_displacement=-5.0)``."""
        return dataclasses.replace(self, scales={**self.scales, **scales})

    def to_json(self) -> dict:
        return {"scales": dict(self.scales), "caps": dict(self.caps), "contact_threshold": self.contact_threshold,
                "lift_full_height": self.lift_full_height}

    @property
    def terms(self) -> tuple[str, ...]:
        """The terms' names, in the order ``weigh`` returns them and ``weigh_array`` takes columns."""
        return tuple(self.scales)

    def weigh(self, raw: dict[str, float]) -> dict[str, float]:
        """The reward's terms from the raw ones, in order: ``scale * min(raw, cap)``."""
        try:
            return {name: self.scales[name] * (min(raw[name], self.caps[name]) if name in self.caps else raw[name])
                    for name in self.scales}
        except (KeyError, TypeError):
            missing = [n for n in self.scales if n not in raw] if hasattr(raw, "keys") else list(self.scales)
            raise ValueError(f"weigh: raw={shown(raw)} is invalid: allowed: a dict of a number per term "
                             f"{list(self.scales)}" + (f"; missing {missing}" if missing else "")) from None

    def weigh_array(self, raw: np.ndarray) -> np.ndarray:
        """``weigh`` on recorded raw terms: ``(steps, len(terms))`` in ``terms`` order, same shape out."""
        try:
            raw = np.asarray(raw, dtype=float)
        except (TypeError, ValueError):
            raw = np.zeros(0)
        if raw.ndim != 2 or raw.shape[1] != len(self.scales):
            raise ValueError(f"weigh_array: raw of shape {raw.shape} is invalid: allowed: (steps, {len(self.scales)}), "
                             f"one column per term in the order {list(self.scales)}")
        caps = np.array([self.caps.get(name, np.inf) for name in self.scales])
        return np.array(list(self.scales.values())) * np.minimum(raw, caps)

    def __hash__(self):
        return hash((tuple(self.scales.items()), tuple(self.caps.items()), self.contact_threshold,
                     self.lift_full_height))

    def __eq__(self, other):
        return isinstance(other, RewardConfig) and self.to_json() == other.to_json()


def _mapping(name, value) -> dict:
    if not hasattr(value, "items"):
        raise ValueError(f"{name}={value!r} is invalid: allowed: a dict keyed by term name, from {list(DEFINITIONS)}")
    return dict(value)


def fingertips_in_contact(forces: np.ndarray, threshold: float) -> int:
    """The paper's T: how many pads' total normal force exceeds ``threshold`` (N); ``forces`` (pads, ...)."""
    forces = np.asarray(forces)
    return int((forces.reshape(len(forces), -1).sum(axis=1) > threshold).sum())


def object_angle(quat: np.ndarray, start_quat: np.ndarray) -> float:
    """The angle (rad) between two unit quaternions: how far the object has turned from its start."""
    dot = abs(float(np.dot(quat, start_quat)))
    return float(2 * np.arccos(min(dot, 1.0)))


def action_rate(actions: np.ndarray) -> float:
    """How much an action sequence jitters: the summed ``|a_t - a_(t-1)|`` over steps and entries (what an
    action-rate penalty would charge, per unit scale; the shipped reward has none)."""
    return float(np.abs(np.diff(np.asarray(actions, dtype=float), axis=0)).sum())
