"""The episode's phase schedule: named phases, their step ranges, and what the policy may move in each.

Every episode of the grasp task runs the same phases in the same order (``PHASES``); a ``PhaseSchedule``
says how many control steps each lasts and in which phases the policy's hand and finger actions act:

    schedule = PhaseSchedule()
    schedule.start("lift"), schedule.end("lift")   # the lift's first step and one past its last
    schedule.phase_at(12)                            # "release"
    schedule.acts("hand", "recenter")                # True

Code outside this module asks by name; nothing indexes phases by position.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PHASES = ("probe", "release", "recenter", "grasp", "lift")
"""the phases, in the order every episode runs them."""
ACTORS = ("hand", "fingers")
"""what the policy moves: the hand (actions 0-3) and the fingers (the rest)."""


@dataclass(frozen=True)
class PhaseSchedule:
    """Phase lengths in control steps, and the phases in which the hand and finger actions take effect."""

    probe: int = 11
    """the fingers close gently and touch the object; long enough for the slower fingers to arrive."""
    release: int = 2
    """the fingers open slightly again; the probe's last readings are held."""
    recenter: int = 5
    """the policy may move the hand to where the object really is."""
    grasp: int = 8
    """the fingers close at full gain."""
    lift: int = 10
    """the hand rises."""
    hand_phases: tuple[str, ...] = ("recenter", "grasp")
    """phases in which the hand actions act (measured: acting in every phase shoves the object)."""
    finger_phases: tuple[str, ...] = ("grasp", "lift")
    """phases in which the finger actions act."""

    def __post_init__(self):
        for name in PHASES:
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 0:
                raise ValueError(f"{name}_steps={value!r} is invalid: allowed: an integer >= 0")
        if self.grasp < 1 or self.lift < 1:
            raise ValueError(f"grasp_steps={self.grasp}, lift_steps={self.lift} are invalid: allowed: >= 1 each "
                             "(there is no grasp without them)")
        for name in ("hand_phases", "finger_phases"):
            phases = getattr(self, name)
            if isinstance(phases, str) or not isinstance(phases, (tuple, list)) or not set(phases) <= set(PHASES):
                raise ValueError(f"{name}={phases!r} is invalid: allowed: a tuple of phases from {list(PHASES)}")
            object.__setattr__(self, name, tuple(phases))
        # computed once: the env asks for phases and starts ~50 times a control step (profiled: a quarter of its
        # Python time went to rebuilding these)
        lengths = {name: int(getattr(self, name)) for name in PHASES}
        starts = dict(zip(PHASES, np.cumsum([0, *lengths.values()])[:-1].tolist()))
        object.__setattr__(self, "_lengths", lengths)
        object.__setattr__(self, "_starts", starts)
        object.__setattr__(self, "_phase_of", tuple(p for p in PHASES for _ in range(lengths[p])))
        acting = set(self.hand_phases) | set(self.finger_phases)
        object.__setattr__(self, "_idle", next((i for i, p in enumerate(self._phase_of) if p in acting), self.total))

    @property
    def lengths(self) -> dict[str, int]:
        """``{phase: steps}`` in order."""
        return dict(self._lengths)

    @property
    def total(self) -> int:
        """Control steps in an episode (its ``max_episode_steps``)."""
        return len(self._phase_of)

    @property
    def idle_steps(self) -> int:
        """The episode's first steps in which the env ignores every action (the probe and the release by default:
        13): whatever a policy does there, the episode is the same, so it can be played once for many policies."""
        return self._idle

    def start(self, phase: str) -> int:
        """The first step of ``phase`` (the number of steps before it)."""
        self._check(phase)
        return self._starts[phase]

    def end(self, phase: str) -> int:
        """One past the last step of ``phase``."""
        return self.start(phase) + self._lengths[phase]

    def steps(self, phase: str) -> range:
        return range(self.start(phase), self.end(phase))

    def phase_at(self, step: int) -> str:
        """The phase step ``step`` belongs to (a step at or past the end belongs to the last phase)."""
        if not isinstance(step, (int, np.integer)) or isinstance(step, bool) or step < 0:
            raise ValueError(f"step={step!r} is invalid: allowed: an integer >= 0 (a control step of the episode)")
        return self._phase_of[min(int(step), self.total - 1)]

    def progress(self, step: int) -> float:
        """How far step ``step`` is into its phase, from 0 at its first step."""
        if not isinstance(step, (int, np.integer)) or isinstance(step, bool) or step < 0:
            raise ValueError(f"step={step!r} is invalid: allowed: an integer >= 0 (a control step of the episode)")
        step = min(int(step), self.total - 1)
        phase = self._phase_of[step]
        return (step - self._starts[phase]) / max(self._lengths[phase], 1)

    def acts(self, actor: str, phase: str) -> bool:
        """Whether the policy's ``actor`` ("hand" or "fingers") actions take effect in ``phase``."""
        self._check(phase)
        if actor not in ACTORS:
            raise ValueError(f"actor={actor!r} is invalid: allowed: one of {list(ACTORS)}")
        return phase in (self.hand_phases if actor == "hand" else self.finger_phases)

    def applied(self, phases, actions) -> np.ndarray:
        """Actions as the env applied them: zero where it ignored them (the hand entries 0-3 outside
        ``hand_phases``, the finger entries outside ``finger_phases``). ``phases``: each step's phase name."""
        phases = list(phases) if not isinstance(phases, str) else None
        try:
            actions = np.array(actions, dtype=float)
        except (TypeError, ValueError):
            actions = np.zeros(0)
        if phases is None or actions.ndim != 2 or actions.shape[0] != len(phases) or actions.shape[1] < 4:
            raise ValueError(f"applied: phases ({'a string' if phases is None else len(phases)}) and actions of "
                             f"shape {actions.shape} are invalid: allowed: a list of phase names and a (len(phases), "
                             "4 + 2 x fingers) array of actions")
        hand = np.array([self.acts("hand", p) for p in phases], dtype=float)
        fingers = np.array([self.acts("fingers", p) for p in phases], dtype=float)
        actions[:, :4] *= hand[:, None]
        actions[:, 4:] *= fingers[:, None]
        return actions

    def phase_of_steps(self) -> list[str]:
        """The phase of every step of an episode, in order (for plots that shade the phases)."""
        return [self.phase_at(t) for t in range(self.total)]

    @staticmethod
    def _check(phase):
        if phase not in PHASES:
            raise ValueError(f"phase={phase!r} is invalid: allowed: one of {list(PHASES)}")
