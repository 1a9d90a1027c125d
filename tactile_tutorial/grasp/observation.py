"""The observation: one ordered list of named slices, each with its size and the function that fills it.

``SLICES`` is the whole specification: the env concatenates the slices it includes, in this order; its
docstring's Observation table, ``TOUCH_ONLY`` and ``evaluation.load_policy``'s arm check are all read from it.
A new observation is one more ``Slice`` here (``docs/extending.md``). A ``held`` slice is filled once, from
the probe's last step, and reads zeros before it: the policy needs the probe's readings after the fingers
have let go, and a memoryless policy can only have them in its observation.

Fill functions take the env (its public, read-only accessors) and the pad forces of this step.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from tactile_tutorial.grasp.schedule import PHASES


@dataclass(frozen=True)
class Slice:
    """One named part of the observation."""

    name: str
    description: str
    size_doc: str
    """the size as the docstring table writes it, in ``n`` (fingers) and ``k`` (readings per pad)."""
    size: Callable
    """``size(env) -> int``."""
    fill: Callable
    """``fill(env, forces) -> array`` of ``size(env)`` numbers."""
    touch: bool = False
    """only the touch arm observes it."""
    held: bool = False
    """filled from the probe's last step (zeros before)."""
    include: Callable = lambda env: True
    """``include(env) -> bool``: whether this env observes it at all (an ablation may drop it)."""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Slice.name={self.name!r} is invalid: allowed: a non-empty string")
        for name in ("size", "fill", "include"):
            if not callable(getattr(self, name)):
                raise TypeError(f"Slice.{name}={getattr(self, name)!r} is invalid: allowed: a callable taking the env"
                                + (" and the pad forces" if name == "fill" else ""))
        for name in ("touch", "held"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"Slice.{name}={getattr(self, name)!r} is invalid: allowed: True or False")


def _phase(env, forces):
    step = min(env.elapsed_steps, env.schedule.total - 1)
    one_hot = np.zeros(len(PHASES) + 1)
    one_hot[PHASES.index(env.schedule.phase_at(step))] = 1.0
    one_hot[-1] = env.schedule.progress(step)
    return one_hot


def _estimate(env, forces):
    estimate = env.pose_noise.observe(env.estimate, env.np_random)
    turn = 2 * np.pi / (env.object_shape.yaw_period or np.pi)
    return [*estimate[:3], np.cos(turn * estimate[3]), np.sin(turn * estimate[3])]


def _fingers(env):
    return 2 * len(env.hand_config.fingers)


def _readings(env):
    return len(env.hand_config.fingers) * env.tactile_features.size(env.hand_config.sensor.shape)


SLICES: tuple[Slice, ...] = (
    Slice("finger_joints", "finger joint angles (rad), proximal and distal per finger", "2 x n",
          _fingers, lambda env, forces: env.physics.finger_angles()),
    Slice("hand_pose", "hand x, y, z (m) and yaw (rad), relative to the planned grasp pose", "4",
          lambda env: 4, lambda env, forces: env.physics.wrist_pose() - env.planned_grasp),
    Slice("object_estimate", "estimated object x, y, z (m), cos and sin of its yaw over its yaw period "
          "(2 x yaw), world frame", "5", lambda env: 5, _estimate),
    Slice("phase", "one-hot phase and progress through it", f"{len(PHASES) + 1}",
          lambda env: len(PHASES) + 1, _phase),
    Slice("finger_joints_held", "finger joint angles, held from the last probe step", "2 x n",
          _fingers, lambda env, forces: env.physics.finger_angles(), held=True,
          include=lambda env: env.hold_joints),
    Slice("tactile", "readings of every pad, now (``tactile_features``)", "n x k",
          _readings, lambda env, forces: env.tactile_features.taxels(forces), touch=True),
    Slice("tactile_held", "the same readings, held from the last probe step", "n x k",
          _readings, lambda env, forces: env.tactile_features.taxels(forces), touch=True, held=True),
    Slice("contact_held", "per pad: force centroid (x, y in pitches) and total force reading, held", "3 x n",
          lambda env: 3 * len(env.hand_config.fingers),
          lambda env, forces: env.tactile_features.contact(forces), touch=True, held=True),
)
"""the observation, in order."""

TOUCH_ONLY = tuple(s.name for s in SLICES if s.touch)
"""the shipped slices only the touch arm has; everything else both arms observe (``touch_only()`` after
``add_slice``)."""


def add_slice(new: Slice) -> None:
    """Append a slice to the observation (envs built afterwards observe it; checkpoints trained before do not
    fit them, and ``load_policy`` says so)."""
    global SLICES
    if not isinstance(new, Slice) or any(s.name == new.name for s in SLICES):
        raise ValueError(f"slice={new!r} is invalid: allowed: a Slice whose name is not one of "
                         f"{[s.name for s in SLICES]}")
    SLICES = SLICES + (new,)


def touch_only() -> tuple[str, ...]:
    """The slices only the touch arm has, now."""
    return tuple(s.name for s in SLICES if s.touch)


class ObservationSpec:
    """The slices one env observes: their positions, sizes, held values, and the concatenated vector."""

    def __init__(self, env, touch: bool):
        self.slices = tuple(s for s in SLICES if s.include(env) and (touch or not s.touch))
        self.positions: dict[str, slice] = {}
        start = 0
        for s in self.slices:
            size = int(s.size(env))
            self.positions[s.name] = slice(start, start + size)
            start += size
        self.size = start
        self.reset()

    def size_without_touch(self) -> int:
        """The size the no-touch arm's observation has for the same env."""
        touch = {s.name for s in self.slices if s.touch}
        return sum(p.stop - p.start for name, p in self.positions.items() if name not in touch)

    def reset(self) -> None:
        self.held = {s.name: np.zeros(self.positions[s.name].stop - self.positions[s.name].start)
                     for s in self.slices if s.held}

    def hold(self, env, forces) -> None:
        """Keep every held slice's value now (the probe's last step)."""
        for s in self.slices:
            if s.held:
                self.held[s.name] = np.asarray(s.fill(env, forces), dtype=float)

    def build(self, env, forces) -> np.ndarray:
        parts = [self.held[s.name] if s.held else s.fill(env, forces) for s in self.slices]
        return np.concatenate(parts).astype(np.float32)


def table() -> str:
    """The Observation Space table of the env's docstring, from ``SLICES``."""
    rows = ["| slice | observation | size |", "|---|---|---|"]
    for s in SLICES:
        rows.append(f"| {s.name}{' (touch only)' if s.touch else ''} | {s.description} | {s.size_doc} |")
    return "\n".join(rows)
