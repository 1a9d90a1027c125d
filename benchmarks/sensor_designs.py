"""Tactile sensor designs side by side (issue 13, notebook 09): fidelity on one rig, cost in the grasp env, worth
to the task.

    .venv/bin/python benchmarks/sensor_designs.py [--sections fidelity cost worth] [--episodes 10]
        [--worth-trials 100] [--out assets/sensor_designs/results.json]

1. Fidelity (``tactile_tutorial.touch.fidelity``, each design on the rig's 5 x 5 pad of 4 mm pitch,
   ``fidelity.RIG_PAD``): the 5 mm sphere indenter pressed on each design's pad with 0.5, 1, 2
   and 5 N, centred and a quarter and half a pitch off-centre, then dragged 4 mm sideways under 1 N. The total
   reading against the load (error in %), the centroid against the true contact point (mm), the cells lit
   against a bed of independent springs' prediction (``winkler_patch_radius``), and what the design reports in
   the drag (a shear or slip channel, and the centroid's lag behind the indenter).
2. Cost: the grasp env's control steps per second with each design as a ratio to the same hand without any
   sensing (``no_sensor``), oracle episodes interleaved design by design, process time (a neighbour's load does
   not count, but shared caches do: read only the ratios); compile time and the DoFs each design adds.
3. Worth: per design, in the grasp env, the scripted floor (trust the estimate) and ceiling (the oracle) and the
   touch decoder baseline (``information.decoder_baseline``), on ``--worth-trials`` seeds per object from
   ``seeds.EXPERIMENTS`` + 800,000 (``sensor_comparison.WORTH_SEED``: never the evaluation, validation or test seeds).
4. PPO (``--sections ppo``, not in the default: about 5 min per design, two at a time): the touch arm, seed 0, on
   the shipped recipe on each design, scored on seeds 0..99 per object (the paper-style seeds); the run folders
   (model cards, logs, checkpoints) go to ``--runs``. The shipped design's run is the shipped touch seed 0.

Writes every number to ``--out`` (JSON, atomically: notebook 09 reads it) and prints Markdown tables.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path


import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial.learn import records, runs
from tactile_tutorial.learn.training import TrainConfig
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.learn.runs import atomic_write_text
from tactile_tutorial.learn.sensor_comparison import WORTH_SEED, cost_rows, fidelity_row, worth_row
from tactile_tutorial.touch.sensors import DESIGN_VARIANTS

SHIPPED_DESIGN = {"design": "taxel_pad"}
SHIPPED_RUN = Path("assets/checkpoints/touch_seed0")
"""the shipped design's PPO run: the shipped touch arm, seed 0 (the same config as a design run would have but
for the spelled-out default sensor)."""


def slug(label: str) -> str:
    """A design's run folder name: its label in lower case, words joined by underscores."""
    return re.sub(r"[^a-z0-9]+", "_", label.lower().replace("'", "")).strip("_")


