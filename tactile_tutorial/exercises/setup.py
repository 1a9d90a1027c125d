"""Checker for notebook 00's exercise: the total force on every touch sensor of a model.

``data.sensordata`` holds the outputs of *all* sensors, one after another (a touch sensor has one number, a
``framepos`` three, ...). The reader's ``total_touch_force(model, data)`` must add up only the touch sensors,
using ``model.sensor_type`` and ``model.sensor_adr``. The checker runs it on models that differ in what
would trip a shortcut: a 3-number ``framepos`` sensor *before* a pad's touch sensors (so sensor ``i``'s
output is not ``sensordata[i]``, and the touch outputs do not start at 0), two pads with a 3-number velocity
sensor between them (so the touch outputs are not one contiguous run), and a model with no touch sensor.
"""
from __future__ import annotations

import mujoco
import numpy as np

from tactile_tutorial.exercises.checking import report
from tactile_tutorial.touch.pads import TaxelPadConfig, add_taxel_pad, configure_for_taxels


def total_touch_force_solution(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Reference: sum of the readings of every touch sensor in the model (N)."""
    touch = model.sensor_type == mujoco.mjtSensor.mjSENS_TOUCH
    return float(data.sensordata[model.sensor_adr[touch]].sum())


def _resting_block(spec: mujoco.MjSpec, mass: float, pos, size: float) -> None:
    """A box on a vertical slide joint, heavily damped so it settles quickly on what is below it."""
    body = spec.worldbody.add_body(name=f"block_{len(spec.bodies)}", pos=list(pos))
    body.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], damping=20.0)
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[size, size, 0.004], mass=mass)


def _cases() -> list[tuple[str, mujoco.MjModel, mujoco.MjData]]:
    cases = []
    # 1. a 3-number framepos sensor FIRST, then one 3x3 pad under a 50 g block: sensor i's output is not
    #    sensordata[i] (indexing by sensor number is off by 2 here), and a plain sum includes the framepos
    config = TaxelPadConfig()
    spec = configure_for_taxels(mujoco.MjSpec())
    _resting_block(spec, 0.05, [0, 0, 0.009], 0.008)
    spec.add_sensor(name="block_height", type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                    objtype=mujoco.mjtObj.mjOBJ_BODY, objname=spec.bodies[-1].name)
    add_taxel_pad(spec, spec.worldbody, config, name="pad")
    cases.append(("a framepos sensor, then a pad under a block", spec))
    # 2. two pads side by side, each under its own block, a 3-number velocity sensor between their sensors
    spec = configure_for_taxels(mujoco.MjSpec())
    for k, (x, mass) in enumerate([(-0.02, 0.03), (0.02, 0.08)]):
        add_taxel_pad(spec, spec.worldbody, config, name=f"pad{k}", pos=[x, 0, 0])
        _resting_block(spec, mass, [x, 0, 0.009], 0.008)
        if k == 0:
            spec.add_sensor(name="block_speed", type=mujoco.mjtSensor.mjSENS_FRAMELINVEL,
                            objtype=mujoco.mjtObj.mjOBJ_BODY, objname=spec.bodies[-1].name)
    cases.append(("two pads, a velocity sensor between them", spec))
    # 3. no touch sensor at all: the answer is 0
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="ball", pos=[0, 0, 0.1])
    body.add_freejoint()
    body.add_geom(size=[0.01, 0, 0], mass=0.1)
    spec.add_sensor(name="ball_speed", type=mujoco.mjtSensor.mjSENS_FRAMELINVEL,
                    objtype=mujoco.mjtObj.mjOBJ_BODY, objname="ball")
    cases.append(("no touch sensors", spec))

    out = []
    for label, spec in cases:
        model = spec.compile()
        data = mujoco.MjData(model)
        for _ in range(400):  # settle the blocks (0.8 s)
            mujoco.mj_step(model, data)
        out.append((label, model, data))
    return out


def check_total_touch_force(total_touch_force) -> bool:
    """Compare ``total_touch_force(model, data)`` with the reference on three small settled models."""
    name = "total_touch_force"
    failures = []
    for label, model, data in _cases():
        want = total_touch_force_solution(model, data)
        try:
            got = total_touch_force(model, data)
        except Exception as exc:  # the reader's code may raise anything; report it, do not crash
            failures.append(f"on '{label}' it raised {type(exc).__name__}: {exc}")
            continue
        try:
            if isinstance(got, (str, bytes)):
                raise TypeError("text")
            ok = np.isclose(float(got), want, rtol=1e-9, atol=1e-12)
        except (TypeError, ValueError):
            failures.append(f"on '{label}' it returned {got!r}, not a number")
            continue
        if not ok:
            failures.append(f"on '{label}' it returned {float(got):.6g} N, expected {want:.6g} N"
                            f"{_hint(model, data, float(got), want)}")
    return report(name, failures)


def _hint(model: mujoco.MjModel, data: mujoco.MjData, got: float, want: float) -> str:
    """What a wrong total most likely did, from the shortcuts it matches (empty when none does)."""
    touch = model.sensor_type == mujoco.mjtSensor.mjSENS_TOUCH
    shortcuts = [
        (data.sensordata.sum(), " (that is the sum of ALL sensordata: keep only the touch sensors)"),
        (data.sensordata[np.flatnonzero(touch)].sum(),
         " (that indexes sensordata by sensor number: sensor i's outputs start at model.sensor_adr[i], which "
         "differs from i once a sensor before it has more than one number)"),
    ]
    for value, hint in shortcuts:
        if np.isclose(got, value, rtol=1e-9, atol=1e-12) and not np.isclose(value, want, rtol=1e-9, atol=1e-12):
            return hint
    return ""
