import mujoco
import numpy as np
import pytest

import tactile_tutorial as tt
from helpers import pressed_pad, step_checked

BAD = [
    ("rows", 0, "rows=0"),
    ("cols", 2.5, "cols=2.5"),
    ("geom", "cone", "'cone'"),
    ("mount", "glued", "'glued'"),
    ("stiffness", -1.0, "stiffness=-1.0"),
    ("damping", float("nan"), "damping=nan"),
    ("mass", 0.0, "mass=0.0"),
    ("alpha", -2.0, "alpha=-2.0"),
    ("range", (0.001, 0.002), "range=(0.001, 0.002)"),
    ("range", (-0.002, -0.001), "range=(-0.002, -0.001)"),
    ("pitch", 0.002, "pitch=0.002"),
    ("contype", -1, "contype=-1"),
    ("friction", (1.0, -0.1, 0.0), "friction="),
    ("solref", (0.004, -1.0), "solref="),
    ("solimp", (0.9, 1.2, 0.001, 0.5, 2), "solimp="),
]


@pytest.mark.parametrize("field, value, shown", BAD, ids=[f"{f}={v}" for f, v, _ in BAD])
def test_invalid_parameter_names_field_value_and_what_is_allowed(field, value, shown):
    with pytest.raises(ValueError) as err:
        tt.TaxelPadConfig(**{field: value})
    message = str(err.value)
    assert shown in message and "allowed" in message


VARIANTS = {
    "default 3x3 sphere": tt.TaxelPadConfig(),
    "5x7 box": tt.TaxelPadConfig(rows=5, cols=7, geom="box"),
    "rigid 4x4": tt.TaxelPadConfig(rows=4, cols=4, mount="rigid"),
    "heavy alpha": tt.TaxelPadConfig(alpha=5.0),
    "single taxel": tt.TaxelPadConfig(rows=1, cols=1),
}


@pytest.mark.parametrize("config", VARIANTS.values(), ids=VARIANTS.keys())
def test_every_pad_steps_1000_times_without_warnings_alone_and_pressed(config):
    model = tt.pad_spec(config).compile()
    step_checked(model, mujoco.MjData(model), 1000)
    model, data = pressed_pad(config)
    step_checked(model, data, 1000)


def test_model_options_that_taxels_need():
    model = tt.pad_spec().compile()
    assert model.opt.jacobian == mujoco.mjtJacobian.mjJAC_SPARSE
    lo, hi = tt.TaxelPadConfig().range
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "pad_taxel_0_0_slide")
    # radian angles: a slide range is metres either way, so check a hinge would not be converted
    assert np.allclose(model.jnt_range[jid], (lo, hi))
    assert tt.pad_spec().compiler.degree is False


def test_slide_pad_reads_the_weight_resting_on_it_and_spreads_it():
    model, data = pressed_pad(mass=0.2)
    step_checked(model, data, 1500)
    image = tt.TactileReader(model).read(data)
    assert image.sum() == pytest.approx(0.2 * 9.81, rel=0.01)
    assert (image > 0.05 * image.max()).all(), "a flat press should light every taxel of the pad"


def test_alpha_scales_taxel_mass_and_inertia():
    base = tt.pad_spec(tt.TaxelPadConfig(alpha=1.0)).compile()
    heavy = tt.pad_spec(tt.TaxelPadConfig(alpha=3.0)).compile()
    bid = mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_BODY, "pad_taxel_1_1")
    assert heavy.body_mass[bid] == pytest.approx(3 * base.body_mass[bid])
    assert np.allclose(heavy.body_inertia[bid], 3 * base.body_inertia[bid])


def test_pad_attaches_to_a_moving_fingertip_with_a_rotated_normal():
    spec = tt.configure_for_taxels(mujoco.MjSpec())
    finger = spec.worldbody.add_body(name="finger", pos=[0, 0, 0.1])
    finger.add_joint(name="finger_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
    finger.add_geom(name="finger", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.01, 0.01, 0.01], mass=0.05)
    # normal along +x: rotate the pad's z onto x (90 degrees about y)
    tt.add_taxel_pad(spec, finger, tt.TaxelPadConfig(), name="tip", pos=[0.01, 0, 0],
                     quat=[np.cos(np.pi / 4), 0, np.sin(np.pi / 4), 0])
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "tip")
    normal = data.xmat[bid].reshape(3, 3)[:, 2]
    assert np.allclose(normal, [1, 0, 0], atol=1e-9)
    assert tt.TactileReader(model, "tip").shape == (3, 3)


def test_bad_quat_is_rejected():
    spec = tt.configure_for_taxels(mujoco.MjSpec())
    with pytest.raises(ValueError, match="quat"):
        tt.add_taxel_pad(spec, spec.worldbody, quat=[0, 0, 0, 0])


def test_a_2_newton_press_sinks_less_than_a_millimetre_into_the_taxels():
    config = tt.TaxelPadConfig()
    model, data = pressed_pad(config, mass=2.0 / 9.81, half=0.01)
    step_checked(model, data, 2000)
    bottom = data.body("presser").xpos[2] - 0.005
    tops = [data.body(f"pad_taxel_{i}_{j}").xpos[2] + config.size for i, j in np.ndindex(config.shape)]
    assert 0 < np.mean(tops) - bottom < 1e-3


def test_taxel_spring_is_stable_at_the_default_step():
    config = tt.TaxelPadConfig()
    omega = np.sqrt(config.stiffness / (config.alpha * config.mass + config.armature))
    assert omega * 0.002 < 1.0


def test_taxel_body_is_centred_and_round_trips_through_xml():
    spec = tt.pad_spec()
    model = spec.compile()
    bid = model.body("pad_taxel_1_1").id
    assert np.allclose(model.body_ipos[bid], 0)
    again = mujoco.MjModel.from_xml_string(spec.to_xml())
    assert again.nbody == model.nbody and np.isclose(again.body_mass[bid], model.body_mass[bid])
