import mujoco
import numpy as np
import pytest

from tactile_tutorial.touch.constraints import constraint_dynamics, impedance, solref_to_bk

SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)


def test_impedance_runs_from_dmin_to_dmax_through_the_midpoint():
    assert impedance(0.0, SOLIMP) == pytest.approx(0.9)
    assert impedance(0.001, SOLIMP) == pytest.approx(0.95)
    assert impedance(0.01, SOLIMP) == pytest.approx(0.95)
    assert impedance(0.0005, SOLIMP) == pytest.approx(0.925)
    assert np.all(np.diff(impedance(np.linspace(0, 0.001, 50), SOLIMP)) >= 0)


def sphere_on_slide(solref, armature=0.0, timestep=0.002):
    xml = f"""<mujoco><option timestep="{timestep}"/><worldbody>
      <geom type="plane" size="1 1 .1" condim="1" solref="{solref[0]} {solref[1]}" solimp="{' '.join(map(str, SOLIMP))}"/>
      <body pos="0 0 0.0099"><joint type="slide" axis="0 0 1" armature="{armature}"/>
        <geom type="sphere" size="0.01" mass="0.05" condim="1" solref="{solref[0]} {solref[1]}"
              solimp="{' '.join(map(str, SOLIMP))}"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    for _ in range(200):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    return model, data


@pytest.mark.parametrize("solref", [(0.02, 1.0), (0.01, 0.5), (-5000.0, -30.0)])
def test_paper_equation_holds_for_a_single_frictionless_contact(solref):
    model, data = sphere_on_slide(solref)
    cd = constraint_dynamics(model, data)
    assert data.nefc == 1
    assert cd.relative_residual().max() < 1e-9
    assert np.allclose(cd.aref, -cd.b * cd.v - cd.k * cd.r)
    b, k, d = solref_to_bk(solref, SOLIMP, cd.r[0], model.opt.timestep)
    assert (b, k, d) == pytest.approx((cd.b[0], cd.k[0], cd.d[0]), rel=1e-9)


def test_timeconst_below_two_steps_is_raised_to_two_steps():
    model, data = sphere_on_slide((0.001, 1.0), timestep=0.002)
    cd = constraint_dynamics(model, data)
    assert cd.b[0] == pytest.approx(solref_to_bk((0.004, 1.0), SOLIMP, cd.r[0], 0.002)[0])
    assert cd.b[0] != pytest.approx(solref_to_bk((0.001, 1.0), SOLIMP, cd.r[0], 0.002, refsafe=False)[0])
