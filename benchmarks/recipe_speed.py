"""Training episodes per second: the PPO recipe before issue 12's fold and mask against today's defaults, side by
side in one run.

    .venv/bin/python benchmarks/recipe_speed.py [--updates 4] [--rounds 3]

Each round trains the touch arm (no validation, seeds.EXPERIMENTS + 1,000,000 + round) with each recipe for
``--updates`` PPO updates, the recipes' order alternating between rounds:

- before: every step of the 36-step episode (``fold_idle_prefix=False``, ``mask_ignored_actions=False``), rollouts of
  8 x 512 steps (about 114 episodes an update);
- now: ``TrainConfig``'s defaults (the idle prefix played in the envs' reset, the mask), rollouts of 8 x 320 steps
  (about 111 episodes of the 23 steps PPO sees).

Both simulate about the same episodes per update, so episodes per second compare the recipes' cost for the same
learning schedule. It prints, per recipe, the best round's episodes per second of ``training.train`` (CPU and
wall), PPO's steps per second, and the ratio to the recipe before. One torch thread, as in training.
"""
import argparse
import tempfile
import time
from pathlib import Path

import torch

from tactile_tutorial.learn import runs, training
from tactile_tutorial import seeds
from tactile_tutorial.learn.training import TrainConfig
from tactile_tutorial.learn.records import LEGACY_FIELDS

BEFORE = {**LEGACY_FIELDS, "n_steps": 512, "batch_size": 512}
RECIPES = [("before: every step, 8 x 512", BEFORE), ("now: TrainConfig's defaults", {})]


def episodes(out: Path) -> int:
    return len((out / runs.EPISODES).read_text().splitlines()) - 1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--updates", type=int, default=4, help="PPO updates per run (default: 4)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds, the recipes' order alternating (default: 3)")
    args = parser.parse_args()
    if args.updates < 1 or args.rounds < 1:
        parser.error(f"--updates={args.updates} and --rounds={args.rounds} are invalid: allowed: >= 1 each")
    torch.set_num_threads(1)
    best = {title: None for title, _ in RECIPES}
    for r in range(args.rounds):
        for title, changes in (RECIPES if r % 2 == 0 else RECIPES[::-1]):
            base = TrainConfig(**changes)
            steps = args.updates * base.n_envs * base.n_steps
            config = TrainConfig(touch=True, seed=r, total_steps=steps, n_validation=0,
                                 checkpoint_every=steps, **changes)
            with tempfile.TemporaryDirectory() as out:
                cpu, wall = time.process_time(), time.perf_counter()
                with _seeds(seeds.EXPERIMENTS + 1_000_000 + r):
                    training.train(config, out, progress_bar=False)
                cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
                n = episodes(Path(out))
            row = (n / cpu, n / wall, steps / wall, n, steps)
            if best[title] is None or row[0] > best[title][0]:
                best[title] = row
    print(f"Touch arm, {args.updates} PPO updates a run, {args.rounds} rounds, best round per recipe:\n")
    print("| recipe | episodes | PPO steps | episodes/s (CPU) | episodes/s (wall) | PPO steps/s (wall) | ratio (CPU) "
          "| ratio (wall) |")
    print("|---|---|---|---|---|---|---|---|")
    ref = best[RECIPES[0][0]]
    for title, (per_cpu, per_wall, steps_wall, n, steps) in best.items():
        print(f"| {title} | {n} | {steps:,} | {per_cpu:.1f} | {per_wall:.1f} | {steps_wall:.0f} | "
              f"{per_cpu / ref[0]:.2f} | {per_wall / ref[1]:.2f} |")


class _seeds:
    """Training envs seeded from ``first`` instead of ``seeds.TRAINING`` (no run of the project uses them)."""

    def __init__(self, first: int):
        self.first = first

    def __enter__(self):
        self.saved = training.seeds.TRAINING
        training.seeds.TRAINING = self.first

    def __exit__(self, *exc):
        training.seeds.TRAINING = self.saved


if __name__ == "__main__":
    main()
