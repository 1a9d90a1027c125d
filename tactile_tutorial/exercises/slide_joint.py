"""Checker for notebook 01 (the slide-joint taxel): predict MuJoCo's constrained acceleration ``a1``.

The reader writes ``predict_a1(a0, v, r, solref, solimp, timestep)``: the paper's equation solved for
``a1``, i.e. ``a1 = (1 - d) a0 + d a_ref`` with ``a_ref = -b v - k r`` and ``(b, k, d)`` from ``solref`` and
``solimp`` as MuJoCo computes them (both solref forms, and MuJoCo's ``refsafe`` clamp of the time constant).
"""
from __future__ import annotations

import mujoco
import numpy as np

from tactile_tutorial.exercises.checking import compare, report
from tactile_tutorial.touch.constraints import constraint_dynamics, solref_to_bk

SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)


def predict_a1_solution(a0, v, r, solref, solimp, timestep):
    """Reference solution: the paper's equation ``a1 + d (b v + k r) = (1 - d) a0`` solved for ``a1``."""
    b, k, d = solref_to_bk(solref, solimp, r, timestep)
    return (1 - d) * a0 - d * (b * v + k * r)


def _pressed_sphere(solref, solimp, press: float, speed: float):
    """A 1 g sphere on a slide joint (no armature) pushed up into a fixed plate: one frictionless contact.

    A "simple" body (its centre of mass at its joint, no rotation), so MuJoCo's ``efc_diagA`` is the exact
    inverse inertia and the paper's equation holds to rounding error.
    """
    radius = 0.0015
    xml = f"""
    <mujoco>
      <option timestep="0.002"/>
      <worldbody>
        <geom name="plate" type="box" size="0.004 0.004 0.001" pos="0 0 {radius + 0.001 - press}"
              condim="1" solref="{solref[0]} {solref[1]}" solimp="{' '.join(map(str, solimp))}"/>
        <body name="taxel">
          <joint name="slide" type="slide" axis="0 0 1" stiffness="400" damping="0.1"/>
          <geom type="sphere" size="{radius}" mass="0.001" condim="1"
                solref="{solref[0]} {solref[1]}" solimp="{' '.join(map(str, solimp))}"/>
        </body>
      </worldbody>
    </mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qvel[0] = speed
    mujoco.mj_forward(model, data)
    return model, data


def check_predict_a1(predict_a1) -> bool:
    """Check ``predict_a1`` against the formula and against MuJoCo's own ``a1``; print feedback, return a bool."""
    cases = [
        # a0 (m/s^2), v (m/s), r (m), solref, solimp, timestep (s)
        (-9.81, 0.0, -0.0002, (0.004, 1.0), SOLIMP, 0.002),      # at rest, pressed 0.2 mm
        (-9.81, 0.05, -0.0002, (0.004, 1.0), SOLIMP, 0.002),     # moving into the object
        (3.0, -0.02, -0.0015, (0.02, 0.7), SOLIMP, 0.002),       # deeper than the solimp width: d = dmax
        (-9.81, 0.01, -0.0004, (-62500.0, -500.0), SOLIMP, 0.002),  # the direct (negative) form
        (-9.81, 0.0, -0.0003, (0.001, 1.0), SOLIMP, 0.002),      # timeconst < 2 dt: MuJoCo clamps it
        (-1.0, 0.0, -0.0005, (0.004, 1.0), (0.5, 0.99, 0.002, 0.3, 3.0), 0.001),  # another solimp
    ]
    if not compare("predict_a1", predict_a1, predict_a1_solution, cases, rtol=1e-6, atol=1e-9):
        return False
    # and against MuJoCo itself
    failures = []
    for solref, press, speed in [((0.004, 1.0), 0.0002, 0.01), ((-62500.0, -500.0), 0.0003, 0.02)]:
        model, data = _pressed_sphere(solref, SOLIMP, press, speed)
        cd = constraint_dynamics(model, data)
        try:
            got = float(predict_a1(cd.a0[0], cd.v[0], cd.r[0], solref, SOLIMP, model.opt.timestep))
        except Exception as exc:  # the reader's code may raise anything
            failures.append(f"on MuJoCo's contact row it raised {type(exc).__name__}: {exc}")
            continue
        if not np.isclose(got, cd.a1[0], rtol=1e-6, atol=1e-9):
            failures.append(f"MuJoCo's a1 = J qacc is {cd.a1[0]:.6g} m/s^2 for solref {solref}, you predicted "
                            f"{got:.6g}")
    return report("predict_a1 vs MuJoCo", failures)
