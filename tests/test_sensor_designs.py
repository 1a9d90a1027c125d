"""Sensor designs side by side (issue 13): the paper's mesh taxels, curved fingertips, a force readout, touch sites,
MuJoCo's touch_grid plugin and native tactile sensor, each on the standard rig (``fidelity``) and in the hand."""
import os

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")

import tactile_tutorial  # noqa: E402, F401  (first: it sets MUJOCO_GL before mujoco is imported)
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from tactile_tutorial.touch import fidelity  # noqa: E402
from tactile_tutorial.grasp.baselines import oracle_policy  # noqa: E402
from tactile_tutorial.touch.constraints import constraint_dynamics  # noqa: E402
from tactile_tutorial.grasp.env import TactileGraspEnv  # noqa: E402
from tactile_tutorial.grasp.objects import OBJECT_NAMES  # noqa: E402
from tactile_tutorial.touch.pads import TaxelPadConfig, pad_spec, taxel_cap_vertices, taxel_frames, taxel_name  # noqa: E402
from tactile_tutorial.grasp.rollout import rollout  # noqa: E402
from tactile_tutorial.touch.sensors import DESIGN_VARIANTS, SENSORS, MeshTaxelPad, TaxelPad, sensor_from_dict  # noqa: E402
from tactile_tutorial import seeds  # noqa: E402

PAD5 = {"rows": 5, "cols": 5, "pitch": 0.004}


def test_every_variant_is_a_registered_design_and_builds_a_hand_whose_oracle_grasps():
    for label, sensor in DESIGN_VARIANTS.items():
        assert sensor["design"] in SENSORS, label
        env = TactileGraspEnv(object="all", hand={"sensor": dict(sensor)})
        for name in OBJECT_NAMES:
            out = rollout(env, oracle_policy, seeds.EXPERIMENTS, {"object": name})
            assert out["info"]["is_success"], (label, name)
        assert env.observation_space.contains(out["observation"].astype(np.float32))


def test_mesh_taxel_meets_the_issue_numbers_on_a_centred_2_newton_press():
    """Within 10 % of the load and the centroid within 1 mm: the force readout meets both; the paper's touch
    readout reads the contact normals' magnitudes, which tilt away from the load on a round indenter."""
    force = fidelity.press(MeshTaxelPad(TaxelPadConfig(geom="mesh", readout="force", **PAD5)), 2.0)
    assert abs(force.total / 2.0 - 1) < 0.01
    assert np.linalg.norm(force.centroid - force.contact) < 0.001
    touch = fidelity.press(MeshTaxelPad(TaxelPadConfig(geom="mesh", **PAD5)), 2.0)
    assert np.linalg.norm(touch.centroid - touch.contact) < 0.001
    assert touch.total > 2.0 and force.lit == touch.lit >= 5     # more than the load: tilted normals add up


def test_the_touch_readout_overreads_because_contact_normals_tilt_and_the_force_readout_does_not():
    for geom in ("sphere", "mesh"):
        small = fidelity.press(TaxelPad(TaxelPadConfig(geom=geom, **PAD5)), 0.5)
        large = fidelity.press(TaxelPad(TaxelPadConfig(geom=geom, **PAD5)), 5.0)
        assert large.total / 5.0 > small.total / 0.5 > 0.99      # the more taxels lit, the more tilt
        for load in (0.5, 5.0):
            p = fidelity.press(TaxelPad(TaxelPadConfig(geom=geom, readout="force", **PAD5)), load)
            assert p.total == pytest.approx(load, rel=1e-3)


def test_the_constraint_equation_holds_on_a_mesh_taxel():
    """Notebook 01's equation, on one frictionless contact between a plane and a mesh-cap taxel."""
    config = TaxelPadConfig(rows=1, cols=1, geom="mesh", contype=1, conaffinity=1)
    spec = pad_spec(config)
    taxel = taxel_name("pad", 0, 0)
    spec.geom(f"{taxel}_geom").condim = 1
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], condim=1,
                            pos=[0, 0, 2 * config.size + 0.01 - 0.0003],
                            solref=list(config.solref), solimp=list(config.solimp))
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert model.geom(f"{taxel}_geom").type[0] == mujoco.mjtGeom.mjGEOM_MESH
    cd = constraint_dynamics(model, data)
    assert data.ncon == 1 and data.nefc == 1
    assert cd.relative_residual().max() < 1e-9
    assert np.allclose(cd.aref, -cd.b * cd.v - cd.k * cd.r)


