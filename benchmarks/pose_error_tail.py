"""Where the touch arm's grasps fail: success against a forced pose error across the pads (x), for run folders
and the scripted oracle, and what the probe felt there.

    .venv/bin/python benchmarks/pose_error_tail.py [--object sphere] [--per-level 6] RUN [RUN ...]

e.g. the shipped touch runs (issue 12, docs/lab_log.md#issue-12-fewer-steps-other-recipes-and-where-the-touch-arm-fails):

    .venv/bin/python benchmarks/pose_error_tail.py assets/checkpoints/touch_seed? assets/checkpoints/no_touch_seed0

At each |x| of ``--levels`` (mm) and each sign, ``--per-level`` episodes with ``reset(options={"pose_error": (x, y,
z, 0)})``, y and z drawn from N(0, 3 mm) (the env's default pose noise on those axes): ``evaluation.pose_error_grid``
and ``evaluation.evaluate_errors``, on seeds ``seeds.EXPERIMENTS + 800,000 ..`` (a design set: neither the
evaluation, the validation nor the test seeds). The
first row is the oracle (moves to the true pose before it grasps: what the hand can do); the second the pads'
summed force after the probe's last step under the oracle, the reading the env holds for the policy (the same for
every policy: nothing acts in the probe), i.e. how much the touch arm had to read. Each run's row is its success at +x / -x. Last, how many of the seeds of the
paper-style table (0-99) and of ``seeds.SWEEP`` (the first 200) draw an |x| beyond each level for this object,
against the expected count (the x error is normal, sigma = the env's ``pose_noise[0]`` x ``noise_scale``), and
the seeds 0-99 past the lowest level with each run's outcome there, read from its model card.
"""
import argparse
import json
from pathlib import Path

import numpy as np
import torch
from scipy import stats

from tactile_tutorial import seeds
from tactile_tutorial.grasp.baselines import oracle_policy
from tactile_tutorial.learn.evaluation import drawn_pose_errors, evaluate_errors, load_policy, pose_error_grid
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.learn.records import run_env, run_env_kwargs
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.lab.results import runs_step

def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path, nargs="+", help="run folders (each with its state.json)")
    parser.add_argument("--object", default="sphere", choices=OBJECT_NAMES, help="the object (default: sphere)")
    parser.add_argument("--per-level", type=int, default=6, help="episodes per |x| level and sign (default: 6)")
    parser.add_argument("--levels", type=float, nargs="+", default=[18, 20, 22, 24, 26, 28, 30],
                        help="|x| errors in mm (default: 18 20 ... 30)")
    args = parser.parse_args()
    if args.per_level < 1 or any(not 0 <= level <= 60 for level in args.levels):
        parser.error(f"--per-level={args.per_level} or --levels={args.levels} is invalid: allowed: >= 1, and levels "
                     "in [0, 60] mm")
    for run in args.runs:
        if not (run / "state.json").is_file():
            parser.error(f"{run} is not a run folder (no state.json)")
    torch.set_num_threads(1)
    configs = [json.loads((run / "state.json").read_text())["config"] for run in args.runs]
    try:
        runs_step(configs)
    except ValueError as exc:
        parser.error(str(exc))
    forced = pose_error_grid(np.array(args.levels) / 1000, args.per_level)     # the seeds: evaluate_errors' default
    print(f"{args.object}: success at a pose error x across the pads, +x / -x ({args.per_level} episodes each)")
    print("| policy | " + " | ".join(f"{level:g} mm" for level in args.levels) + " |")
    print("|---|" + "---|" * len(args.levels))
    env = TactileGraspEnv(object=[args.object], **run_env_kwargs(configs[0]))
    wins, probe = evaluate_errors(oracle_policy, env, args.object, forced, probe_force=True)
    print("| oracle | " + " | ".join(f"{w[0].mean():.2f} / {w[1].mean():.2f}" for w in wins) + " |")
    print("| probe's pad force (N), median | " + " | ".join(f"{np.median(p[0]):.2f} / {np.median(p[1]):.2f}"
                                                        for p in probe) + " |", flush=True)
    for run, config in zip(args.runs, configs):
        env = run_env(config, objects=[args.object])
        wins = evaluate_errors(load_policy(run, env), env, args.object, forced)
        print(f"| {run.name} | " + " | ".join(f"{w[0].mean():.2f} / {w[1].mean():.2f}" for w in wins) + " |",
              flush=True)
    drawn = {name: (np.abs(drawn_pose_errors(env, args.object, first, count)[:, 0]), count)
             for name, first, count in (("0-99", seeds.EVALUATION, 100), ("seeds.SWEEP, first 200", seeds.SWEEP, 200))}
    sigma = float(env.pose_noise.position_sigma[0])
    print(f"\nseeds whose |x| error lies beyond each level ({args.object}):")
    print("| seeds | " + " | ".join(f"> {level:g} mm" for level in args.levels) + " |")
    print("|---|" + "---|" * len(args.levels))
    for name, (x, count) in drawn.items():
        expected = [count * 2 * stats.norm.sf(level / 1000 / sigma) for level in args.levels]
        print(f"| {name} | " + " | ".join(f"{(x > level / 1000).sum()} (expected {e:.1f})"
                                         for level, e in zip(args.levels, expected)) + " |")
    # the paper-style table's seeds past the lowest level, and each run's outcome on them from its model card
    x = drawn["0-99"][0]
    tail = [int(s) for s in np.argsort(-x) if x[s] > min(args.levels) / 1000]
    print(f"\nseeds 0-99 past {min(args.levels):g} mm ({args.object}), largest first, and the runs' outcomes there "
          "(their model cards; 1 = success):")
    print("| seed | |x| (mm) | " + " | ".join(run.name for run in args.runs) + " |")
    print("|---|---|" + "---|" * len(args.runs))
    cards = [json.loads((run / "model_card.json").read_text()) if (run / "model_card.json").is_file() else None
             for run in args.runs]
    for seed in tail:
        outcomes = [str(int(card["evaluation"]["outcomes"][args.object][seed])) if card and seed < len(
            card["evaluation"]["outcomes"].get(args.object, [])) else "-" for card in cards]
        print(f"| {seed} | {1000 * x[seed]:.1f} | " + " | ".join(outcomes) + " |")


if __name__ == "__main__":
    main()
