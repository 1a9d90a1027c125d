"""The noise models: how wrong what the policy is told is, each validated at construction.

- ``PoseNoise``: the object's pose estimate, per episode and per step. Like a camera whose depth error lies
  along its viewing axis, the default puts most of the error along x, across the fingertip pads, which the
  finger joints see only as a small angle difference and the taxels see directly. ``scale`` widens every sigma
  at once (training draws 1.5x wider errors than evaluation; the noise sweeps vary it).
- ``TactileNoise``: the fingertip sensors' readings under sensing conditions (force noise, dead taxels, gain
  errors, a one-step delay), the env's ``tactile_noise``, for evaluation and for training. Off by default.

Both live here, not in ``sensors``, because both are the same concept: the gap between the physics' truth and
what the policy observes. ``sensors`` says what a sensor measures; this module says how wrong it reads.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import numbers
from dataclasses import dataclass

import numpy as np

from tactile_tutorial.checks import check_number, check_rng, check_vector, shown


@dataclass(frozen=True)
class PoseNoise:
    """Per-episode estimate error ~ N(0, scale * sigma) per axis and N(0, scale * yaw_sigma) in yaw."""

    sigma: tuple[float, float, float] = (0.01, 0.003, 0.003)
    """standard deviation of the position error along x, y, z (m)."""
    yaw_sigma: float = 0.1
    """standard deviation of the yaw error (rad), for objects that have a yaw."""
    scale: float = 1.0
    """multiplies every sigma (1.0: the env's noise; training uses 1.5)."""
    jitter: float = 0.0
    """standard deviation of fresh noise added to the *observed* position estimate at every step (m)."""

    def __post_init__(self):
        object.__setattr__(self, "sigma", tuple(float(v) for v in check_vector("pose_noise", self.sigma, 3, low=0.0)))
        check_number("yaw_noise", self.yaw_sigma, low=0)
        check_number("noise_scale", self.scale, low=0)
        check_number("estimate_jitter", self.jitter, low=0)

    @property
    def position_sigma(self) -> np.ndarray:
        """The scaled per-axis sigma (m)."""
        return self.scale * np.asarray(self.sigma)

    @property
    def scaled_yaw_sigma(self) -> float:
        return self.scale * self.yaw_sigma

    def sample(self, rng: np.random.Generator, has_yaw: bool) -> np.ndarray:
        """One episode's error (x, y, z in m, yaw in rad; yaw 0 for an object without one)."""
        error = rng.normal(0.0, self.position_sigma)
        yaw = rng.normal(0.0, self.scaled_yaw_sigma) if has_yaw else 0.0
        return np.array([*error, yaw])

    def observe(self, estimate: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The estimate as observed at one step: with ``jitter`` on its position, else unchanged."""
        estimate = estimate.copy()
        if self.jitter:
            estimate[:3] += rng.normal(0.0, self.jitter, 3)
        return estimate


# ------------------------------------------------------------------------------------- tactile sensing noise
TYPICAL_TAXEL_FORCE = 0.9
"""A taxel's typical reading in a grasp (N): the median nonzero taxel force over the grasp and lift phases of
the oracle's episodes (the paper's four objects, seeds 0-24), measured at 0.893 N with::

    python -c "import numpy as np; from tactile_tutorial.grasp.env import TactileGraspEnv; \\
    from tactile_tutorial.grasp.baselines import oracle_policy; from tactile_tutorial.grasp.rollout import rollout; \\
    env = TactileGraspEnv(); eps = [rollout(env, oracle_policy, s, {'object': o}, record=['forces', 'phases']) \\
    for o in env.objects for s in range(25)]; f = np.concatenate([e['forces'][1:][np.isin(e['phases'], \\
    ['grasp', 'lift'])].ravel() for e in eps]); print(np.median(f[f > 0]))"

(the middle half of those readings lies in 0.52-1.48 N). The gentle probe presses far less: its median nonzero
taxel force is 0.14 N, so ``force_sigma=0.15`` is already a noise as large as a typical probe reading.
``TactileNoise.force_sigma`` is a fraction of this reference."""

MAX_RELATIVE_SIGMA = 100.0
"""the largest ``TactileNoise.force_sigma`` and ``gain_sigma``: both are relative (a fraction of
``TYPICAL_TAXEL_FORCE``, a fraction of the force). At 100 a taxel's noise is 90 N, a hundred typical grasp readings,
and its gain off by up to hundreds of times: the reading is noise alone long before, and the shipped sweeps go to
0.5. Far larger sigmas (1e308) overflowed the reading to inf, a non-finite observation, silently."""

_TAG = 0x7AC71E
"""mixed into the tactile generator's seed, so its stream is not the env generator's own."""


@dataclass(frozen=True)
class TactileNoise:
    """Tactile sensing conditions: how a fingertip sensor's reading differs from the physics' contact forces.

    Applied to every sensor image (a cell of it is a taxel of the shipped pad; all the hand's pads together,
    before the ``tactile_stride``), per episode and per step, in this order::

        sensed = alive * max(0, gain * F + force_sigma * TYPICAL_TAXEL_FORCE * N(0, 1))

    then delivered ``delay`` control steps late. All zeros (the default) is no noise at all.
    """

    force_sigma: float = 0.0
    """standard deviation of fresh Gaussian noise on each taxel's force at every step, as a fraction of
    ``TYPICAL_TAXEL_FORCE`` (0.5: 0.45 N), at most ``MAX_RELATIVE_SIGMA``; a noisy reading is clipped at 0 (a skin
    reads no pull), so an untouched taxel reads a rectified normal noise (0 half the time)."""
    dead_fraction: float = 0.0
    """fraction of the taxels that read exactly 0 for the whole episode: ``round(dead_fraction * taxels)`` of
    them, drawn anew each episode, uniformly without replacement over all the hand's taxels."""
    gain_sigma: float = 0.0
    """per-taxel calibration error, drawn each episode: taxel i reads ``gain_i * F`` with ``gain_i = max(0, 1 +
    gain_sigma * N(0, 1))`` (0.5: half the taxels off by more than 34 %, about 2 % reading nothing), at most
    ``MAX_RELATIVE_SIGMA``."""
    delay: int = 0
    """control steps the reading arrives late: 0, or 1 (the policy sees the previous step's reading; at the
    reset, the first reading itself)."""

    def __post_init__(self):
        check_number("TactileNoise.force_sigma", self.force_sigma, low=0, high=MAX_RELATIVE_SIGMA)
        check_number("TactileNoise.dead_fraction", self.dead_fraction, low=0, high=1)
        check_number("TactileNoise.gain_sigma", self.gain_sigma, low=0, high=MAX_RELATIVE_SIGMA)
        if not (isinstance(self.delay, numbers.Integral) and not isinstance(self.delay, (bool, np.bool_))
                and self.delay in (0, 1)):
            raise ValueError(f"TactileNoise.delay={shown(self.delay)} is invalid: allowed: 0 or 1 (control steps)")

    @classmethod
    def from_dict(cls, value) -> "TactileNoise":
        """The env's ``tactile_noise`` argument: None (no noise), a ``TactileNoise``, or a dict of its fields
        (JSON, the CLI's ``--env-kwargs``)."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        allowed = [f.name for f in dataclasses.fields(cls)]
        if not isinstance(value, dict):
            raise ValueError(f"tactile_noise={shown(value)} is invalid: allowed: None, a TactileNoise or a dict of "
                             f"its fields {allowed}")
        unknown = sorted(map(str, set(value) - set(allowed)))
        if unknown:
            raise ValueError(f"tactile_noise={shown(value)} is invalid: unknown fields {unknown}; allowed: {allowed}")
        return cls(**value)

    @property
    def active(self) -> bool:
        """Whether any condition is on (an inactive one leaves the env exactly as without it)."""
        return bool(self.force_sigma or self.dead_fraction or self.gain_sigma or self.delay)

    def episode(self, source: np.random.Generator, shape) -> "TactileNoiseEpisode":
        """One episode's conditions for sensor images of ``shape`` (pads, rows, cols), from a generator of its
        own seeded by ``source``'s state, *without drawing from it*: the env's pose draws are the same with and
        without tactile noise, and the same seed gives the same conditions.

        The dead taxels, the gains and the per-step force noise each have their own stream, so a sweep over one
        condition sees the same draws at every level (the taxels dead at 10 % are among those dead at 20 %)."""
        check_rng("TactileNoise.episode: source", source)
        state = json.dumps(source.bit_generator.state, sort_keys=True,
                           default=lambda v: v.tolist() if hasattr(v, "tolist") else str(v)).encode()
        entropy = int.from_bytes(hashlib.sha256(state).digest()[:16], "big")
        dead_rng, gain_rng, force_rng = (np.random.default_rng(s) for s in
                                         np.random.SeedSequence([entropy, _TAG]).spawn(3))
        shape = tuple(int(n) for n in shape)
        n = int(np.prod(shape))
        alive = np.ones(n, dtype=bool)
        alive[dead_rng.permutation(n)[: int(round(self.dead_fraction * n))]] = False
        gain = np.maximum(0.0, 1.0 + self.gain_sigma * gain_rng.standard_normal(shape))
        return TactileNoiseEpisode(self, alive.reshape(shape), gain, force_rng)


class TactileNoiseEpisode:
    """One episode of ``TactileNoise``: its dead taxels and gains (drawn at the start), its stream of force
    noise, and the reading the delay holds back. ``sense(forces)`` turns one step's physics forces into the
    reading the policy gets; call it once per step."""

    def __init__(self, noise: TactileNoise, alive: np.ndarray, gain: np.ndarray, rng: np.random.Generator,
                 previous: np.ndarray | None = None):
        self.noise, self.rng, self.previous = noise, rng, previous
        self.alive, self.gain = np.asarray(alive, dtype=bool), np.asarray(gain, dtype=float)

    @property
    def dead(self) -> np.ndarray:
        """(pads, rows, cols): True where the taxel reads 0 this episode."""
        return ~self.alive

    def sense(self, forces: np.ndarray) -> np.ndarray:
        """This step's reading of ``forces`` (N, the shape the episode was drawn for), delivered ``delay`` late."""
        forces = np.asarray(forces, dtype=float)
        reading = self.gain * forces
        if self.noise.force_sigma:
            reading = reading + self.noise.force_sigma * TYPICAL_TAXEL_FORCE * self.rng.standard_normal(forces.shape)
        reading = np.where(self.alive, np.maximum(reading, 0.0), 0.0)
        if not self.noise.delay:
            return reading
        late = reading if self.previous is None else self.previous
        self.previous = reading
        return late

    def get_state(self) -> dict:
        """JSON-ready: what the rest of the episode's readings depend on."""
        return {"alive": self.alive.tolist(), "gain": self.gain.tolist(), "rng": self.rng.bit_generator.state,
                "previous": None if self.previous is None else self.previous.tolist()}

    @classmethod
    def from_state(cls, noise: TactileNoise, state: dict) -> "TactileNoiseEpisode":
        """The episode ``get_state()`` described, continuing exactly."""
        rng = np.random.default_rng()
        rng.bit_generator.state = state["rng"]
        previous = None if state["previous"] is None else np.asarray(state["previous"], dtype=float)
        return cls(noise, np.asarray(state["alive"], dtype=bool), np.asarray(state["gain"], dtype=float), rng,
                   previous)
