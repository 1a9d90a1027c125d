"""The paper's grasping task as a Gymnasium environment: grasp an object whose pose estimate is wrong.

See ``TactileGraspEnv`` for the full specification (Gymnasium v5 style); ``tests/test_grasp_env.py`` checks
its tables against the actual spaces.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from tactile_tutorial.hand import FINGER_JOINTS, FINGERS, WRIST_JOINTS, HandConfig, hand_scene
from tactile_tutorial.objects import OBJECT_NAMES, SHAPES, add_object
from tactile_tutorial.tactile import TactileReader, check_stride, downsample, force_centroid

PAPER_OBJECTS = ("column", "capsule", "ellipsoid", "sphere")
PHASES = ("probe", "release", "recenter", "grasp", "lift")
TOUCH_ONLY = ("tactile", "tactile_held", "contact_held")
"""the observation slices only the touch arm has; everything else both arms observe."""
CONTACT_THRESHOLD = 0.05
"""a fingertip is "in contact" (the paper's T) when its pad's total normal force exceeds this (N)."""


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms; the paper's names, plus two named departures (see the env docstring)."""

    beta: float = 1.0
    """contact reward per fingertip in contact (the paper's beta)."""
    gamma: float = 20.0
    """hand displacement penalty per metre (the paper's gamma)."""
    fjoint: float = 1.0
    """finger joint deviation penalty per radian (the paper's unit weight on |G_diff[7:]|)."""
    position: float = 20.0
    """object position error penalty per metre (D_diff), capped at ``cap`` metres."""
    orientation: float = 1.0
    """object orientation error penalty per radian (O_diff), capped at ``cap * 10`` radians."""
    cap: float = 0.05
    """cap on the object errors (m): a rolled-away object costs a bounded amount, so not touching it is
    never cheaper than trying (the "don't touch" optimum of an unbounded penalty)."""
    lift: float = 2.0
    """departure from the paper: reward per step for the object's height above its rest (per 5 cm, capped)."""
    success: float = 15.0
    """departure from the paper: bonus at the last step when the object is lifted and held."""


class TactileGraspEnv(gym.Env):
    """Grasp and lift an object with a three-fingered tactile hand, from a wrong estimate of its pose.

    ## Description
    The hand (``tactile_tutorial.hand``: after the Robotiq 3-Finger Gripper, a 3x5 taxel pad on each
    fingertip) starts at the grasp pose *planned from a noisy estimate* of the object's pose, with its
    fingers open. Each episode follows a fixed schedule of phases; a default motion does the grasp, and the
    policy's actions are corrections on top of it:

    | phase | steps | default motion | what the policy can do (default) |
    |---|---|---|---|
    | probe | ``probe_steps`` | fingers close gently (``probe_gain`` of the full gain) | nothing |
    | release | ``release_steps`` | fingers open slightly again; the probe's readings are held | nothing |
    | recenter | ``recenter_steps`` | nothing | move the hand to where the object really is |
    | grasp | ``grasp_steps`` | fingers close at full gain | correct the hand and the fingers |
    | lift | ``lift_steps`` | the hand rises by ``lift_height`` | correct the fingers |

    ``hand_phases`` and ``finger_phases`` say where the policy's hand and finger actions take effect (all
    phases is one setting). Measured (PPO, touch arm, one seed, 100k steps, 30 validation episodes per paper
    object; ``docs/notes.md``): actions in every phase 0.60 mean success, since exploration noise in the
    probe and lift shoves the object; hand actions only in recenter and grasp and finger actions only in
    grasp and lift 0.88.

    Why this structure (measured, ``docs/notes.md``): proprioception already reveals the pose error along
    the closing axis (y), where the grasp self-centres; the error *across* the pads (x) shows in the joints
    only as a small difference between the two fingers on one side, and directly in the taxels, while the
    fingers touch the object. The gentle probe makes that contact without shoving the object; holding the
    probe's readings in the observation (the taxels' for the touch arm, the finger joints' for both) lets a
    memoryless policy act on them once the fingers have opened; the recenter window lets it act. The probe
    lasts long enough (11 steps) for the slower fingers to reach the object too: after 8 steps, 9 % of the
    column's probes had touched with one pad or none, and PPO failed exactly those grasps.
    ``probe_steps=0`` removes the probe (the ablation). With ``touch=False`` the observation drops every
    tactile entry and nothing else changes, so the two arms are comparable.

    ## Action Space
    ``Box(-1, 1, (10,), float32)``, scaled and added to the targets of the position actuators:

    | index | action | unit of 1.0 |
    |---|---|---|
    | 0-2 | hand x, y, z increment | ``max_hand_step`` m |
    | 3 | hand yaw increment | ``max_yaw_step`` rad |
    | 4-9 | finger joint increments: thumb, finger_b, finger_c (proximal, distal) | ``max_finger_step`` rad |

    Finger increments accumulate into a correction added to the default motion's targets. The hand's z target
    has a floor, the arm's workspace limit: the lowest taxel stays ``table_clearance`` above the table (at
    the target; a hand slammed down at full speed dips ~4 mm below that for a moment). Without it
    (``table_clearance=None``) PPO learned to press the pads into the table, which pinned the hand by
    friction and filled the touch readings with the table.

    ## Observation Space
    ``Box(-inf, inf, (n,), float32)``, concatenated in this order:

    | slice | observation | size |
    |---|---|---|
    | finger_joints | finger joint angles (rad) | 6 |
    | hand_pose | hand x, y, z (m) and yaw (rad), relative to the planned grasp pose | 4 |
    | object_estimate | estimated object x, y, z (m), cos and sin of 2 x yaw, world frame | 5 |
    | phase | one-hot phase and progress through it | 6 |
    | finger_joints_held | finger joint angles, held from the last probe step (zeros before) | 6 |
    | tactile (touch only) | downsampled readings of the three pads, now | 3 x k |
    | tactile_held (touch only) | the same readings, held from the last probe step | 3 x k |
    | contact_held (touch only) | per pad: force centroid (x, y in pitches) and total force, held | 9 |

    k is the number of taxels per pad after ``tactile_stride`` (15 for the default 3x5 pad at stride 1, 6 at
    stride 2).
    Readings are ``log1p(F / 0.1 N)``. ``env.unwrapped.observation_slices`` names each slice.

    ## Rewards
    The paper's ``R_grasp = beta T - gamma |G_diff[:3]| - |G_diff[7:]| - D_diff - O_diff``, every term
    returned in ``info["reward_terms"]`` (already weighted, so they sum to the reward):

    - ``contact`` = beta T, T the number of fingertips whose pad force exceeds 0.05 N;
    - ``hand_displacement`` = -gamma |hand position - planned position| (the plan includes the lift);
    - ``finger_deviation`` = -fjoint |finger joints - default motion's targets|_1;
    - ``object_position`` = -position min(|object position error|, cap), the error against where the object
      should be (at rest until the lift, then carried up with the hand);
    - ``object_orientation`` = -orientation min(angle from its start orientation, 10 cap);
    - ``lift`` (departure) = lift min(height above rest / 5 cm, 1) during the lift phase;
    - ``success`` (departure) = success bonus on the last step when successful.

    The two departures are there because the paper's terms alone never pay for lifting, and a success
    that pays more than touching costs rules out the "don't touch" optimum (``docs/notes.md``).

    ## Starting State
    The object rests at a random position (uniform within +/- ``workspace`` m) and yaw (uniform; zero for
    round objects). The estimate = truth + a per-episode error drawn from N(0, ``pose_noise``) per axis (and
    N(0, ``yaw_noise``) in yaw for non-round objects), like a camera whose depth error lies along its
    viewing axis (the default puts most error along x, across the pads). ``estimate_jitter`` adds fresh
    noise to the *observed* estimate at every step. The hand starts at the grasp planned from the estimate:
    above the estimated position, pads ``grasp_height_offset`` below the estimated centre height (pads
    below a round object's equator squeeze it up into the hand; above it they squeeze it out downwards),
    yaw the estimated yaw.

    ## Episode End
    - Termination: after the last lift step (``max_episode_steps`` = the schedule's length). The phase is
      part of the observation, so the schedule's end is a terminal state of this MDP, not a time limit:
      reported as truncation, PPO would bootstrap a value from a state that looks like the one before it.
    - Termination early: only when the physics becomes unstable (a MuJoCo warning or a non-finite state),
      with ``info["physics_error"] = True``. An object knocked out of reach does *not* end the episode:
      that would also end its (negative) per-step penalties, and a policy could learn to shove to stop.
    - Truncation: never (an outer ``TimeLimit`` wrapper may add one).
    - ``info["is_success"]``: on the last step, the object is at least ``success_height`` above its rest
      and not falling (vertical speed above -0.2 m/s): it is held, by the fingertips or in a power grasp.

    ## Arguments
    ``object`` (a name, a list of names, or "paper"/"all"), ``touch``, ``pose_noise``, ``yaw_noise``,
    ``estimate_jitter``, ``tactile_stride``, the phase lengths, ``probe_gain``, ``reward`` (RewardWeights),
    ``frame_skip``, ``max_hand_step``, ``max_yaw_step``, ``max_finger_step``, ``success_height``,
    ``table_clearance`` (m, or None), ``hold_joints`` (keep the probe's finger joint angles in the
    observation, both arms; False is the ablation),
    ``hand_phases`` and ``finger_phases`` (the phases in which the hand and finger actions take effect),
    ``render_mode`` ("rgb_array"), ``hand`` (HandConfig).

    ## Version History
    - v0: first version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(
        self,
        object: str | list[str] | tuple[str, ...] = "paper",
        touch: bool = True,
        pose_noise: tuple[float, float, float] = (0.01, 0.003, 0.003),
        yaw_noise: float = 0.1,
        estimate_jitter: float = 0.0,
        tactile_stride: int = 1,
        probe_steps: int = 11,
        release_steps: int = 2,
        recenter_steps: int = 5,
        grasp_steps: int = 8,
        lift_steps: int = 10,
        probe_gain: float = 0.06,
        reward: RewardWeights = RewardWeights(),
        frame_skip: int = 20,
        max_hand_step: float = 0.008,
        max_yaw_step: float = 0.03,
        max_finger_step: float = 0.03,
        lift_height: float = 0.08,
        success_height: float = 0.05,
        workspace: float = 0.03,
        grasp_height_offset: float = -0.006,
        table_clearance: float | None = 0.005,
        hold_joints: bool = True,
        hand_phases: tuple[str, ...] = ("recenter", "grasp"),
        finger_phases: tuple[str, ...] = ("grasp", "lift"),
        render_mode: str | None = None,
        hand: HandConfig = HandConfig(),
    ):
        self.objects = self._object_list(object)
        if isinstance(reward, dict):  # from JSON (the CLI's --env-kwargs): {"gamma": 5.0, ...}
            allowed = [f.name for f in dataclasses.fields(RewardWeights)]
            unknown = sorted(set(reward) - set(allowed))
            if unknown:
                raise ValueError(f"reward={reward!r} is invalid: unknown weights {unknown}; allowed: {allowed}")
            reward = RewardWeights(**reward)
        if not isinstance(reward, RewardWeights):
            raise ValueError(f"reward={reward!r} is invalid: allowed: a RewardWeights or a dict of its fields")
        noise = np.asarray(pose_noise, dtype=float)
        if noise.shape != (3,) or not np.isfinite(noise).all() or (noise < 0).any():
            raise ValueError(f"pose_noise={pose_noise!r} is invalid: allowed: three standard deviations "
                             "(x, y, z) in m, each >= 0")
        for name, value in (("yaw_noise", yaw_noise), ("estimate_jitter", estimate_jitter),
                            ("workspace", workspace)):
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"{name}={value!r} is invalid: allowed: a number >= 0")
        steps = dict(probe_steps=probe_steps, release_steps=release_steps, recenter_steps=recenter_steps,
                     grasp_steps=grasp_steps, lift_steps=lift_steps)
        for name, value in steps.items():
            if not isinstance(value, (int, np.integer)) or value < 0:
                raise ValueError(f"{name}={value!r} is invalid: allowed: an integer >= 0")
        if grasp_steps < 1 or lift_steps < 1:
            raise ValueError(f"grasp_steps={grasp_steps}, lift_steps={lift_steps} are invalid: allowed: >= 1 "
                             "each (there is no grasp without them)")
        if not 0 < probe_gain <= 1:
            raise ValueError(f"probe_gain={probe_gain!r} is invalid: allowed: 0 < probe_gain <= 1")
        if frame_skip < 1:
            raise ValueError(f"frame_skip={frame_skip!r} is invalid: allowed: an integer >= 1")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode={render_mode!r} is invalid: allowed: None or 'rgb_array'")
        check_stride(hand.pad.shape, tactile_stride)
        for name, phases in (("hand_phases", hand_phases), ("finger_phases", finger_phases)):
            if isinstance(phases, str) or not set(phases) <= set(PHASES):
                raise ValueError(f"{name}={phases!r} is invalid: allowed: a tuple of phases from {list(PHASES)}")
        self.hand_phases, self.finger_phases = tuple(hand_phases), tuple(finger_phases)
        self._hand_mask = np.array([p in hand_phases for p in PHASES], dtype=float)
        self._finger_mask = np.array([p in finger_phases for p in PHASES], dtype=float)

        self.touch = bool(touch)
        self.pose_noise, self.yaw_noise, self.estimate_jitter = noise, float(yaw_noise), float(estimate_jitter)
        self.tactile_stride = int(tactile_stride)
        self.phase_lengths = [probe_steps, release_steps, recenter_steps, grasp_steps, lift_steps]
        self.phase_of_step = np.repeat(np.arange(len(PHASES)), self.phase_lengths)
        self.max_episode_steps = int(sum(self.phase_lengths))
        self.probe_gain, self.reward_weights, self.frame_skip = probe_gain, reward, int(frame_skip)
        self.action_scale = np.array([max_hand_step] * 3 + [max_yaw_step] + [max_finger_step] * 6)
        self.lift_height, self.success_height, self.workspace = lift_height, success_height, workspace
        self.grasp_height_offset = float(grasp_height_offset)
        if table_clearance is not None and (not np.isfinite(table_clearance) or table_clearance < 0):
            raise ValueError(f"table_clearance={table_clearance!r} is invalid: allowed: None or a number >= 0 (m)")
        self.table_clearance = table_clearance
        self.hold_joints = bool(hold_joints)
        self.render_mode, self.hand_config = render_mode, hand

        # one compiled model per object, built once: reset only picks one and writes its state
        self._models = {}
        for name in self.objects:
            spec = hand_scene(hand)
            add_object(spec, name, conaffinity=3)
            model = spec.compile()
            self._models[name] = (model, mujoco.MjData(model))
        self.model, self.data = self._models[self.objects[0]]
        self._index_model()

        k = len(downsample(np.zeros(hand.pad.shape), self.tactile_stride).ravel())
        sizes = dict(finger_joints=6, hand_pose=4, object_estimate=5, phase=len(PHASES) + 1)
        if self.hold_joints:
            sizes.update(finger_joints_held=6)
        if self.touch:
            sizes.update(zip(TOUCH_ONLY, (3 * k, 3 * k, 9)))
        self.observation_slices, start = {}, 0
        for name, size in sizes.items():
            self.observation_slices[name] = slice(start, start + size)
            start += size
        self.observation_space = spaces.Box(-np.inf, np.inf, (start,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (10,), np.float32)
        self._renderer = None

    # ----------------------------------------------------------------------------------------- set-up
    @staticmethod
    def _object_list(object):
        if isinstance(object, str):
            names = {"paper": list(PAPER_OBJECTS), "all": list(OBJECT_NAMES)}.get(object, [object])
        else:
            names = list(object)
        bad = [n for n in names if n not in SHAPES]
        if bad or not names:
            raise ValueError(f"object={object!r} is invalid: allowed: one of {list(OBJECT_NAMES)}, a list of "
                             "them, 'paper' (column, capsule, ellipsoid, sphere) or 'all'")
        return names

    def _index_model(self):
        m = self.model
        self._act_wrist = np.array([m.actuator(n).id for n in WRIST_JOINTS])
        self._act_finger = np.array([m.actuator(n).id for n in FINGER_JOINTS])
        self._qpos_wrist = np.array([m.joint(n).qposadr[0] for n in WRIST_JOINTS])
        self._qpos_finger = np.array([m.joint(n).qposadr[0] for n in FINGER_JOINTS])
        self._obj_qpos = m.joint("object_free").qposadr[0]
        self._obj_dof = m.joint("object_free").dofadr[0]
        self._obj_body = m.body("object").id
        self._readers = [TactileReader(m, f"{f}_pad") for f in FINGERS]
        self._taxel_geoms = np.array([g for g in range(m.ngeom)
                                      if m.body(m.geom_bodyid[g]).name.startswith(tuple(f"{f}_pad" for f in FINGERS))])
        self._full_gain = m.actuator_gainprm[self._act_finger, 0].copy()
        self._hand_origin = m.body("hand").pos.copy()
        self._pad_drop = None  # height of the pads' centre below the hand origin, measured at reset

    # ------------------------------------------------------------------------------------ physics getters
    def pad_forces(self) -> np.ndarray:
        """(3, rows, cols) normal forces of the thumb, finger_b and finger_c pads (N)."""
        return np.stack([r.read(self.data) for r in self._readers])

    def fingertips_in_contact(self, forces: np.ndarray | None = None) -> int:
        """The paper's T: how many fingertips press the object (pad force > CONTACT_THRESHOLD).

        ``forces`` (from ``pad_forces``) saves a second sensor read when the caller has them already.
        """
        forces = self.pad_forces() if forces is None else forces
        return int((forces.sum(axis=(1, 2)) > CONTACT_THRESHOLD).sum())

    def object_height(self) -> float:
        """Height of the object's centre above its rest height (m)."""
        return float(self.data.xpos[self._obj_body, 2] - SHAPES[self.object_name].rest_height)

    def true_pose_error(self) -> np.ndarray:
        """Estimate minus truth (x, y, z in m, yaw in rad): what the policy would need to know, for baselines."""
        return self._estimate_error.copy()

    def grasp_correction_to_truth(self) -> np.ndarray:
        """Hand correction (x, y, z, yaw) that would put the planned grasp on the object's pose now."""
        d = self.data
        quat = d.xquat[self._obj_body]
        yaw_now = 2 * np.arctan2(quat[3], quat[0])
        shift = d.xpos[self._obj_body] - self._estimate[:3]
        shift[2] = SHAPES[self.object_name].rest_height - self._estimate[2]
        dyaw = 0.0 if SHAPES[self.object_name].round else (yaw_now - self._estimate[3] + np.pi / 2) % np.pi - np.pi / 2
        return np.array([*shift, dyaw])

    # ------------------------------------------------------------------------------------------ episode
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        rng = self.np_random
        options = options or {}
        self.object_name = options.get("object") or self.objects[rng.integers(len(self.objects))]
        if self.object_name not in self._models:
            raise ValueError(f"options['object']={self.object_name!r} is invalid: allowed: {self.objects}")
        self.model, self.data = self._models[self.object_name]
        m, d = self.model, self.data
        shape = SHAPES[self.object_name]
        mujoco.mj_resetData(m, d)
        m.actuator_gainprm[self._act_finger, 0] = self._full_gain
        m.actuator_biasprm[self._act_finger, 1] = -self._full_gain

        true_xy = rng.uniform(-self.workspace, self.workspace, 2)
        true_yaw = 0.0 if shape.round else rng.uniform(-np.pi / 2, np.pi / 2)
        error = rng.normal(0.0, self.pose_noise)
        yaw_error = 0.0 if shape.round else rng.normal(0.0, self.yaw_noise)
        if "pose_error" in options:
            error = np.asarray(options["pose_error"], dtype=float)[:3]
            yaw_error = 0.0 if shape.round else float(np.asarray(options["pose_error"])[3])
        self._estimate_error = np.array([*error, yaw_error])
        d.qpos[self._obj_qpos:self._obj_qpos + 3] = [*true_xy, shape.rest_height]
        d.qpos[self._obj_qpos + 3:self._obj_qpos + 7] = [np.cos(true_yaw / 2), 0, 0, np.sin(true_yaw / 2)]
        self._estimate = np.array([*true_xy, shape.rest_height, true_yaw]) + self._estimate_error

        # the planned grasp: above the estimate, pads at its centre height, closing across its yaw
        if self._pad_drop is None:
            mujoco.mj_forward(m, d)
            self._pad_drop = self._hand_origin[2] - d.body("thumb_pad").xpos[2]
        self._planned = np.array([
            self._estimate[0] - self._hand_origin[0],
            self._estimate[1] - self._hand_origin[1],
            self._estimate[2] + self.grasp_height_offset + self._pad_drop - self._hand_origin[2],
            self._estimate[3],
        ])
        d.qpos[self._qpos_wrist] = self._planned
        d.qpos[self._qpos_finger] = self._open_targets()
        self._hand_correction = np.zeros(4)
        self._finger_correction = np.zeros(6)
        d.ctrl[self._act_wrist] = self._planned
        d.ctrl[self._act_finger] = self._open_targets()
        mujoco.mj_forward(m, d)
        self._object_start = d.xpos[self._obj_body].copy()
        self._object_start_quat = d.xquat[self._obj_body].copy()
        self._step = 0
        self._warnings = int(d.warning.number.sum())
        k = self.observation_slices.get("tactile", slice(0, 0))
        self._held_tactile = np.zeros(k.stop - k.start)
        self._held_contact = np.zeros(9)
        self._held_joints = np.zeros(6)
        return self._observation(), self._info()

    def _open_targets(self):
        return np.tile([-0.3, -0.1], 3)

    def _default_finger_targets(self, phase: str) -> np.ndarray:
        if phase in ("probe", "grasp", "lift"):
            return np.tile([0.6, 0.2], 3)
        return np.tile([-0.1, 0.0], 3)  # release and recenter: slightly open

    def _planned_now(self) -> np.ndarray:
        """The planned hand pose at this step: the start pose, raised during the lift phase."""
        plan = self._planned.copy()
        phase = PHASES[self.phase_of_step[min(self._step, self.max_episode_steps - 1)]]
        if phase == "lift":
            lift_start = sum(self.phase_lengths[:4])
            progress = (self._step - lift_start + 1) / self.phase_lengths[4]
            plan[2] += self.lift_height * min(progress, 1.0)
        return plan

    def step(self, action):
        action = np.clip(np.asarray(action, dtype=float), -1.0, 1.0) * self.action_scale
        m, d = self.model, self.data
        phase_id = self.phase_of_step[self._step]
        phase = PHASES[phase_id]
        gain = self._full_gain * (self.probe_gain if phase == "probe" else 1.0)
        m.actuator_gainprm[self._act_finger, 0] = gain
        m.actuator_biasprm[self._act_finger, 1] = -gain

        # targets = the default motion + the policy's accumulated corrections (in the phases it may act)
        self._hand_correction += action[:4] * self._hand_mask[phase_id]
        plan = self._planned_now()
        if self.table_clearance is not None:
            # the arm's workspace limit: the pads' lowest taxels stay table_clearance above the table. A
            # policy without it learned to press the pads into the table (14 N each), which pinned the hand
            # by friction and read the table as touch (docs/notes.md)
            # (the lowest taxel's depth below the hand's z target is measured now: it changes as the fingers
            # curl, and it includes the ~2 mm the hand sags below its target under gravity)
            depth = d.ctrl[self._act_wrist[2]] - (d.geom_xpos[self._taxel_geoms, 2].min() - self.hand_config.pad.size)
            floor = self.table_clearance + depth
            self._hand_correction[2] = max(self._hand_correction[2], floor - plan[2])
        self._finger_correction = np.clip(self._finger_correction + action[4:] * self._finger_mask[phase_id],
                                          -0.5, 0.5)
        finger_target = self._default_finger_targets(phase) + self._finger_correction
        d.ctrl[self._act_wrist] = plan + self._hand_correction
        d.ctrl[self._act_finger] = finger_target

        mujoco.mj_step(m, d, nstep=self.frame_skip)
        self._step += 1
        physics_error = bool(d.warning.number.sum() > self._warnings or not np.isfinite(d.qpos).all())
        forces = self.pad_forces()
        if phase == "probe" and self._step == self.phase_lengths[0]:
            self._hold(forces)

        terms = self._reward_terms(forces, finger_target, phase)
        end = self._step >= self.max_episode_steps
        # held: still up at the last step and not falling (an object cannot stay 5 cm up unless held)
        falling = d.qvel[self._obj_dof + 2] < -0.2
        success = bool(end and not physics_error and self.object_height() >= self.success_height
                       and not falling)
        if success:
            terms["success"] = self.reward_weights.success
        # The end of the schedule is a true terminal state, not a time limit: the phase is part of the
        # observation, so nothing follows it. Reporting it as truncation made SB3 bootstrap gamma * V(s_T)
        # from a state that looks like the one before, and the value net fitted a task 100x longer.
        # Otherwise only a physics failure ends an episode early: ending it when the object is knocked
        # away would also end the (negative) per-step penalties, and a policy could learn to shove.
        terminated = bool(physics_error or end)
        if physics_error:
            terms = {k: 0.0 for k in terms}
        obs = self._observation(forces)
        info = self._info(terms=terms, physics_error=physics_error, is_success=success, forces=forces)
        info["phase"] = phase  # the phase of the step just taken (reset reports the first one)
        return obs, float(sum(terms.values())), terminated, False, info

    def _hold(self, forces):
        """Keep the probe's last readings: the policy needs them after the fingers let go.

        Both arms keep the finger joint angles (proprioception: where each finger stalled on the object);
        the touch arm also keeps the pads' readings. Each arm thus gets the same memory of its own senses.
        """
        self._held_joints = self.data.qpos[self._qpos_finger].copy()
        self._held_tactile = self._tactile_features(forces)
        contact = []
        for image in forces:
            centre, total = force_centroid(image, pitch=1.0)
            contact.extend([*(np.nan_to_num(centre)), np.log1p(total / 0.1)])
        self._held_contact = np.asarray(contact)

    def _tactile_features(self, forces):
        return np.log1p(downsample(forces, self.tactile_stride).reshape(-1) / 0.1)

    def _reward_terms(self, forces, finger_target, phase) -> dict[str, float]:
        w, d = self.reward_weights, self.data
        plan = self._planned_now()
        hand = d.qpos[self._qpos_wrist]
        target = self._object_start.copy()
        if phase == "lift":
            target[2] += plan[2] - self._planned[2]
        obj_err = min(float(np.linalg.norm(d.xpos[self._obj_body] - target)), w.cap)
        dot = abs(float(np.dot(d.xquat[self._obj_body], self._object_start_quat)))
        angle = min(2 * np.arccos(min(dot, 1.0)), 10 * w.cap)
        lift = w.lift * min(max(self.object_height(), 0.0) / 0.05, 1.0) if phase == "lift" else 0.0
        return {
            "contact": w.beta * self.fingertips_in_contact(forces),
            "hand_displacement": -w.gamma * float(np.linalg.norm(hand[:3] - plan[:3])),
            "finger_deviation": -w.fjoint * float(np.abs(d.qpos[self._qpos_finger] - finger_target).sum()),
            "object_position": -w.position * obj_err,
            "object_orientation": -w.orientation * angle,
            "lift": lift,
            "success": 0.0,
        }

    def _observation(self, forces=None) -> np.ndarray:
        d = self.data
        step = min(self._step, self.max_episode_steps - 1)
        phase_id = self.phase_of_step[step]
        phase = np.zeros(len(PHASES) + 1)
        phase[phase_id] = 1.0
        start = sum(self.phase_lengths[:phase_id])
        phase[-1] = (step - start) / max(self.phase_lengths[phase_id], 1)
        estimate = self._estimate.copy()
        if self.estimate_jitter:
            estimate[:3] += self.np_random.normal(0.0, self.estimate_jitter, 3)
        parts = [
            d.qpos[self._qpos_finger],
            d.qpos[self._qpos_wrist] - self._planned,
            estimate[:3], [np.cos(2 * estimate[3]), np.sin(2 * estimate[3])],
            phase,
        ]
        if self.hold_joints:
            parts.append(self._held_joints)
        if self.touch:
            forces = self.pad_forces() if forces is None else forces
            parts += [self._tactile_features(forces), self._held_tactile, self._held_contact]
        return np.concatenate(parts).astype(np.float32)

    def _info(self, terms=None, physics_error=False, is_success=False, forces=None) -> dict:
        forces = self.pad_forces() if forces is None else forces
        return {
            "object": self.object_name,
            "phase": PHASES[self.phase_of_step[min(self._step, self.max_episode_steps - 1)]],
            "reward_terms": terms or {},
            "is_success": is_success,
            "physics_error": physics_error,
            "object_height": self.object_height(),
            "fingertips_in_contact": self.fingertips_in_contact(forces),
            "pose_error": self._estimate_error.copy(),
        }

    # ---------------------------------------------------------------------------------------- rendering
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from tactile_tutorial.rendering import color_taxels

        m = self.model
        for reader in self._readers:
            color_taxels(m, self.data, reader, full_scale=3.0)
        if self._renderer is None or self._renderer_model is not m:
            self.close()
            self._renderer = mujoco.Renderer(m, 360, 480)
            self._renderer_model = m
        self._renderer.update_scene(self.data, camera="front")
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
