"""What playing each episode's idle prefix once saves when several policies are evaluated on the same seeds:
``evaluation.evaluate`` per policy against ``evaluation.evaluate_many`` (the probe and the release played once,
every policy continuing from that state), side by side in one run.

    .venv/bin/python benchmarks/shared_prefix.py [--trials 6] [--rounds 2]

Two groups, as ``results`` (and so ``reproduce``) plays them: the three shipped no-touch runs, and the three touch
runs with the scripted floor and ceiling. Each round plays every group both ways on the same seeds
(``seeds.EXPERIMENTS`` + 900,000 .., ``--trials`` per object), the order of the ways alternating between rounds,
and checks that the outcomes are equal, episode for episode. It prints the CPU seconds of each way summed over the
rounds, their ratio, and the control steps each way simulates. One torch thread, as in evaluation.
"""
import argparse
import json
import time
from pathlib import Path

import torch

from tactile_tutorial.learn import runs
from tactile_tutorial import seeds
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.learn.evaluation import evaluate, evaluate_many, load_policy
from tactile_tutorial.learn.records import run_env
from tactile_tutorial.grasp.objects import OBJECT_NAMES

SHIPPED = Path(__file__).parents[1] / "assets" / "checkpoints"
FIRST_SEED = seeds.EXPERIMENTS + 900_000


def group(touch: bool):
    arm = runs.arm_name(touch)
    config = json.loads((SHIPPED / f"{arm}_seed0" / runs.MODEL_CARD).read_text())["config"]
    env = run_env(config, touch=touch)
    policies = {f"{arm} seed {k}": load_policy(SHIPPED / f"{arm}_seed{k}", env) for k in range(3)}
    if touch:
        policies.update({"floor": planned_pose_policy, "oracle": oracle_policy})
    return env, policies


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=6, help="seeds per object and round (default: 6)")
    parser.add_argument("--rounds", type=int, default=2, help="rounds, the ways' order alternating (default: 2)")
    args = parser.parse_args()
    if args.trials < 1 or args.rounds < 1:
        parser.error(f"--trials={args.trials} and --rounds={args.rounds} are invalid: allowed: >= 1 each")
    torch.set_num_threads(1)
    print("| group | policies | one by one (CPU s) | prefix shared (CPU s) | ratio | control steps, one by one / "
          "shared | outcomes equal |")
    print("|---|---|---|---|---|---|---|")
    for touch in (False, True):
        env, policies = group(touch)
        spent, equal = {"alone": 0.0, "shared": 0.0}, True
        for r in range(args.rounds):
            seed, got = FIRST_SEED + r * args.trials, {}
            for way in (("alone", "shared") if r % 2 == 0 else ("shared", "alone")):
                start = time.process_time()
                if way == "alone":
                    got[way] = {k: evaluate(p, env, list(OBJECT_NAMES), args.trials, seed) for k, p in policies.items()}
                else:
                    got[way] = evaluate_many(policies, env, list(OBJECT_NAMES), args.trials, seed)
                spent[way] += time.process_time() - start
            equal = equal and got["alone"] == got["shared"]
        n, total, idle = len(policies), env.schedule.total, env.schedule.idle_steps
        print(f"| {'touch runs, floor, oracle' if touch else 'no-touch runs'} | {n} | {spent['alone']:.1f} | "
              f"{spent['shared']:.1f} | {spent['alone'] / spent['shared']:.2f} | {n * total} / "
              f"{idle + n * (total - idle)} | {equal} |")
        if not equal:
            raise SystemExit("the outcomes differ: evaluate_many is not evaluate")


if __name__ == "__main__":
    main()
