"""The paper's grasping task as a Gymnasium environment: grasp an object whose pose estimate is wrong.

The env is the Gymnasium face; its parts live in modules named for what they are: ``physics`` (the scene and
its named getters), ``schedule`` (the phases), ``noise`` (the pose-noise model), ``sensors`` (the fingertip
sensor design and its features), ``observation`` (the named slices) and ``reward`` (raw terms times scales).
``tests/test_grasp_env.py`` checks the docstring's tables against the actual spaces.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tactile_tutorial.checks import check_flag, check_number, check_vector, shown
from tactile_tutorial.grasp import observation
from tactile_tutorial.grasp.hand import HandConfig
from tactile_tutorial.grasp.noise import PoseNoise, TactileNoise, TactileNoiseEpisode
from tactile_tutorial.grasp.objects import SHAPES, object_names
from tactile_tutorial.grasp.physics import CLOSED_FINGERS, EASED_FINGERS, GraspPhysics
from tactile_tutorial.grasp.reward import RewardConfig, StepState, fingertips_in_contact, raw_terms
from tactile_tutorial.grasp.schedule import PhaseSchedule
from tactile_tutorial.touch.sensors import TactileFeatures

TOUCH_ONLY = observation.TOUCH_ONLY
FALLING_SPEED = 0.2
"""an object sinking faster than this (m/s) at the last step is falling, not held."""
_SNAPSHOT = ("estimate", "estimate_error", "planned", "hand_correction", "finger_correction", "object_start",
             "object_start_quat")
"""the episode's own arrays that ``get_state`` keeps beside the physics, the step, the held slices and the RNG."""
FINGER_CORRECTION_LIMIT = 0.5
"""the policy's accumulated finger corrections stay within +/- this (rad)."""
RESET_OPTIONS = ("object", "pose_error")
"""the keys ``reset(options=...)`` reads: the object by name, and a forced pose error (x, y, z, yaw)."""


CONTROL_PERIOD = 0.04
"""seconds per control step: the phase lengths, the action scales and the gains are tuned for it."""
MAX_EPISODE_STEPS = 1000
"""the phases' lengths together (``probe_steps`` ... ``lift_steps``) are at most this many control steps: 40 s at
the 40 ms control step, where the default schedule takes 36 (1.44 s). The schedule keeps a phase per step, so a
length like 10**9 would fill the memory (or hang) before the first episode."""


def check_episode_length(lengths: dict) -> None:
    """Raise unless the phase lengths ``{"probe_steps": n, ...}`` fit ``MAX_EPISODE_STEPS`` together, naming the
    longest phase and what it may be. Lengths that are not integers >= 0 are left to ``PhaseSchedule``, which
    refuses them by name."""
    counted = {k: int(v) for k, v in lengths.items()
               if isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 0}
    total = sum(counted.values())
    if total <= MAX_EPISODE_STEPS:
        return
    name = max(counted, key=counted.get)
    others = total - counted[name]
    high = max(MAX_EPISODE_STEPS - others, 0)
    raise ValueError(f"{name}={counted[name]} is invalid: allowed: an integer >= 0 and <= {high} (an episode's phases "
                     f"take at most MAX_EPISODE_STEPS = {MAX_EPISODE_STEPS} control steps together, "
                     f"{MAX_EPISODE_STEPS * CONTROL_PERIOD:g} s at the {CONTROL_PERIOD:g} s control step; the other "
                     f"phases take {others} here)")


def control_substeps(timestep: float, frame_skip: int | None = None) -> int:
    """Physics steps per control step: ``frame_skip`` if given, else ``CONTROL_PERIOD / timestep``, which must
    then be a whole number (2 ms: 20, 4 ms: 10, 5 ms: 8)."""
    if frame_skip is not None:
        return int(frame_skip)
    substeps = round(CONTROL_PERIOD / timestep)
    if substeps < 1 or abs(substeps * timestep - CONTROL_PERIOD) > 1e-9:
        raise ValueError(f"HandConfig.timestep={timestep:g} is invalid with frame_skip=None: allowed: a timestep that "
                         f"divides the {CONTROL_PERIOD:g} s control step (0.002, 0.004, 0.005, ...), or an explicit "
                         "frame_skip")
    return substeps


