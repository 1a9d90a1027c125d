"""The physics floor under issue 12's time targets: what ``mj_step`` alone costs for one run and for ``reproduce``.

    .venv/bin/python benchmarks/reproduce_floor.py [--episodes 4] [--repeats 3]

A run and ``reproduce`` can be no faster than the physics they simulate. This script counts the control steps each
simulates, from the library's own settings (``TrainConfig``: steps rounded up to whole rollouts, the idle prefixes
its folded resets play, one validation per checkpoint; ``reproduce``: both arms x 3 seeds, every run on the
paper-style and the test seeds, the scripted baselines on both, each episode's idle prefix played once per env, the
two decoders), then times ``mj_step`` alone per control step on the default scene, and prints
the two floors beside the targets (one run in 5 minutes with two side by side; ``reproduce`` in 20 minutes on the
two cores). Only the physics is timed (``GraspPhysics.step``: the control step's ``mj_step`` calls), no Python of
the env, no sensor read, no policy, no SB3: every real run is slower than its floor.

The timed steps are those of real episodes of the shipped touch policy on every object, so they meet the contacts
of real grasps; ``repeats`` rounds, the best kept (a busy neighbour only slows a round).
"""
import argparse
import math
from pathlib import Path

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial import seeds
from tactile_tutorial.lab.cli import REPRODUCE_TEST_TRIALS
from tactile_tutorial.learn.evaluation import load_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.lab.results import BASELINES, TEST_BASELINES
from tactile_tutorial.grasp.rollout import rollout
from tactile_tutorial.learn.training import TrainConfig

from physics_probes import PhysicsClock  # (this folder: the benchmarks' shared physics timer)

SHIPPED = Path(__file__).resolve().parent.parent / "assets" / "checkpoints" / "touch_seed0"
SEEDS, TRIALS, DECODER_FIT = 3, 100, 600
DECODER_TEST = max(TRIALS, 50)
"""``reproduce --seeds 0 1 2`` and the ``results`` defaults (``--trials``, ``--decoder-fit``); a decoder scores its
fit on max(trials, 50) decision points (``information.decoder_baseline``)."""
RUN_TARGET_S, REPRODUCE_TARGET_S, CORES = 300, 1200, 2


def counted_steps(env: TactileGraspEnv) -> dict:
    """Control steps a default run and ``reproduce`` simulate (full episodes of ``env.schedule.total`` steps; PPO's
    steps are the episode's last ``total - idle_steps`` when ``TrainConfig.fold_idle_prefix``, the idle prefix
    simulated in the reset; a decoder's fitting and scoring episodes stop at the first recenter step; the evaluation
    plays each episode's idle prefix once for every run and scripted baseline of one env, ``results.scoring_tasks``)."""
    config, episode, idle = TrainConfig(), env.schedule.total, env.schedule.idle_steps
    rollout = config.n_envs * config.n_steps
    training = math.ceil(config.total_steps / rollout) * rollout
    if config.fold_idle_prefix:
        training = training * episode // (episode - idle)        # the steps the folded resets simulate too
    # a checkpoint (and its validation) at the first whole rollout past each multiple of checkpoint_every, and at
    # the end (the shipped runs: 51,200, 102,400 and 120,320)
    ppo_steps = math.ceil(config.total_steps / rollout) * rollout
    validations = len({min(math.ceil(k / rollout) * rollout, ppo_steps)
                       for k in range(config.checkpoint_every, ppo_steps, config.checkpoint_every)} | {ppo_steps})
    validation = validations * config.n_validation * len(config.objects) * episode
    run = training + validation
    objects = len(OBJECT_NAMES)
    decoders = [label for label in BASELINES if "decoder" in label]
    n_scripted = {"evaluation": len(BASELINES) - len(decoders), "test": len(TEST_BASELINES)}
    trials = {"evaluation": TRIALS, "test": REPRODUCE_TEST_TRIALS}
    # per split and object seed: the touch runs and the scripted baselines share a prefix; the no-touch runs another
    shared = sum(objects * trials[split] * (2 * idle + (2 * SEEDS + n_scripted[split]) * (episode - idle))
                 for split in trials)
    decoder = len(decoders) * ((DECODER_FIT + DECODER_TEST) * env.schedule.start("recenter")
                               + objects * TRIALS * episode)
    return {"one run (training + its validations)": run, "reproduce: 6 runs": 2 * SEEDS * run,
            "reproduce: the runs and the scripted baselines, on both seed sets": shared,
            "reproduce: the decoder baselines": decoder}


def mj_step_seconds(env: TactileGraspEnv, policy, episodes: int) -> float:
    """CPU seconds of the physics of one control step (``GraspPhysics.step``: ``frame_skip`` calls of ``mj_step``,
    the sensors in the last only), timed inside ``episodes`` seeded episodes of ``policy`` per object."""
    with PhysicsClock() as clock:
        for k, name in enumerate(OBJECT_NAMES):
            for i in range(episodes):
                rollout(env, policy, seeds.EXPERIMENTS + 900_000 + 1000 * k + i, {"object": name})
    return clock.seconds / clock.calls


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=4, help="episodes per object to replay (default: 4)")
    parser.add_argument("--repeats", type=int, default=3, help="replay rounds; the fastest is kept (default: 3)")
    args = parser.parse_args()
    if args.episodes < 1 or args.repeats < 1:
        parser.error(f"--episodes {args.episodes} --repeats {args.repeats} are invalid: allowed: integers >= 1")
    env = TactileGraspEnv(object="all", touch=True)
    policy = load_policy(SHIPPED, env)
    per_step = min(mj_step_seconds(env, policy, args.episodes) for _ in range(args.repeats))
    print(f"mj_step: {1e3 * per_step:.3f} ms of CPU per control step ({env.frame_skip} steps of "
          f"{env.model.opt.timestep * 1e3:g} ms), the best of {args.repeats} rounds of "
          f"{args.episodes * len(OBJECT_NAMES)} episodes of {SHIPPED.name}")
    counts = counted_steps(env)
    print(f"\n| work | control steps | mj_step alone, CPU min |\n|---|---|---|")
    for name, steps in counts.items():
        print(f"| {name} | {steps:,} | {steps * per_step / 60:.1f} |")
    run_floor = counts["one run (training + its validations)"] * per_step
    total = sum(v for k, v in counts.items() if k.startswith("reproduce")) * per_step
    print(f"\none run, one core each (two side by side): floor {run_floor / 60:.1f} min against the target "
          f"{RUN_TARGET_S / 60:.0f} min ({run_floor / RUN_TARGET_S:.2f} of it)")
    print(f"reproduce on {CORES} cores, perfectly shared: floor {total / CORES / 60:.1f} min against the target "
          f"{REPRODUCE_TARGET_S / 60:.0f} min ({total / CORES / REPRODUCE_TARGET_S:.2f} of it)")


if __name__ == "__main__":
    main()
