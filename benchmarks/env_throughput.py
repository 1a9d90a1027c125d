"""env.step throughput against the bare physics it wraps, measured side by side in one run.

    .venv/bin/python benchmarks/env_throughput.py [--episodes 30] [--repeats 3]

Bare physics = ``mj_step`` x frame_skip plus reading the three pads' sensors, on the same compiled model,
replaying *the same* episodes: the same start states and the same actuator controls that the env produced,
so both simulate the same contacts. The two are interleaved in ``repeats`` rounds and the best round of
each is kept, so a busy neighbour on the machine slows both alike. Prints the ratio (target: >= 0.80).
"""
import argparse
import time

import mujoco
import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial.grasp.env import TactileGraspEnv


def time_env(env, episodes, record=None):
    """Run seeded episodes with random actions; optionally record start states and controls."""
    rng = np.random.default_rng(0)
    steps, elapsed = 0, 0.0
    for episode in range(episodes):
        env.reset(seed=episode)
        base = env.unwrapped
        if record is not None:
            record.append((base.model, base.data.qpos.copy(), base.data.qvel.copy(), []))
        done = False
        while not done:
            action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            start = time.perf_counter()
            _, _, terminated, truncated, _ = env.step(action)
            elapsed += time.perf_counter() - start
            steps += 1
            done = terminated or truncated
            if record is not None:
                record[-1][3].append((base.data.ctrl.copy(), base.model.actuator_gainprm[:, 0].copy()))
    return steps / elapsed


def time_bare(env, record):
    readers, frame_skip = env.unwrapped.physics.readers, env.unwrapped.frame_skip
    steps, elapsed = 0, 0.0
    for model, qpos, qvel, controls in record:
        data = mujoco.MjData(model)
        data.qpos[:], data.qvel[:] = qpos, qvel
        for ctrl, gains in controls:
            start = time.perf_counter()
            data.ctrl[:] = ctrl
            model.actuator_gainprm[:, 0] = gains
            model.actuator_biasprm[:, 1] = np.where(model.actuator_biastype > 0, -gains, 0.0)
            mujoco.mj_step(model, data, nstep=frame_skip)
            for reader in readers:
                reader.read(data)
            elapsed += time.perf_counter() - start
            steps += 1
    return steps / elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    for touch in (True, False):
        env = TactileGraspEnv(object="sphere", touch=touch)
        record = []
        time_env(env, args.episodes, record)
        env_rates, bare_rates = [], []
        for _ in range(args.repeats):
            env_rates.append(time_env(env, args.episodes))
            bare_rates.append(time_bare(env, record))
        e, b = max(env_rates), max(bare_rates)
        print(f"touch={touch!s:5}  env.step {e:7.0f}/s  bare physics {b:7.0f}/s  ratio {e / b:.2f}")


if __name__ == "__main__":
    main()
