"""The library's own code against an earlier commit of it, side by side in one run: the env's step and a short PPO
run, CPU time per step, on the same seeds and actions.

    .venv/bin/python benchmarks/code_speed.py --against 4c5a09c [--episodes 60] [--ppo-steps 5120] [--rounds 3]

For changes that make the same episodes cheaper (no setting differs, so ``train_speed.py``'s levers cannot show
them). The earlier commit is checked out into a temporary folder (``git worktree``, removed afterwards); each round
runs the same workload in a fresh process of each tree, the trees' order alternating, with this venv's packages:

- env: ``--episodes`` seeded episodes of the default touch env (every object) with fixed random actions: CPU seconds
  per control step, in all and outside the physics (``GraspPhysics.step``), and a digest of every observation and
  reward, which must be the same in both trees;
- PPO: ``training.train`` of the touch arm for ``--ppo-steps`` (no validation): CPU seconds per PPO step (with the
  idle prefixes its resets play), and a digest of the trained policy's weights, which must be the same too.

It prints each tree's best round and the ratio (earlier over now: above 1 is faster now). One torch thread.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

WORKLOAD = r'''
import hashlib, json, sys, tempfile, time
import numpy as np, torch
import tactile_tutorial
from tactile_tutorial import seeds
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.physics import GraspPhysics
from tactile_tutorial.learn.training import TrainConfig, train
torch.set_num_threads(1)
episodes, ppo_steps = int(sys.argv[1]), int(sys.argv[2])
physics = [0.0]
step = GraspPhysics.step
def timed(self, n):
    start = time.process_time(); step(self, n); physics[0] += time.process_time() - start
GraspPhysics.step = timed
env, digest = TactileGraspEnv(object="all"), hashlib.sha256()
actions = np.random.default_rng(seeds.EXPERIMENTS + 9_100_000).uniform(-0.4, 0.4, (episodes, env.schedule.total, 10))
steps, start = 0, time.process_time()
for k in range(episodes):
    obs, _ = env.reset(seed=seeds.EXPERIMENTS + 9_000_000 + k)
    done = False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(actions[k, env.elapsed_steps])
        digest.update(obs.tobytes()); digest.update(np.float64(reward).tobytes())
        steps, done = steps + 1, terminated or truncated
env_total = time.process_time() - start
physics_env = physics[0]
with tempfile.TemporaryDirectory() as out:
    config = TrainConfig(total_steps=ppo_steps, checkpoint_every=10**9, n_validation=0)
    physics[0], start = 0.0, time.process_time()
    train(config, out, progress_bar=False)
    ppo_total = time.process_time() - start
    weights = hashlib.sha256()
    for path in sorted(__import__("pathlib").Path(out).rglob("policy.pth")):
        state = torch.load(path, weights_only=True)
        for name in sorted(state):
            weights.update(state[name].numpy().tobytes())
print(json.dumps({"package": tactile_tutorial.__file__, "env_steps": steps, "env_s": env_total, "env_physics_s": physics_env,
                  "env_digest": digest.hexdigest()[:16], "ppo_steps": config.total_steps, "ppo_s": ppo_total,
                  "ppo_physics_s": physics[0], "weights_digest": weights.hexdigest()[:16]}))
'''


def run(tree: Path, episodes: int, ppo_steps: int) -> dict:
    done = subprocess.run([sys.executable, "-c", WORKLOAD, str(episodes), str(ppo_steps)], cwd=tree,
                          env={**os.environ, "PYTHONPATH": str(tree)},
                          capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"the workload failed in {tree}:\n{done.stderr[-2000:]}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    if not Path(result["package"]).is_relative_to(tree):
        raise SystemExit(f"the workload in {tree} imported {result['package']}: the tree's own package was not used")
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--against", required=True, help="the earlier commit (any git revision)")
    parser.add_argument("--episodes", type=int, default=60, help="env episodes per round (default: 60)")
    parser.add_argument("--ppo-steps", type=int, default=5120, help="PPO steps per round (default: 5120)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds, the trees' order alternating (default: 3)")
    args = parser.parse_args()
    for name in ("episodes", "ppo_steps", "rounds"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')}={getattr(args, name)} is invalid: allowed: an integer >= 1")
    revision = subprocess.run(["git", "rev-parse", "--verify", "--quiet", args.against + "^{commit}"], cwd=ROOT,
                              capture_output=True, text=True).stdout.strip()
    if not revision:
        parser.error(f"--against={args.against!r} is invalid: allowed: a commit of this repository")
    with tempfile.TemporaryDirectory() as scratch:
        earlier = Path(scratch) / "earlier"
        subprocess.run(["git", "worktree", "add", "--detach", "--quiet", str(earlier), revision], cwd=ROOT, check=True)
        try:
            trees = {f"earlier ({revision[:7]})": earlier, "now (this checkout)": ROOT}
            rounds = {label: [] for label in trees}
            for k in range(args.rounds):
                for label in (list(trees) if k % 2 == 0 else list(trees)[::-1]):
                    rounds[label].append(run(trees[label], args.episodes, args.ppo_steps))
                    print(f"round {k + 1}, {label}: {rounds[label][-1]}", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(earlier)], cwd=ROOT, check=False)
    best = {label: {"env": min(r["env_s"] / r["env_steps"] for r in rs),
                    "outside": min((r["env_s"] - r["env_physics_s"]) / r["env_steps"] for r in rs),
                    "ppo": min(r["ppo_s"] / r["ppo_steps"] for r in rs),
                    "env_digest": {r["env_digest"] for r in rs}, "weights_digest": {r["weights_digest"] for r in rs}}
            for label, rs in rounds.items()}
    first, now = best[list(trees)[0]], best[list(trees)[1]]
    print("\n| tree | env step (ms CPU) | of it outside the physics (ms) | PPO step (ms CPU) | observations and rewards "
          "| trained weights |")
    print("|---|---|---|---|---|---|")
    for label, b in best.items():
        print(f"| {label} | {1e3 * b['env']:.3f} | {1e3 * b['outside']:.3f} | {1e3 * b['ppo']:.3f} | "
              f"{', '.join(sorted(b['env_digest']))} | {', '.join(sorted(b['weights_digest']))} |")
    print(f"| ratio (earlier / now) | {first['env'] / now['env']:.3f} | {first['outside'] / now['outside']:.3f} | "
          f"{first['ppo'] / now['ppo']:.3f} | {'the same' if first['env_digest'] == now['env_digest'] else 'DIFFERENT'} "
          f"| {'the same' if first['weights_digest'] == now['weights_digest'] else 'DIFFERENT'} |")


if __name__ == "__main__":
    main()
