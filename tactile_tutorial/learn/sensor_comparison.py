"""Sensor designs compared on the same work (issue 13): fidelity on the standard rig, the cost of touch in the
grasp env, and the worth to the task. ``benchmarks/sensor_designs.py`` runs all three over
``sensors.DESIGN_VARIANTS`` and notebook 09 reads or re-measures them; both call these functions.

- ``fidelity_row(sensor)``: the rig (``fidelity``) with 0.5-5 N centred presses, 2 N presses off-centre by a
  fraction of a pitch and a 4 mm drag under 1 N, on the rig's pad (``fidelity.RIG_PAD``).
- ``cost_rows(variants, episodes)``: oracle episodes interleaved design by design (a neighbour's load slows
  them alike), as control steps per second of process time and their ratio to the hand without sensing.
- ``worth_row(sensor, trials)``: the scripted floor and ceiling and the touch decoder baseline in the grasp env.

Seeds: ``WORTH_SEED`` (from ``seeds.EXPERIMENTS``), never the evaluation, validation or test seeds.
"""
from __future__ import annotations

import time

import numpy as np

from tactile_tutorial import seeds
from tactile_tutorial.checks import check_number
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.hand import HandConfig, hand_scene
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.grasp.rollout import rollout
from tactile_tutorial.learn.evaluation import success_rates
from tactile_tutorial.learn.information import decoder_baseline
from tactile_tutorial.touch import fidelity
from tactile_tutorial.touch.sensors import sensor_from_dict

LOADS = (0.5, 1.0, 2.0, 5.0)
"""the rig's loads (N)."""
OFFSETS = (0.0, 0.25, 0.5)
"""the 2 N presses' offsets along x, in pitches."""
PRESS = 2.0
"""the off-centre presses' load (N)."""
DRAG = {"load": 1.0, "distance": 0.004, "speed": 0.02}
WORTH_SEED = seeds.EXPERIMENTS + 800_000
"""the first seed of the cost and worth episodes."""
BASELINE = "no sensing"
"""the ``DESIGN_VARIANTS`` label the cost ratios divide by."""


def fidelity_row(sensor: dict) -> dict:
    """One design (a ``sensor_from_dict`` dict) on the rig: per load the total reading's error (% of the load) and
    the cells lit and the patch's reach (mm); per offset the centroid's error (mm); the spring-bed prediction of
    the patch radius for jointed taxel pads (else None); what the drag shows. ``{"skipped": reason}`` for a
    design that senses nothing."""
    if sensor.get("design") == "no_sensor":
        return {"skipped": "no sensing"}
    design = sensor_from_dict({**sensor, **fidelity.RIG_PAD})
    pitch = design.pitch
    row = {"unit": None, "load_error_pct": {}, "centroid_error_mm": {}, "lit": {}, "patch_radius_mm": {}}
    for load in LOADS:
        p = fidelity.press(design, load)
        row["load_error_pct"][str(load)] = 100 * (p.total / load - 1)
        row["lit"][str(load)] = p.lit
        row["patch_radius_mm"][str(load)] = 1000 * p.patch_radius
    for frac in OFFSETS:
        p = fidelity.press(design, PRESS, (frac * pitch, 0.0))
        row["centroid_error_mm"][str(frac)] = float(1000 * np.linalg.norm(p.centroid - p.contact))
    config = getattr(design, "config", None)
    jointed = config is not None and config.mount == "slide"
    row["winkler_radius_mm"] = ({str(load): 1000 * fidelity.winkler_patch_radius(load, config.stiffness, pitch)
                                 for load in LOADS} if jointed else None)
    d = fidelity.drag(design, **DRAG)
    moving = d["t"] <= d["t"][0] + DRAG["distance"] / DRAG["speed"]
    row["unit"] = "mm" if design.design == "tactile_sensor" else "N"
    row["drag"] = {"shear_channel": d["shear"] is not None,
                   "mean_shear_x": None if d["shear"] is None else float(d["shear"][moving, 0].mean()),
                   "centroid_lag_mm": float(1000 * np.nanmean(d["x"][moving] - d["centroid_x"][moving])),
                   "final_centroid_error_mm": float(1000 * abs(d["x"][-1] - d["centroid_x"][-1]))}
    return row


def cost_rows(variants: dict, episodes: int) -> dict:
    """Per design label: control steps per second of process time over ``episodes`` oracle episodes (objects in
    turn, the same seeds for every design, interleaved), the ratio to ``BASELINE``'s, the hand's compile time,
    the DoFs the design adds and its sensor outputs."""
    check_number("cost_rows: episodes", episodes, low=1, integer=True)
    if BASELINE not in variants:
        raise ValueError(f"cost_rows: variants={sorted(variants)} is invalid: allowed: a dict with {BASELINE!r} (the "
                         "hand without sensing that the ratios divide by)")
    envs = {name: TactileGraspEnv(object="all", hand={"sensor": dict(s)}) for name, s in variants.items()}
    cpu, steps = {name: 0.0 for name in envs}, {name: 0 for name in envs}
    for k in range(episodes):                       # interleaved: every design sees the same moments
        for name, env in envs.items():
            start = time.process_time()
            steps[name] += rollout(env, oracle_policy, WORTH_SEED + k, {"object": OBJECT_NAMES[k % len(OBJECT_NAMES)]})["steps"]
            cpu[name] += time.process_time() - start
    base, base_nv = steps[BASELINE] / cpu[BASELINE], envs[BASELINE].model.nv
    rows = {}
    for name, env in envs.items():
        start = time.process_time()
        hand_scene(HandConfig(sensor=sensor_from_dict(dict(variants[name])))).compile()
        rows[name] = {"steps_per_s": steps[name] / cpu[name], "ratio_to_no_sensing": steps[name] / cpu[name] / base,
                      "compile_s": time.process_time() - start, "dofs_added": int(env.model.nv - base_nv),
                      "sensor_outputs": int(env.model.nsensordata)}
    return rows


def worth_row(sensor: dict, trials: int) -> dict:
    """One design in the grasp env: success per object of trusting the estimate (the floor) and of the oracle,
    and of the touch decoder baseline (not for a design that senses nothing), ``trials`` seeds per object."""
    check_number("worth_row: trials", trials, low=1, integer=True)
    env = TactileGraspEnv(object="all", hand={"sensor": dict(sensor)})
    row = {"floor": success_rates(planned_pose_policy, env, OBJECT_NAMES, trials, seed=WORTH_SEED),
           "oracle": success_rates(oracle_policy, env, OBJECT_NAMES, trials, seed=WORTH_SEED)}
    if sensor.get("design") != "no_sensor":
        row["decoder_touch"] = decoder_baseline(True, n_eval=trials, seed=WORTH_SEED, object="all",
                                                hand={"sensor": dict(sensor)})["success"]
    return row