def test_the_mesh_cap_fills_the_sphere_taxels_column():
    v = taxel_cap_vertices(0.0015)
    assert v[:, 2].max() == pytest.approx(0.0015) and v[:, 2].min() == pytest.approx(-0.0015)
    assert np.abs(v[:, :2]).max() == pytest.approx(0.0015)


@pytest.mark.parametrize("surface", ["cylinder", "sphere"])
def test_on_a_curved_fingertip_each_taxel_slides_along_the_surface_normal(surface):
    config = TaxelPadConfig(geom="mesh", surface=surface, **PAD5)
    model = pad_spec(config).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    bases, normals = taxel_frames(config)
    for i, j in np.ndindex(config.shape):
        body = data.body(taxel_name("pad", i, j))
        assert np.allclose(body.xmat.reshape(3, 3)[:, 2], normals[i, j])       # the slide axis is the normal
        assert np.allclose(body.xpos, bases[i, j] + config.size * normals[i, j])
    assert np.allclose(np.linalg.norm(bases[..., [0, 2]] + [0, config.surface_radius], axis=-1)
                       if surface == "cylinder" else
                       np.linalg.norm(bases + [0, 0, config.surface_radius], axis=-1), config.surface_radius)
    edge = normals[2, 0] if surface == "cylinder" else normals[0, 0]
    assert edge[2] < 0.99                                                         # it is curved


def test_the_force_readout_reports_shear_in_the_drag_direction():
    d = fidelity.drag(TaxelPad(TaxelPadConfig(readout="force", **PAD5)), 1.0)
    moving = slice(10, len(d["t"]) // 2)
    assert d["shear"][moving, 0].mean() > 0.1             # the indenter drags the taxels along +x
    assert np.abs(d["shear"][moving, 1]).max() < 0.05
    assert fidelity.drag(TaxelPad(TaxelPadConfig(**PAD5)), 1.0)["shear"] is None   # touch: normal force only
    grid = fidelity.drag(sensor_from_dict({"design": "touch_grid", **PAD5}), 1.0)
    assert grid["shear"][moving, 0].mean() > 0.1                                    # the same sign convention


def test_touch_grid_sums_to_the_load_but_lights_one_cell():
    p = fidelity.press(sensor_from_dict({"design": "touch_grid", **PAD5}), 2.0)
    assert p.total == pytest.approx(2.0, rel=1e-3)
    assert p.lit == 1


def test_the_native_tactile_sensor_reads_depth_set_by_acceleration_not_load():
    """Depth (mm) grows with the load, but the same load on a lighter indenter sinks it deeper: MuJoCo's soft
    contacts set the penetration by force over effective mass, through solref and solimp."""
    design = sensor_from_dict({"design": "tactile_sensor", **PAD5})
    light, heavy = fidelity.press(design, 2.0), fidelity.press(design, 2.0, indenter_mass=0.2)
    assert light.image.max() > 2 * heavy.image.max() > 0
    assert fidelity.press(design, 5.0).image.max() > light.image.max()
    assert light.shear is not None


def test_bad_sensor_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="TaxelPadConfig.surface='cone' is invalid"):
        TaxelPadConfig(surface="cone")
    with pytest.raises(ValueError, match="TaxelPadConfig.readout='pressure' is invalid"):
        TaxelPadConfig(readout="pressure")
    with pytest.raises(ValueError, match="TaxelPadConfig.surface_radius=0.005 is invalid"):
        TaxelPadConfig(surface="cylinder", surface_radius=0.005, **PAD5)
    with pytest.raises(ValueError, match="TouchGridPad.rows=0 is invalid"):
        sensor_from_dict({"design": "touch_grid", "rows": 0})
    with pytest.raises(ValueError, match=r"unknown fields \['geom'\]"):
        sensor_from_dict({"design": "touch_grid", "geom": "mesh"})
    with pytest.raises(ValueError, match="press: load=-1 is invalid"):
        fidelity.press(TaxelPad(), -1)
