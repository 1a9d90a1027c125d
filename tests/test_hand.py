import mujoco
import numpy as np
import pytest

import tactile_tutorial as tt
from tactile_tutorial.grasp.hand import FINGER_JOINTS, FINGERS, HandConfig, hand_scene
from tactile_tutorial.grasp.objects import OBJECT_NAMES, add_object, get_shape
from helpers import step_checked


def scene(name):
    spec = hand_scene()
    add_object(spec, name, conaffinity=3)
    model = spec.compile()
    return model, mujoco.MjData(model)


def test_hand_has_three_tactile_fingertips_facing_the_object():
    model, data = scene("cuboid")
    mujoco.mj_forward(model, data)
    assert model.nu == len(FINGER_JOINTS) + 4
    for finger in FINGERS:
        assert tt.TactileReader(model, f"{finger}_pad").shape == HandConfig().sensor.shape
        normal = data.body(f"{finger}_pad").xmat.reshape(3, 3)[:, 2]
        to_axis = -np.sign(data.body(f"{finger}_pad").xpos[1])
        assert np.allclose(normal, [0, to_axis, 0], atol=1e-9), finger
    step_checked(model, data, 1000)


def test_bad_gain_is_rejected():
    with pytest.raises(ValueError, match="finger_kp=-1"):
        HandConfig(finger_kp=-1)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_closing_at_the_true_pose_lifts_every_object_with_the_taxels(name):
    """The hand can do the task: lowered to the object's centre height, closed and raised, it lifts it."""
    model, data = scene(name)
    act = {model.actuator(i).name: i for i in range(model.nu)}
    readers = [tt.TactileReader(model, f"{f}_pad") for f in FINGERS]
    mujoco.mj_forward(model, data)
    pad_height = data.body("thumb_pad").xpos[2]
    plan = [(0.6, -(pad_height - get_shape(name).rest_height), -0.3),
            (0.8, -(pad_height - get_shape(name).rest_height), 0.5),
            (1.0, 0.0, 0.5)]
    for duration, hand_z, close in plan:
        data.ctrl[act["hand_z"]] = hand_z
        for joint in FINGER_JOINTS:
            data.ctrl[act[joint]] = close if joint.endswith("proximal") else 0.3 * close
        step_checked(model, data, int(duration / model.opt.timestep))
    assert data.body("object").xpos[2] - get_shape(name).rest_height > 0.025
    assert all(r.read(data).sum() > 0.5 for r in readers), "every fingertip holds the object through its pad"
