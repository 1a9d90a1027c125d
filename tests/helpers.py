"""Small models shared by the tests."""
import mujoco

import tactile_tutorial as tt


def pressed_pad(config: tt.TaxelPadConfig = tt.TaxelPadConfig(), mass: float = 0.2, half: float = 0.02):
    """A pad with a box of ``mass`` kg on a vertical slide joint resting on it. Returns (model, data)."""
    spec = tt.pad_spec(config)
    body = spec.worldbody.add_body(name="presser", pos=[0, 0, 2 * config.size + 0.0051])
    body.add_joint(name="presser_z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], damping=2.0)
    body.add_geom(name="presser", type=mujoco.mjtGeom.mjGEOM_BOX, size=[half, half, 0.005], mass=mass)
    model = spec.compile()
    return model, mujoco.MjData(model)


def step_checked(model, data, n: int) -> None:
    """Step ``n`` times and fail on any MuJoCo warning (as MuJoCo Menagerie's model test does)."""
    for _ in range(n):
        mujoco.mj_step(model, data)
    raised = {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number}
    assert not raised, f"MuJoCo warnings: {raised}"
