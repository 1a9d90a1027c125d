"""What limits the touch policies at large pose noise: the recenter decision PPO learned, or what one probe tells?

    .venv/bin/python benchmarks/large_noise_diagnosis.py [--levels 1.0 2.0 3.0] [--trials 100]
        [--out assets/sweeps/noise/diagnosis.json]

Notebook 08 finds the touch policies' failures at the env's noise in one decision (how far to re-centre the hand at
the largest errors across the pads), with the information to make it in the observation; notebook 10 finds them, at
3x, about where a decoder baseline of the same observation stops. This plays the test that separates the two, on the
noise sweep's touch policies (``assets/sweeps/noise``: at each level the group trained nearest to it) and on the
sweep's own episodes (``seeds.SWEEP``, the paper's four objects, ``--trials`` per object: the policies' own outcomes
equal the sweep's, which notebook 10 asserts):

- ``own``: the policy alone (the sweep's outcome);
- ``oracle_recenter``: the policy, with the oracle's hand actions in the recenter phase only: perfect information for
  that one decision, the policy's own actions everywhere else;
- ``decoded_recenter``: the policy, with that decision made by the touch decoder baseline's k-NN (fitted as the
  sweep's ``decoder_touch`` baseline, on 600 episodes at the level: ``information.RecenterController(decoder,
  base=policy)``): what a decoder reads from the same observation;
- ``probe_touched``: whether any taxel read a force during the probe (the probe ignores every action, so it is the
  same for every policy on a seed).

If ``oracle_recenter`` is far above ``own`` the failing decision is the recenter; if ``decoded_recenter`` stays near
``own``, a decoder of the observation does no better than PPO there, and the limit is what the probe tells, not what
PPO learned. Writes every outcome per episode (JSON, atomically): notebooks 08 and 10 read it.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial import seeds
from tactile_tutorial.grasp.baselines import with_oracle_recenter
from tactile_tutorial.grasp.objects import PAPER_OBJECTS
from tactile_tutorial.grasp.rollout import idle_policy, rollout
from tactile_tutorial.lab import sweeps
from tactile_tutorial.lab.parallel import one_thread
from tactile_tutorial.learn import records, runs
from tactile_tutorial.learn.evaluation import evaluate_many, load_policy
from tactile_tutorial.learn.information import (NearestNeighbours, RecenterController, decision_point_dataset,
                                                informative_columns)
from tactile_tutorial.learn.runs import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
SWEEP_FILE = ROOT / "sweeps" / "noise.toml"
N_FIT = 600
"""episodes the decoder is fitted on (as the sweep's decoder baseline)."""


def trained_level(spec) -> float:
    return float(spec.env_kwargs.get("noise_scale", 1.0))


def matched_runs(sweep, where: dict, level: float) -> list:
    """The touch runs of the group trained nearest to ``level`` (in log scale, as notebook 10's ``matched``)."""
    touch = [s for s in sweep.runs if s.touch and s.name in where]
    nearest = min({trained_level(s) for s in touch}, key=lambda t: abs(np.log(t) - np.log(level)))
    return [s for s in touch if trained_level(s) == nearest]


def play_level(level: float, specs: list, where: dict, trials: int, objects: list) -> dict:
    one_thread()
    config = runs.read_state(where[specs[0].name])["config"]
    env = records.run_env(config, objects, noise_scale=level)
    X, Y, _ = decision_point_dataset(env, N_FIT, seed=seeds.DECODER_FIT)
    decoder = NearestNeighbours.fit(X, Y, informative_columns(env))
    touched = {o: [] for o in objects}
    for o in objects:
        for s in range(seeds.SWEEP, seeds.SWEEP + trials):
            probe = rollout(env, idle_policy, s, {"object": o}, record=["forces", "phases"],
                            stop_at=env.schedule.idle_steps)
            touched[o].append(sweeps.probe_touched(probe))
    out = {"trained_at": trained_level(specs[0]), "probe_touched": touched, "runs": {}}
    for spec in specs:
        run = where[spec.name]
        card = runs.read_model_card(run)
        model = load_policy(run / card["checkpoint"], env, expected_digest=card["sha256"])
        policies = {"own": model, "oracle_recenter": with_oracle_recenter(model),
                    "decoded_recenter": RecenterController(decoder, base=model)}
        out["runs"][spec.name] = {"sha256": card["sha256"],
                                  **evaluate_many(policies, env, objects, n_trials=trials, seed=seeds.SWEEP)}
        print(f"  {level}x {spec.name}: " + ", ".join(
            f"{k} {np.mean([np.mean(v) for v in out['runs'][spec.name][k].values()]):.3f}" for k in policies),
            flush=True)
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--levels", type=float, nargs="+", default=[1.0, 2.0, 3.0])
    parser.add_argument("--trials", type=int, default=100, help="episodes per object and level (the sweep's 100)")
    parser.add_argument("--jobs", type=int, default=2, help="levels played at once, one process each")
    parser.add_argument("--out", default=str(ROOT / "assets" / "sweeps" / "noise" / "diagnosis.json"))
    args = parser.parse_args(argv)
    for level in args.levels:
        if not 0 < level <= 10:
            parser.error(f"--levels {level} is invalid: allowed: levels in (0, 10]")
    if not 1 <= args.trials <= 1000:
        parser.error(f"--trials {args.trials} is invalid: allowed: 1 to 1000")
    sweep = sweeps.load(SWEEP_FILE)
    where = sweeps.locate(sweep, ROOT / "assets" / "sweeps" / "noise")
    where = {name: Path(folder) for name, folder in where.items()}
    missing = [s.name for s in sweep.runs if s.touch and s.name not in where]
    if missing:
        sys.exit(f"the noise sweep's touch runs {missing} are not finished: run `python -m tactile_tutorial sweep "
                 f"sweeps/noise.toml` first")
    objects = list(sweep.evaluate.get("objects") or PAPER_OBJECTS)
    started = time.time()
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=min(args.jobs, len(args.levels))) as pool:
        futures = {level: pool.submit(play_level, level, matched_runs(sweep, where, level), where, args.trials, objects)
                   for level in args.levels}
        levels = {str(level): f.result() for level, f in futures.items()}
    command = ".venv/bin/python benchmarks/large_noise_diagnosis.py " + " ".join(argv if argv is not None else sys.argv[1:])
    result = {"command": command.strip(), "objects": objects, "trials_per_object": args.trials,
              "seeds": f"{seeds.SWEEP}..{seeds.SWEEP + args.trials - 1}", "n_fit": N_FIT, "levels": levels,
              "seconds": round(time.time() - started, 1)}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out, json.dumps(result, indent=1))
    for level, row in levels.items():
        pooled = {k: np.mean([np.mean(v) for r in row["runs"].values() for v in r[k].values()])
                  for k in ("own", "oracle_recenter", "decoded_recenter")}
        touched = np.mean([np.mean(v) for v in row["probe_touched"].values()])
        print(f"{level}x (trained at {row['trained_at']}x): " + ", ".join(f"{k} {v:.3f}" for k, v in pooled.items())
              + f"; probe touched {touched:.3f}")
    print(f"wrote {out} in {result['seconds']:.0f} s")


if __name__ == "__main__":
    main()