class TactileGraspEnv(gym.Env):
    """Grasp and lift an object with a tactile hand, from a wrong estimate of its pose.

    ## Description
    The hand (``tactile_tutorial.grasp.hand``: after the Robotiq 3-Finger Gripper, a tactile sensor on each
    fingertip, by default a 3x5 taxel pad) starts at the grasp pose *planned from a noisy estimate* of the
    object's pose, fingers open. Each episode follows a fixed schedule of phases (``env.schedule``, a
    ``PhaseSchedule``); a default motion does the grasp, and the policy's actions are corrections on top:

    | phase | steps | default motion | what the policy can do (default) |
    |---|---|---|---|
    | probe | ``probe_steps`` | fingers close gently (``probe_gain`` of the full gain) | nothing |
    | release | ``release_steps`` | fingers open slightly again; the probe's readings are held | nothing |
    | recenter | ``recenter_steps`` | nothing | move the hand to where the object really is |
    | grasp | ``grasp_steps`` | fingers close at full gain | correct the hand and the fingers |
    | lift | ``lift_steps`` | the hand rises by ``lift_height`` | correct the fingers |

    Why (measured, ``docs/why.md#notebook-05-the-hand-and-the-objects``): proprioception reveals the pose error along the closing axis (y),
    where the grasp self-centres; the error *across* the pads (x) shows in the joints as a difference of a
    few hundredths of a radian between the two fingers on one side, and directly in the taxels. The gentle
    probe touches without shoving; holding its readings lets a memoryless policy act on them once the
    fingers have opened; the recenter window lets it act. Acting in every phase (0.60 mean success at 100k
    steps) did worse than these windows (0.88): exploration noise in the probe and lift shoves the object.
    ``probe_steps=0`` is the ablation without a probe; ``touch=False`` drops every touch slice and nothing else.

    ## Action Space
    ``Box(-1, 1, (4 + 2 n,), float32)`` for n fingers (10 for the default three), scaled and added to the
    targets of the position actuators:

    | index | action | unit of 1.0 |
    |---|---|---|
    | 0-2 | hand x, y, z increment | ``max_hand_step`` m |
    | 3 | hand yaw increment | ``max_yaw_step`` rad |
    | 4- | finger joint increments, (proximal, distal) per finger | ``max_finger_step`` rad |

    Finger increments accumulate into a correction (within +/- 0.5 rad) added to the default motion's
    targets. The hand's z target has a floor, the arm's workspace limit: the lowest point of the skin stays
    ``table_clearance`` above the table. Without it (``table_clearance=None``) PPO learned to press the pads
    into the table, which pinned the hand by friction and filled the touch readings with the table.

    ## Observation Space
    ``Box(-inf, inf, (size,), float32)``, the slices of ``tactile_tutorial.grasp.observation.SLICES`` in order
    (``env.observation_slices`` names their positions):

    {observation_table}

    n is the number of fingers, k the readings per pad after ``tactile_stride`` (15 for the default 3x5 pad at
    stride 1, 6 at stride 2). Readings are ``log1p(F / 0.1 N)`` (``TactileFeatures``).

    Under ``tactile_noise`` (``noise.TactileNoise``: Gaussian force noise, dead taxels, per-taxel gain errors,
    a one-step delay) every slice that reads touch (the three touch slices, and any added slice's ``fill``)
    gets the *sensed* forces, before the transform; the reward, ``info`` (``fingertips_in_contact``),
    ``pad_forces()``, the recorders' ``forces`` and the render keep the physics' truth: the task is the same,
    only the policy's sense of touch is worse. Its draws come from a generator of its own, seeded from the
    env's at each reset without drawing from it, so a seed gives the same pose error with and without it. The
    no-touch arm takes it too and observes exactly what it observes without (no touch slice to change): it is
    the control of a sweep over sensing conditions.

    ## Rewards
    The paper's ``R_grasp = beta T - gamma |G_diff[:3]| - |G_diff[7:]| - D_diff - O_diff``, as raw terms
    (``reward.DEFINITIONS``, computed once per step; ``plan`` is the pose the hand heads for next) times the
    scales of one ``RewardConfig`` keyed by term name (``tactile_tutorial.grasp.reward``); ``info["raw_terms"]``
    holds the raw terms, ``info["reward_terms"]`` the scaled ones, which sum to the reward. ``contact`` (beta
    T), ``hand_displacement``, ``finger_deviation``, ``object_position`` and ``object_orientation`` (capped)
    are the paper's; ``lift`` and ``success`` are named departures.

    ## Starting State
    The object rests at a random position (uniform within +/- ``workspace`` m) and yaw (uniform over its yaw
    period; none for a body of revolution). The estimate = truth + an error from ``PoseNoise`` (per-axis
    ``pose_noise`` and ``yaw_noise``, times ``noise_scale``); ``estimate_jitter`` adds fresh noise to the
    *observed* estimate at every step. The hand starts at the grasp planned from the estimate: above it,
    pads ``grasp_height_offset`` below its centre height (below a round object's equator the pads squeeze
    it up into the hand), yaw the estimated yaw.

    ## Episode End
    - Termination: after the last lift step. The phase is observed, so the schedule's end is a terminal state,
      not a time limit (as truncation, PPO would bootstrap a value from a state that looks like the one before).
    - Termination early: only when the physics becomes unstable (a MuJoCo warning or a non-finite state), with
      ``info["physics_error"] = True`` and every reward term 0. A knocked-away object does *not* end the
      episode: that would also end its penalties, and a policy could learn to shove to stop.
    - Truncation: never. ``info["is_success"]``: on the last step, the object is at least ``success_height``
      above its rest and not falling (sinking slower than 0.2 m/s): it is held.

    ## Arguments
    ``object`` (a name of ``objects.SHAPES``, a list of names, "paper" or "all"), ``touch``, ``pose_noise``,
    ``yaw_noise``, ``noise_scale``, ``estimate_jitter``, ``tactile_stride``, ``probe_steps``,
    ``release_steps``, ``recenter_steps``, ``grasp_steps``, ``lift_steps`` (together at most
    ``MAX_EPISODE_STEPS``, 1000 control steps), ``hand_phases`` and
    ``finger_phases`` (where the hand and finger actions act), ``probe_gain``, ``reward`` (a ``RewardConfig``
    or a dict of term scales), ``frame_skip`` (physics steps per control step; None: the 40 ms control step
    ``CONTROL_PERIOD`` over the hand's ``timestep``, 10 at the default 4 ms), ``max_hand_step``, ``max_yaw_step``, ``max_finger_step``,
    ``lift_height``, ``success_height``, ``workspace``, ``grasp_height_offset``, ``table_clearance`` (m, or
    None), ``hold_joints`` (keep the probe's finger angles in the observation; False is the ablation),
    ``render_mode`` ("rgb_array"), ``hand`` (a ``HandConfig`` or a dict of its fields), ``tactile_noise``
    (None: the sensors read the physics exactly; a ``TactileNoise`` or a dict of its fields ``force_sigma``,
    ``dead_fraction``, ``gain_sigma``, ``delay``: the sensing conditions above, at evaluation or in training).

    ## Version History
    - v0: first version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, object="paper", touch: bool = True, pose_noise=(0.01, 0.003, 0.003), yaw_noise: float = 0.1,
                 noise_scale: float = 1.0, estimate_jitter: float = 0.0, tactile_stride: int = 1,
                 probe_steps: int = 11, release_steps: int = 2, recenter_steps: int = 5, grasp_steps: int = 8,
                 lift_steps: int = 10, hand_phases=("recenter", "grasp"), finger_phases=("grasp", "lift"),
                 probe_gain: float = 0.06, reward=None, frame_skip: int | None = None, max_hand_step: float = 0.008,
                 max_yaw_step: float = 0.03, max_finger_step: float = 0.03, lift_height: float = 0.08,
                 success_height: float = 0.05, workspace: float = 0.03, grasp_height_offset: float = -0.006,
                 table_clearance: float | None = 0.005, hold_joints: bool = True, render_mode: str | None = None,
                 hand=None, tactile_noise=None):
        self.objects = object_names(object)
        for name, flag in (("touch", touch), ("hold_joints", hold_joints)):
            check_flag(name, flag)
        check_number("tactile_stride", tactile_stride, low=1, integer=True)
        check_number("probe_gain", probe_gain, low=0, low_open=True, high=1)
        if frame_skip is not None:
            check_number("frame_skip", frame_skip, low=1, integer=True)
        for name, value in (("max_hand_step", max_hand_step), ("max_yaw_step", max_yaw_step),
                            ("max_finger_step", max_finger_step), ("success_height", success_height)):
            check_number(name, value, low=0, low_open=True)
        for name, value in (("lift_height", lift_height), ("workspace", workspace)):
            check_number(name, value, low=0)
        check_number("grasp_height_offset", grasp_height_offset)
        if table_clearance is not None:
            check_number("table_clearance", table_clearance, low=0)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode={render_mode!r} is invalid: allowed: None or 'rgb_array'")
        self.touch, self.hold_joints, self.render_mode = bool(touch), bool(hold_joints), render_mode
        self.hand_config = HandConfig() if hand is None else HandConfig.from_dict(hand)
        check_episode_length({"probe_steps": probe_steps, "release_steps": release_steps,
                              "recenter_steps": recenter_steps, "grasp_steps": grasp_steps, "lift_steps": lift_steps})
        self.schedule = PhaseSchedule(probe_steps, release_steps, recenter_steps, grasp_steps, lift_steps,
                                      hand_phases, finger_phases)
        self.pose_noise = PoseNoise(pose_noise, yaw_noise, noise_scale, estimate_jitter)
        self.reward_config = RewardConfig() if reward is None else RewardConfig.from_dict(reward)
        self.tactile_noise = TactileNoise.from_dict(tactile_noise)
        self._sensing = None  # this episode's TactileNoiseEpisode, when tactile_noise is active
        self.tactile_features = TactileFeatures(stride=tactile_stride)
        self.tactile_features.size(self.hand_config.sensor.shape)  # raises if the stride does not fit the pad
        self.probe_gain, self.frame_skip = probe_gain, control_substeps(self.hand_config.timestep, frame_skip)
        n_fingers = len(self.hand_config.fingers)
        self._action_scale = np.array([max_hand_step] * 3 + [max_yaw_step] + [max_finger_step] * 2 * n_fingers)
        self.lift_height, self.success_height, self.workspace = lift_height, success_height, workspace
        self.grasp_height_offset, self.table_clearance = float(grasp_height_offset), table_clearance
        # one scene per object, built once: reset only picks one and writes its state
        self._scenes = {name: GraspPhysics(self.hand_config, SHAPES[name]) for name in self.objects}
        self.physics, self.object_name = self._scenes[self.objects[0]], self.objects[0]
        self._step = None  # no episode yet
        self.observation_spec = observation.ObservationSpec(self, self.touch)
        self.observation_space = spaces.Box(-np.inf, np.inf, (self.observation_spec.size,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(self._action_scale),), np.float32)
        self._renderer = None
        self._physics_failed = False  # the episode ended early on a physics error

    # ------------------------------------------------------------------------------ read-only accessors
    model = property(lambda self: self.physics.model, doc="the current object's compiled MjModel")
    data = property(lambda self: self.physics.data, doc="the current object's MjData")
    object_shape = property(lambda self: SHAPES[self.object_name], doc="the current object's ObjectShape")
    max_episode_steps = property(lambda self: self.schedule.total, doc="control steps in an episode")
    action_scale = property(lambda self: self._action_scale.copy(), doc="what an action of 1.0 moves")
    observation_slices = property(lambda self: dict(self.observation_spec.positions),
                                  doc="{slice name: its position in the observation}")
    elapsed_steps = property(lambda self: self._step or 0, doc="control steps taken in this episode")
    phase = property(lambda self: self.schedule.phase_at(self.elapsed_steps),
                     doc="the phase the next step belongs to")
    estimate = property(lambda self: self._estimate.copy(), doc="the object pose estimate (x, y, z, yaw)")
    planned_grasp = property(lambda self: self._planned.copy(), doc="the wrist pose planned from the estimate")
    hand_correction = property(lambda self: self._hand_correction.copy(),
                               doc="the policy's accumulated hand correction (x, y, z, yaw)")
    tactile_episode = property(lambda self: self._sensing,
                               doc="this episode's sensing conditions (a ``noise.TactileNoiseEpisode``: its "
                                   "``dead`` taxels and ``gain``), or None without tactile noise")

    def true_pose_error(self) -> np.ndarray:
        """Estimate minus truth (x, y, z in m, yaw in rad): what the policy would need to know."""
        return self._estimate_error.copy()

    def grasp_correction_to_truth(self) -> np.ndarray:
        """Hand correction (x, y, z, yaw) that would put the planned grasp on the object's pose now."""
        p, shape = self.physics, self.object_shape
        shift = p.object_position() - self._estimate[:3]
        shift[2] = shape.rest_height - self._estimate[2]
        period = shape.yaw_period
        dyaw = 0.0 if period is None else (p.object_yaw() - self._estimate[3] + period / 2) % period - period / 2
        return np.array([*shift, dyaw])

    def pad_forces(self) -> np.ndarray:
        """(fingers, rows, cols) images of the fingertip sensors (N)."""
        return self.physics.pad_forces()

    def fingertips_in_contact(self, forces=None) -> int:
        """The paper's T: fingertips whose pad force exceeds the reward's ``contact_threshold``."""
        forces = self.pad_forces() if forces is None else forces
        return fingertips_in_contact(forces, self.reward_config.contact_threshold)

    def object_height(self) -> float:
        """Height of the object's centre above its rest height (m)."""
        return self.physics.object_height()

    # -------------------------------------------------------------------------------------------- episode
    def reset(self, *, seed=None, options=None):
        if seed is not None and (not isinstance(seed, int) or seed < 0):
            raise ValueError(f"seed={shown(seed)} is invalid: allowed: None or a Python integer >= 0")
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options={shown(options)} is invalid: allowed: None or a dict with keys "
                             f"{list(RESET_OPTIONS)}")
        unknown = sorted(map(str, set(options or {}) - set(RESET_OPTIONS)))
        if unknown:
            raise ValueError(f"options={shown(options)} is invalid: unknown keys {unknown}; allowed: "
                             f"{list(RESET_OPTIONS)}")
        chosen = (options or {}).get("object")
        if chosen is not None and not (isinstance(chosen, str) and chosen in self._scenes):
            raise ValueError(f"options['object']={shown(chosen)} is invalid: allowed: {self.objects}")
        super().reset(seed=seed)
        rng, options = self.np_random, dict(options or {})
        # seeded from rng's state without drawing from it: the pose draws below are the same with or without it
        self._sensing = (self.tactile_noise.episode(rng, (len(self.hand_config.fingers),
                                                          *self.hand_config.sensor.shape))
                         if self.tactile_noise.active else None)
        self.object_name = options.get("object") or self.objects[rng.integers(len(self.objects))]
        self.physics, shape = self._scenes[self.object_name], self.object_shape
        period = shape.yaw_period
        true_xy = rng.uniform(-self.workspace, self.workspace, 2)
        true_yaw = 0.0 if period is None else rng.uniform(-period / 2, period / 2)
        error = self.pose_noise.sample(rng, shape.has_yaw)
        if "pose_error" in options:
            forced = check_vector("options['pose_error']", options["pose_error"], 4)
            error = np.array([*forced[:3], forced[3] if shape.has_yaw else 0.0])
        self._estimate_error = error
        self._estimate = np.array([*true_xy, shape.rest_height, true_yaw]) + error
        # the planned grasp: above the estimate, pads at its centre height, closing across its yaw
        origin = self.physics.hand_origin
        self._planned = np.array([self._estimate[0] - origin[0], self._estimate[1] - origin[1],
                                  self._estimate[2] + self.grasp_height_offset + self.physics.pad_drop - origin[2],
                                  self._estimate[3]])
        self.physics.reset(true_xy, true_yaw, self._planned)
        self._hand_correction, self._finger_correction = np.zeros(4), np.zeros(2 * len(self.hand_config.fingers))
        self._object_start, self._object_start_quat = self.physics.object_position(), self.physics.object_quat()
        self._step, self._warnings, self._physics_failed = 0, self.physics.warnings(), False
        self.observation_spec.reset()
        forces = self.pad_forces()
        return self.observation_spec.build(self, self._sense(forces)), self._info(forces)

    def _sense(self, forces: np.ndarray) -> np.ndarray:
        """The forces as the policy senses them this step: ``forces`` itself without tactile noise."""
        return forces if self._sensing is None else self._sensing.sense(forces)

    def _plan_at(self, step: int) -> np.ndarray:
        """The planned hand pose at ``step``: the start pose, raised during the lift phase."""
        plan = self._planned.copy()
        if self.schedule.phase_at(step) == "lift":
            progress = (step - self.schedule.start("lift") + 1) / self.schedule.lift
            plan[2] += self.lift_height * min(progress, 1.0)
        return plan

    def step(self, action):
        action = self._check_action(action)
        phase, p = self.schedule.phase_at(self._step), self.physics
        p.set_finger_gain(self.probe_gain if phase == "probe" else 1.0)
        # targets = the default motion + the policy's accumulated corrections (in the phases it may act)
        self._hand_correction += action[:4] * float(self.schedule.acts("hand", phase))
        plan = self._plan_at(self._step)
        if self.table_clearance is not None:
            # the arm's workspace limit: the skin's lowest point stays table_clearance above the table (its
            # depth below the hand's z target is measured now: it changes as the fingers curl, and it includes
            # the ~2 mm the hand sags below its target under gravity)
            floor = self.table_clearance + (p.wrist_z_target() - p.skin_bottom())
            self._hand_correction[2] = max(self._hand_correction[2], floor - plan[2])
        self._finger_correction = np.clip(
            self._finger_correction + action[4:] * float(self.schedule.acts("fingers", phase)),
            -FINGER_CORRECTION_LIMIT, FINGER_CORRECTION_LIMIT)
        default = CLOSED_FINGERS if phase in ("probe", "grasp", "lift") else EASED_FINGERS
        finger_target = p.finger_targets(default) + self._finger_correction
        p.set_targets(plan + self._hand_correction, finger_target)
        p.step(self.frame_skip)
        self._step += 1
        physics_error = p.warnings() > self._warnings or not p.is_finite()
        forces = self.pad_forces()
        sensed = self._sense(forces)  # what the observation reads; the reward and info read the truth
        if phase == "probe" and self._step == self.schedule.end("probe"):
            self.observation_spec.hold(self, sensed)  # the probe's last readings: needed after the release
        end = self._step >= self.schedule.total
        success = bool(end and not physics_error and p.object_height() >= self.success_height
                       and not p.object_vertical_speed() < -FALLING_SPEED)
        raw = raw_terms(StepState(p, forces, phase, finger_target, self._plan_at(self._step), self._planned,
                                  self._object_start, self._object_start_quat, success, self.reward_config))
        terms = self.reward_config.weigh(raw)
        if physics_error:
            terms = {k: 0.0 for k in terms}
            self._physics_failed = True
        info = self._info(forces, terms=terms, raw=raw, physics_error=physics_error, is_success=success)
        info["phase"] = phase  # the phase of the step just taken (reset reports the first one)
        return (self.observation_spec.build(self, sensed), float(sum(terms.values())),
                bool(physics_error or end), False, info)

    def _check_action(self, action) -> np.ndarray:
        if self._step is None:
            raise RuntimeError("step() before reset(): call env.reset(seed=...) first")
        if self._step >= self.schedule.total:
            raise RuntimeError(f"step() after the episode ended ({self.schedule.total} steps): call env.reset()")
        if self._physics_failed and (self.physics.warnings() > self._warnings or not self.physics.is_finite()):
            raise RuntimeError(f"step() after the episode ended (a physics error at step {self._step}): call "
                               "env.reset()")
        try:
            action = np.asarray(action, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"action={action!r} is invalid: allowed: {self.action_space.shape} numbers") from None
        if action.shape != self.action_space.shape:
            raise ValueError(f"action has shape {action.shape}: allowed: {self.action_space.shape} "
                             f"(4 hand + 2 per finger), each in [-1, 1]")
        if not np.isfinite(action).all():
            raise ValueError(f"action={action.tolist()} is invalid: allowed: finite numbers in [-1, 1]")
        return np.minimum(np.maximum(action, -1.0), 1.0) * self._action_scale   # np.clip's values, cheaper

    def _info(self, forces, terms=None, raw=None, physics_error=False, is_success=False) -> dict:
        return {"object": self.object_name, "phase": self.phase, "reward_terms": terms or {},
                "raw_terms": raw or {}, "is_success": is_success, "physics_error": bool(physics_error),
                "object_height": self.object_height(), "fingertips_in_contact": self.fingertips_in_contact(forces),
                "pose_error": self._estimate_error.copy()}

    # ---------------------------------------------------------------------------------------- snapshots
    def get_state(self) -> dict:
        """Everything the rest of the episode depends on, as JSON-ready lists (a run's checkpoint keeps one per
        training env, so a resumed run continues mid-episode exactly as an uninterrupted one)."""
        if self._step is None:
            return {"started": False, "rng": self.np_random.bit_generator.state}
        p = self.physics
        state = {"started": True, "rng": self.np_random.bit_generator.state, "object": self.object_name,
                 "physics": p.get_state().tolist(), "step": self._step, "held": {k: v.tolist() for k, v in
                                                                                 self.observation_spec.held.items()},
                 **{k: getattr(self, "_" + k).tolist() for k in _SNAPSHOT}}
        if self._sensing is not None:
            state["tactile_noise"] = self._sensing.get_state()  # only then: without it, the state is as before
        return state

    def set_state(self, state: dict) -> None:
        """Continue from ``get_state()``'s dict (of an env built with the same arguments)."""
        if not isinstance(state, dict):
            raise TypeError(f"set_state: state={shown(state)} is invalid: allowed: a dict from env.get_state()")
        needed = ("started", "rng") + (("object", "physics", "step", "held", *_SNAPSHOT) if state.get("started")
                                       else ())
        missing = [k for k in needed if k not in state]
        if missing:
            raise ValueError(f"set_state: state={shown(state)} is invalid: missing keys {missing}; allowed: a dict "
                             "from env.get_state()")
        self.np_random.bit_generator.state = state["rng"]
        if not state["started"]:
            return
        if state["object"] not in self._scenes:
            raise ValueError(f"state['object']={state['object']!r} is invalid: allowed: {self.objects}")
        if self.tactile_noise.active != ("tactile_noise" in state):
            raise ValueError(f"state is invalid: it was saved {'with' if 'tactile_noise' in state else 'without'} "
                             f"tactile noise, and this env has tactile_noise={self.tactile_noise}; allowed: the "
                             "state of an env built with the same arguments")
        self.object_name, self.physics = state["object"], self._scenes[state["object"]]
        self.physics.set_state(np.asarray(state["physics"]))
        for k in _SNAPSHOT:
            setattr(self, "_" + k, np.asarray(state[k], dtype=float))
        self._step, self._warnings = int(state["step"]), self.physics.warnings()
        self.observation_spec.held = {k: np.asarray(v, dtype=float) for k, v in state["held"].items()}
        self._sensing = (TactileNoiseEpisode.from_state(self.tactile_noise, state["tactile_noise"])
                         if self.tactile_noise.active else None)

    # ------------------------------------------------------------------------------------------ rendering
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from tactile_tutorial.show.rendering import color_taxels, make_renderer

        for reader in self.physics.readers:
            if reader.taxels is not None:          # a design with taxel geoms to colour
                color_taxels(self.model, self.data, reader.taxels, full_scale=3.0)
        if self._renderer is None or self._renderer_model is not self.model:
            self.close()
            self._renderer, self._renderer_model = make_renderer(self.model, 360, 480), self.model
        self._renderer.update_scene(self.data, camera="front")
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


TactileGraspEnv.__doc__ = TactileGraspEnv.__doc__.replace(
    "{observation_table}", observation.table().replace("\n", "\n    "))
