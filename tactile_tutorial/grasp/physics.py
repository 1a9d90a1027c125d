"""The grasp scene's physics, with named getters (after dm_control's ``Physics``), apart from the task.

``GraspPhysics`` builds one compiled model per object (hand, table, object) and answers in the task's
words: the finger joint angles, the wrist pose, the pads' force images, the object's position, yaw, speed and
height, the lowest point of the fingertips' skin. The task (``grasp_env``) decides what to do with them; it
never indexes ``qpos`` itself.
"""
from __future__ import annotations

import mujoco
import numpy as np

from tactile_tutorial.checks import check_instance, check_number
from tactile_tutorial.grasp.hand import WRIST_JOINTS, HandConfig, hand_scene
from tactile_tutorial.grasp.objects import ObjectShape, add_object

OPEN_FINGERS = (-0.3, -0.1)
"""(proximal, distal) targets of an open finger (rad), at the start of an episode."""
CLOSED_FINGERS = (0.6, 0.2)
"""the default motion's targets while the fingers close: probe, grasp and lift."""
EASED_FINGERS = (-0.1, 0.0)
"""slightly open: release and recenter, the probe's contact let go so the hand can move."""


class GraspPhysics:
    """One object's scene: ``model``, ``data`` and the getters and setters the task uses."""

    def __init__(self, hand: HandConfig, shape: ObjectShape):
        check_instance("GraspPhysics: hand", hand, HandConfig, "a HandConfig")
        check_instance("GraspPhysics: shape", shape, ObjectShape, "an ObjectShape (objects.SHAPES[name])")
        spec = hand_scene(hand)
        add_object(spec, shape.name, conaffinity=3)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.hand, self.shape = hand, shape
        m = self.model
        joints = hand.finger_joints
        self._act_wrist = np.array([m.actuator(n).id for n in WRIST_JOINTS])
        self._act_finger = np.array([m.actuator(n).id for n in joints])
        self._qpos_wrist = np.array([m.joint(n).qposadr[0] for n in WRIST_JOINTS])
        self._qpos_finger = np.array([m.joint(n).qposadr[0] for n in joints])
        self._obj_qpos = m.joint("object_free").qposadr[0]
        self._obj_dof = m.joint("object_free").dofadr[0]
        self._obj_body = m.body("object").id
        self.readers = [hand.sensor.reader(m, name) for name in hand.pad_names]
        self._skin_geoms = np.concatenate([r.skin_geoms for r in self.readers])
        types = m.geom_type[self._skin_geoms]
        self._skin_boxes = types == mujoco.mjtGeom.mjGEOM_BOX
        self._skin_reach = np.where(types == mujoco.mjtGeom.mjGEOM_SPHERE, m.geom_size[self._skin_geoms, 0],
                                    hand.sensor.skin_radius)
        self._full_gain = m.actuator_gainprm[self._act_finger, 0].copy()
        self._gain_fraction = None   # the fraction set last (the env sets it every step; it changes twice an episode)
        self.hand_origin = m.body("hand").pos.copy()
        mujoco.mj_forward(m, self.data)
        # height of the pads' centre below the hand origin with the fingers at rest
        self.pad_drop = self.hand_origin[2] - self.data.body(hand.pad_names[0]).xpos[2]

    # ------------------------------------------------------------------------------------------ getters
    def finger_angles(self) -> np.ndarray:
        """Finger joint angles (rad), two per finger (proximal, distal) in finger order, a copy."""
        return self.data.qpos[self._qpos_finger].copy()

    def wrist_pose(self) -> np.ndarray:
        """The wrist stage's x, y, z (m) and yaw (rad), a copy."""
        return self.data.qpos[self._qpos_wrist].copy()

    def wrist_z_target(self) -> float:
        return float(self.data.ctrl[self._act_wrist[2]])

    def pad_forces(self) -> np.ndarray:
        """``(fingers, rows, cols)`` images of the fingertip sensors (N)."""
        return np.array([r.read(self.data) for r in self.readers])   # np.stack's result (one shape), cheaper

    def object_position(self) -> np.ndarray:
        return self.data.xpos[self._obj_body].copy()

    def object_quat(self) -> np.ndarray:
        return self.data.xquat[self._obj_body].copy()

    def object_yaw(self) -> float:
        quat = self.data.xquat[self._obj_body]
        return float(2 * np.arctan2(quat[3], quat[0]))

    def object_vertical_speed(self) -> float:
        return float(self.data.qvel[self._obj_dof + 2])

    def object_height(self) -> float:
        """Height of the object's centre above its rest height (m)."""
        return float(self.data.xpos[self._obj_body, 2] - self.shape.rest_height)

    def skin_bottom(self) -> float:
        """Height of the lowest point of the fingertips' sensing skin (m): a sphere's centre less its radius, a
        box's (a rigid plate's) centre less its half-extent along the vertical, any other geom's (a mesh taxel's)
        centre less the design's ``skin_radius``."""
        z, reach = self.data.geom_xpos[self._skin_geoms, 2], self._skin_reach
        if self._skin_boxes.any():
            boxes = self._skin_geoms[self._skin_boxes]
            vertical = np.abs(self.data.geom_xmat[boxes].reshape(-1, 3, 3)[:, 2, :])   # each box axis's z part
            reach = reach.copy()
            reach[self._skin_boxes] = (vertical * self.model.geom_size[boxes]).sum(axis=1)
        return float((z - reach).min())

    def warnings(self) -> int:
        """How many MuJoCo warnings have been raised so far (a rise means the physics became unstable)."""
        return int(self.data.warning.number.sum())

    def is_finite(self) -> bool:
        return bool(np.isfinite(self.data.qpos).all())

    # ------------------------------------------------------------------------------------------ setters
    def reset(self, object_xy, object_yaw: float, wrist_pose) -> None:
        """The object at rest at ``object_xy`` and ``object_yaw``, the hand at ``wrist_pose``, fingers open."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.set_finger_gain(1.0)
        d.qpos[self._obj_qpos:self._obj_qpos + 3] = [*object_xy, self.shape.rest_height]
        d.qpos[self._obj_qpos + 3:self._obj_qpos + 7] = [np.cos(object_yaw / 2), 0, 0, np.sin(object_yaw / 2)]
        open_fingers = self.finger_targets(OPEN_FINGERS)
        d.qpos[self._qpos_wrist] = wrist_pose
        d.qpos[self._qpos_finger] = open_fingers
        self.set_targets(wrist_pose, open_fingers)
        mujoco.mj_forward(m, d)

    def finger_targets(self, per_finger) -> np.ndarray:
        """One (proximal, distal) pair of targets repeated for every finger."""
        targets = np.empty((len(self.hand.fingers), 2))
        targets[:] = per_finger                      # np.tile's result, without its per-call overhead
        return targets.reshape(-1)

    def set_finger_gain(self, fraction: float) -> None:
        """Finger actuators at ``fraction`` of their full position gain (the probe closes gently)."""
        if fraction == self._gain_fraction:
            return
        self._gain_fraction = fraction
        gain = self._full_gain * fraction
        self.model.actuator_gainprm[self._act_finger, 0] = gain
        self.model.actuator_biasprm[self._act_finger, 1] = -gain

    def set_targets(self, wrist_pose, finger_angles) -> None:
        self.data.ctrl[self._act_wrist] = wrist_pose
        self.data.ctrl[self._act_finger] = finger_angles

    _NO_SENSORS = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)

    def step(self, n: int) -> None:
        """``n`` substeps. The sensors are computed in the last one only: nothing reads them in between (the
        same readings, bit for bit; ``benchmarks/train_speed.py``)."""
        check_number("GraspPhysics.step: n", n, low=1, integer=True)
        if n > 1:
            flags = self.model.opt.disableflags
            self.model.opt.disableflags = flags | self._NO_SENSORS
            try:
                mujoco.mj_step(self.model, self.data, nstep=n - 1)
            finally:
                self.model.opt.disableflags = flags
        mujoco.mj_step(self.model, self.data)

    _STATE = mujoco.mjtState.mjSTATE_INTEGRATION

    def get_state(self) -> np.ndarray:
        """The full integration state (MuJoCo's ``mjSTATE_INTEGRATION``) and the geom positions: the step
        reads the skin's height from ``geom_xpos`` before it steps, which ``mj_step`` leaves one substep old."""
        state = np.empty(mujoco.mj_stateSize(self.model, self._STATE))
        mujoco.mj_getState(self.model, self.data, state, self._STATE)
        return np.concatenate([state, self.data.geom_xpos.ravel()])

    def set_state(self, state: np.ndarray) -> None:
        n = mujoco.mj_stateSize(self.model, self._STATE)
        if state.shape != (n + 3 * self.model.ngeom,):
            raise ValueError(f"physics state of shape {state.shape} is invalid: allowed: ({n + 3 * self.model.ngeom},) "
                             f"for this scene ({self.shape.name})")
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_setState(self.model, self.data, state[:n], self._STATE)
        mujoco.mj_forward(self.model, self.data)
        self.data.geom_xpos[:] = state[n:].reshape(-1, 3)
