"""Checker for notebook 05 (the hand and the objects): a geom's volume from its MuJoCo size."""
from __future__ import annotations

import mujoco
import numpy as np

from tactile_tutorial.exercises.checking import run_cases
from tactile_tutorial.grasp.objects import SHAPES, VOLUMES

GEOM_TYPES = ("sphere", "capsule", "cylinder", "ellipsoid", "box")


def geom_volume_reference(geom: str, size) -> float:
    """Volume (m^3) of a MuJoCo geom of type ``geom`` from its ``size`` (half-sizes, radius, half-length)."""
    return float(VOLUMES[geom](tuple(float(s) for s in size)))   # objects.geom_volume's formulas


def mujoco_volume(geom: str, size) -> float:
    """MuJoCo's own volume: the mass it computes for the geom at density 1 kg/m^3."""
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body()
    body.add_freejoint()
    body.add_geom(type=getattr(mujoco.mjtGeom, f"mjGEOM_{geom.upper()}"),
                  size=list(size) + [0.0] * (3 - len(size)), density=1.0)
    return float(spec.compile().body_mass[1])


def _cases():
    """Every object of the set, plus sizes where a wrong formula shows (half-size vs size, caps, axes)."""
    cases = {f"the {name} ({s.geom})": (s.geom, s.size) for name, s in SHAPES.items()}
    cases.update({
        "a unit sphere": ("sphere", (1.0,)),
        "a capsule that is almost a sphere": ("capsule", (0.02, 0.001)),
        "a long thin capsule": ("capsule", (0.005, 0.05)),
        "a flat cylinder (a coin)": ("cylinder", (0.03, 0.002)),
        "an ellipsoid with three different axes": ("ellipsoid", (0.01, 0.02, 0.04)),
        "a flat box": ("box", (0.05, 0.02, 0.005)),
    })
    return cases


def check_geom_volume(fn) -> bool:
    """Compare ``fn(geom, size)`` with the formulas and with MuJoCo's own computed volume."""
    cases = _cases()
    for geom, size in cases.values():
        assert np.isclose(geom_volume_reference(geom, size), mujoco_volume(geom, size), rtol=1e-6), \
            "reference disagrees with MuJoCo"

    def judge(name, args, got):
        geom, size = args
        want = geom_volume_reference(geom, size)
        if got is None or isinstance(got, (str, bytes)) or np.size(got) != 1:
            return f"returned {got!r}, expected one number, the volume in m^3 ({want:.6g})"
        got = float(np.asarray(got, dtype=float).reshape(()))
        if np.isclose(got, want, rtol=1e-6, atol=0.0):
            return None
        ratio = got / want if want else np.nan
        hint = ""
        if geom == "capsule" and np.isclose(got, np.pi * size[0] ** 2 * 2 * size[1]):
            hint = " (a capsule also has two hemispherical caps)"
        elif geom == "ellipsoid" and np.isclose(got, 4 / 3 * np.pi * size[0] ** 3):
            hint = " (an ellipsoid has three semi-axes: use all three sizes)"
        elif any(np.isclose(ratio, r) for r in (1 / 8, 1 / 4, 1 / 2)):
            hint = " (MuJoCo sizes are half-sizes and half-lengths: the full extent is twice the size)"
        return f"got {got * 1e6:.4g} cm^3, expected {want * 1e6:.4g} cm^3{hint}"

    return run_cases("geom_volume", cases, lambda geom, size: fn(geom, tuple(size)), judge)
