"""What MuJoCo 4.0.1's native ``tactile`` sensor senses, measured (issue 13; notebook 09 section 5 runs part of it).

    .venv/bin/python benchmarks/native_tactile.py

1. Geom types: one geom of each kind placed 2 mm deep into the plate of ``sensors.NativeTactilePad`` (on the rig's
   5 x 5 pad, one ``mj_forward``, no dynamics); the deepest taxel's reading and the contacts MuJoCo made.
2. Depth against load: a free sphere (r = 10 mm) of 0.1, 1 and 10 kg settled on the plate under gravity for 2 s;
   the deepest taxel against the contact's own penetration (``-data.contact.dist``) and the contact force.
Prints Markdown.
"""
import mujoco
import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial.touch import fidelity
from tactile_tutorial.touch.sensors import sensor_from_dict

PAD = sensor_from_dict({"design": "tactile_sensor", **fidelity.RIG_PAD})


def scene(add_object):
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.002
    PAD.build(spec, spec.worldbody, "pad", pos=[0, 0, 0], quat=[1, 0, 0, 0])
    add_object(spec)
    model = spec.compile()
    return model, mujoco.MjData(model), PAD.reader(model, "pad")


def placed(kind: str, size, height: float, depth: float = 0.002, **geom):
    def add(spec):
        body = spec.worldbody.add_body(pos=[0, 0, PAD.thickness + height - depth],
                                       quat=[0.7071068, 0.7071068, 0, 0] if kind == "capsule" else [1, 0, 0, 0])
        body.add_freejoint()
        if kind.startswith("mesh"):
            mesh = spec.add_mesh(name="ball")
            mesh.make_sphere(subdivision=3)
            mesh.scale = [size[0]] * 3
            mesh.needsdf = kind == "mesh (needsdf)"
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="ball", **geom)
        else:
            body.add_geom(type=getattr(mujoco.mjtGeom, f"mjGEOM_{kind.upper()}"), size=list(size), **geom)
    model, data, reader = scene(add)
    mujoco.mj_forward(model, data)
    return reader.read(data).max(), data.ncon


def main():
    print("| geom placed 2.000 mm deep | deepest taxel (mm) | contacts |\n|---|---|---|")
    for kind, size, height in (("sphere", (0.01, 0, 0), 0.01), ("capsule", (0.006, 0.01, 0), 0.006),
                               ("cylinder", (0.011, 0.01, 0), 0.01), ("ellipsoid", (0.015, 0.01, 0.01), 0.01),
                               ("box", (0.011, 0.011, 0.01), 0.01), ("mesh (needsdf)", (0.01,), 0.01),
                               ("mesh (no needsdf)", (0.01,), 0.01)):
        depth, contacts = placed(kind, size, height)
        print(f"| {kind} | {depth:.3f} | {contacts} |")
    print("\n| settled sphere | contact force (N) | -contact.dist (mm) | deepest taxel (mm) |\n|---|---|---|---|")
    for mass in (0.1, 1.0, 10.0):
        def add(spec, mass=mass):
            body = spec.worldbody.add_body(pos=[0, 0, PAD.thickness + 0.0101])
            body.add_freejoint()
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], mass=mass)
        model, data, reader = scene(add)
        mujoco.mj_step(model, data, 1000)
        force = np.zeros(6)
        total = 0.0
        for i in range(data.ncon):
            mujoco.mj_contactForce(model, data, i, force)
            total += force[0]
        print(f"| {mass:g} kg | {total:.3f} | {-1000 * data.contact.dist.min():.4f} | {reader.read(data).max():.4f} |")


if __name__ == "__main__":
    main()
