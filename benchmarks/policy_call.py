"""What a learned policy's action costs in evaluation: SB3's ``predict(obs, deterministic=True)`` against
``LearnedPolicy.__call__`` (the actor's mean, clipped, without ``predict``'s wrapping), side by side in one run.

    .venv/bin/python benchmarks/policy_call.py [--calls 2000] [--episodes 40]

For each shipped arm (seed 0) it prints the microseconds per call of each way on the same observations (taken
from real episodes), interleaved in blocks so that the shared machine's speed changes hit both alike, whether the
actions are equal bit for bit, and the CPU time of whole evaluation episodes (``rollout``) with each policy on the
same seeds (``seeds.EXPERIMENTS`` + 600,000 ..), with the ratio. One torch thread, as in training.
"""
import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from tactile_tutorial.learn import runs
from tactile_tutorial import seeds
from tactile_tutorial.learn.evaluation import load_policy
from tactile_tutorial.learn.records import run_env
from tactile_tutorial.grasp.rollout import rollout

SHIPPED = Path(__file__).parents[1] / "assets" / "checkpoints"
FIRST_SEED = seeds.EXPERIMENTS + 600_000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=2000, help="observations timed per arm (default: 2000)")
    parser.add_argument("--episodes", type=int, default=40, help="evaluation episodes per arm and way (default: 40)")
    args = parser.parse_args()
    if args.calls < 10 or args.episodes < 2:
        parser.error(f"--calls={args.calls} and --episodes={args.episodes} are invalid: allowed: >= 10 and >= 2")
    torch.set_num_threads(1)
    print("| arm | predict (us) | __call__ (us) | ratio | actions equal | episodes: predict (CPU s) | __call__ (CPU s) "
          "| ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for name in ("touch_seed0", "no_touch_seed0"):
        config = json.loads((SHIPPED / name / runs.MODEL_CARD).read_text())["config"]
        env = run_env(config)
        policy = load_policy(SHIPPED / name, env)
        observations = []
        seed = FIRST_SEED
        while len(observations) < args.calls:
            observations += list(rollout(env, policy, seed, record=["observations"])["observations"])
            seed += 1
        observations = observations[:args.calls]

        def predict(obs, env=None):
            return policy.predict(obs, deterministic=True)[0]

        equal = all(np.array_equal(predict(o), policy(o)) for o in observations)
        spent = {predict: 0.0, policy: 0.0}
        for block in range(0, len(observations), 100):
            for way in ((predict, policy) if block % 200 else (policy, predict)):
                start = time.perf_counter()
                for o in observations[block:block + 100]:
                    way(o)
                spent[way] += time.perf_counter() - start
        episodes = {predict: 0.0, policy: 0.0}
        for i in range(args.episodes):
            for way in ((predict, policy) if i % 2 else (policy, predict)):
                start = time.process_time()
                rollout(env, way, FIRST_SEED + 10_000 + i)
                episodes[way] += time.process_time() - start
        per = {way: 1e6 * s / len(observations) for way, s in spent.items()}
        print(f"| {'touch' if config['touch'] else 'no touch'} | {per[predict]:.0f} | {per[policy]:.0f} | "
              f"{per[predict] / per[policy]:.2f}x | {equal} | {episodes[predict]:.2f} | {episodes[policy]:.2f} | "
              f"{episodes[predict] / episodes[policy]:.2f}x |", flush=True)


if __name__ == "__main__":
    main()