def ppo_runs(variants: dict, root: Path, steps: int, jobs: int) -> dict:
    """Train the touch arm, seed 0, on each design (``python -m tactile_tutorial train``, ``jobs`` at a time; a run
    already finished is kept, an interrupted one resumed), then score each best checkpoint on seeds 0..99 per
    object (``results.evaluate_run``: the model card). The shipped design's row is the shipped touch seed 0."""
    from tactile_tutorial.learn import checkpoints
    from tactile_tutorial.lab.results import evaluate_run

    if not (SHIPPED_RUN / runs.MODEL_CARD).exists():
        raise FileNotFoundError(f"{SHIPPED_RUN} has no model card: the shipped design's row is that run")
    root.mkdir(parents=True, exist_ok=True)

    def folder(label: str) -> Path:
        return SHIPPED_RUN if variants[label] == SHIPPED_DESIGN else root / slug(label)

    def finished(run: Path) -> bool:        # trained to the budget on the shipped recipe (a design's own sensor)
        if not (run / runs.STATE).exists():
            return False
        state = runs.read_state(run)
        config = {**state.get("config", {}), "env_kwargs": {}}
        return state["steps"] >= steps and records.same_run_config(config, TrainConfig(touch=True, seed=0,
                                                                                         total_steps=steps).to_json())

    pending = [label for label, s in variants.items() if s["design"] != "no_sensor" and not finished(folder(label))]
    running = []
    for label in pending:
        cmd = [sys.executable, "-m", "tactile_tutorial", "train", "--touch", "on", "--seed", "0", "--steps",
               str(steps), "--out", str(root / slug(label)), "--no-progress",
               "--env-kwargs", json.dumps({"hand": {"sensor": variants[label]}})]     # the shipped recipe otherwise
        while len([p for p, _ in running if p.poll() is None]) >= jobs:
            time.sleep(2)
        print("started:", " ".join(cmd[1:]), flush=True)
        log = open(root / f"{slug(label)}.log", "w")
        running.append((subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), log))
    for process, log in running:
        process.wait()
        log.close()
    rows = {}
    for label, sensor in variants.items():
        run = folder(label)
        if sensor["design"] == "no_sensor" or not finished(run):
            continue
        card = json.loads((run / runs.MODEL_CARD).read_text()) if (run / runs.MODEL_CARD).exists() else None
        kept = card is not None and not (run / runs.CHECKPOINTS).exists()   # a run shipped without checkpoints
        if card is None or not kept and card.get("sha256") != checkpoints.digest(runs.checkpoint_dir(run, "best")):
            card = evaluate_run(run, 100, OBJECT_NAMES, 0)
        rows[label] = {"run": str(run), "wall_time_s": card["wall_time_s"], "best_step": card["best_step"],
                       "best_validation": card["best_validation_success"],
                       "success": {o: v["rate"] for o, v in card["evaluation"]["success"].items()}}
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sections", nargs="+", default=["fidelity", "cost", "worth"],
                        choices=["fidelity", "cost", "worth", "ppo"])
    parser.add_argument("--runs", default="assets/sensor_designs", help="the PPO runs' folder (--sections ppo)")
    parser.add_argument("--steps", type=int, default=TrainConfig().total_steps,
                        help="PPO steps per design (default: the shipped budget)")
    parser.add_argument("--episodes", type=int, default=10, help="oracle episodes per design for the cost")
    parser.add_argument("--worth-trials", type=int, default=100, help="seeds per object for the worth section")
    parser.add_argument("--out", default="assets/sensor_designs/results.json")
    args = parser.parse_args(argv)
    out = Path(args.out)
    results = json.loads(out.read_text()) if out.exists() else {}
    results["variants"] = DESIGN_VARIANTS
    command = ".venv/bin/python benchmarks/sensor_designs.py " + " ".join(argv if argv is not None else sys.argv[1:])
    results.setdefault("commands", {}).update({section: command.strip() for section in args.sections})
    started = time.time()
    if "fidelity" in args.sections:
        results["fidelity"] = {name: fidelity_row(s) for name, s in DESIGN_VARIANTS.items()}
    if "cost" in args.sections:
        results["cost"] = cost_rows(DESIGN_VARIANTS, args.episodes)
    if "worth" in args.sections:
        results["worth"] = {name: worth_row(s, args.worth_trials) for name, s in DESIGN_VARIANTS.items()}
        results["worth_trials"], results["worth_seeds"] = args.worth_trials, f"{WORTH_SEED}.."
        from tactile_tutorial.grasp.hand import HandConfig

        results["worth_timestep"] = HandConfig().timestep       # the physics step the baselines played at
    if "ppo" in args.sections:
        results["ppo"] = ppo_runs(DESIGN_VARIANTS, Path(args.runs), args.steps, jobs=2)
    results["seconds"] = round(time.time() - started, 1)
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out, json.dumps(results, indent=1))
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
