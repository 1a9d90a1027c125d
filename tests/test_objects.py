import mujoco
import numpy as np
import pytest

import tactile_tutorial as tt
from tactile_tutorial.grasp.objects import MASS, OBJECT_NAMES, add_object, get_shape
from helpers import step_checked


def table_with(name, yaw=0.0):
    spec = tt.configure_for_taxels(mujoco.MjSpec())
    spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.3, 0.3, 0.01],
                            friction=[1, 0.005, 0.005])
    add_object(spec, name, yaw=yaw)
    model = spec.compile()
    return model, mujoco.MjData(model)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_objects_match_in_mass_and_volume_as_mujoco_computes_them(name):
    model, _ = table_with(name)
    bid = model.body("object").id
    assert model.body_mass[bid] == pytest.approx(MASS, abs=0.01)
    # MuJoCo's own volume: mass computed from geometry at density 1
    probe = mujoco.MjSpec()
    body = probe.worldbody.add_body()
    body.add_freejoint()
    shape = get_shape(name)
    body.add_geom(type=getattr(mujoco.mjtGeom, f"mjGEOM_{shape.geom.upper()}"),
                  size=list(shape.size) + [0] * (3 - len(shape.size)), density=1.0)
    volume_cm3 = probe.compile().body_mass[1] * 1e6
    reference = 4 / 3 * np.pi * 2.5**3
    assert volume_cm3 == pytest.approx(reference, abs=5.0)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_objects_rest_stably_on_the_table(name):
    model, data = table_with(name, yaw=0.3)
    mujoco.mj_forward(model, data)
    start = data.body("object").xpos.copy()
    start_quat = data.body("object").xquat.copy()
    data.qvel[:] = 0
    step_checked(model, data, 1500)
    assert np.linalg.norm(data.body("object").xpos - start) < 2e-3
    assert abs(abs(np.dot(data.body("object").xquat, start_quat)) - 1) < 1e-3


def test_unknown_object_lists_the_allowed_ones():
    with pytest.raises(ValueError, match="object='cone'.*column"):
        get_shape("cone")
