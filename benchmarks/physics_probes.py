"""Where the physics' time goes per object, and three levers that were measured and not kept.

    .venv/bin/python benchmarks/physics_probes.py [--sections objects,ccd,cache,batch] [--episodes 6]

- ``objects``: per object, CPU ms of the physics (``GraspPhysics.step``) per control step in episodes of the shipped
  touch policy (seed 0), the mean contacts, constraint rows and Newton iterations per substep, and MuJoCo's own timer
  shares of ``mj_step`` (``data.timer``: collision broad and narrow phase, making the constraints, the solver).
- ``ccd``: the ellipsoid is the one object without an analytic collider against the spherical taxels, so its contacts
  come from MuJoCo's convex collision (GJK/EPA, ``opt.ccd_iterations``, ``opt.ccd_tolerance``). For looser settings:
  the ellipsoid's physics per control step in the same episodes, and how far their contacts move from the
  default's on the same recorded states (``mj_forward`` on each state of those episodes; the distance and the point
  of every object contact, and contacts lost).
- ``cache``: the 8 training envs step one after the other, each with its own compiled scenes. Does that cost the
  physics its caches? Physics per control step stepping 1 env against 8 in turn.
- ``batch``: could evaluation batch the policy's calls over episodes? A learned policy's actions for a batch of
  observations against the same observations one at a time: equal bit for bit or not, and the cost per row.
Seeds from ``seeds.EXPERIMENTS`` + 9,200,000 (episodes) and + 9,300,000 (actions).
"""
import argparse
import time
from pathlib import Path

import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
import mujoco
from tactile_tutorial import seeds
from tactile_tutorial.learn.evaluation import load_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.grasp.physics import GraspPhysics

SHIPPED = Path(__file__).resolve().parent.parent / "assets" / "checkpoints" / "touch_seed0"
FIRST = seeds.EXPERIMENTS + 9_200_000
TIMERS = {"collision: broad phase": "COL_BROAD", "collision: narrow phase": "COL_NARROW",
          "making the constraints": "POS_MAKE", "kinematics and inertia": ("POS_KINEMATICS", "POS_INERTIA"),
          "constraint solver": "CONSTRAINT"}
CCD = [("default: 35 iterations, tolerance 1e-6", 35, 1e-6), ("tolerance 1e-5", 35, 1e-5),
       ("tolerance 1e-4", 35, 1e-4), ("20 iterations", 20, 1e-6), ("10 iterations", 10, 1e-6)]


class PhysicsClock:
    """CPU seconds spent in ``GraspPhysics.step`` (the control step's ``mj_step`` calls) inside a ``with`` block:
    ``seconds`` in all, ``calls`` control steps (``benchmarks/reproduce_floor.py`` times with it too)."""

    def __init__(self):
        self.seconds, self.calls = 0.0, 0

    def __enter__(self):
        self._step, clock = GraspPhysics.step, self
        step = self._step

        def timed(physics, n):
            start = time.process_time()
            step(physics, n)
            clock.seconds += time.process_time() - start
            clock.calls += 1

        GraspPhysics.step = timed
        return self

    def __exit__(self, *exc):
        GraspPhysics.step = self._step


def episodes(env, policy, obj: str, count: int, per_step=None) -> int:
    steps = 0
    for k in range(count):
        obs, _ = env.reset(seed=FIRST + k, options={"object": obj})
        done = False
        while not done:
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            steps, done = steps + 1, terminated or truncated
            if per_step is not None:
                per_step(env)
    return steps


def objects(env, policy, clock, count: int) -> None:
    print("\n| object | physics per control step (ms CPU) | contacts | constraint rows | Newton iterations | "
          + " | ".join(TIMERS) + " |")
    print("|---|---|---|---|---|" + "---|" * len(TIMERS))
    for obj in OBJECT_NAMES:
        seen = {"ncon": [], "nefc": [], "iter": []}

        def record(e):
            d = e.unwrapped.data
            seen["ncon"].append(d.ncon), seen["nefc"].append(d.nefc), seen["iter"].append(d.solver_niter[0])

        env.reset(seed=FIRST, options={"object": obj})
        d = env.unwrapped.data
        for t in range(len(d.timer)):
            d.timer[t].duration, d.timer[t].number = 0.0, 0
        clock.seconds = 0.0
        steps = episodes(env, policy, obj, count, record)
        total = d.timer[int(mujoco.mjtTimer.mjTIMER_STEP)].duration

        def share(names):
            names = (names,) if isinstance(names, str) else names
            return sum(d.timer[int(getattr(mujoco.mjtTimer, "mjTIMER_" + n))].duration for n in names) / total

        print(f"| {obj} | {1e3 * clock.seconds / steps:.3f} | {np.mean(seen['ncon']):.1f} | "
              f"{np.mean(seen['nefc']):.1f} | {np.mean(seen['iter']):.2f} | "
              + " | ".join(f"{100 * share(n):.0f} %" for n in TIMERS.values()) + " |")


def ccd(env, policy, clock, count: int) -> None:
    env.reset(seed=FIRST, options={"object": "ellipsoid"})
    physics = env.unwrapped.physics
    model, data = physics.model, physics.data
    body = model.body("object").id
    states = []
    episodes(env, policy, "ellipsoid", count, lambda e: states.append(e.unwrapped.physics.get_state()))

    def contacts():
        found = []
        for state in states:
            physics.set_state(state)
            mujoco.mj_forward(model, data)
            found.append({(c.geom1, c.geom2): (c.dist, c.pos.copy()) for c in data.contact[:data.ncon]
                          if body in (model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2])})
        return found

    default = None
    print("\n| ellipsoid, CCD setting | physics per control step (ms CPU) | ratio | object contacts compared | lost | "
          "distance moved, 99th percentile / largest (um) | point moved, largest (um) |")
    print("|---|---|---|---|---|---|---|")
    first_ms = None
    for label, iterations, tolerance in CCD:
        model.opt.ccd_iterations, model.opt.ccd_tolerance = iterations, tolerance
        clock.seconds = 0.0
        steps = episodes(env, policy, "ellipsoid", count)
        ms = 1e3 * clock.seconds / steps
        first_ms = first_ms or ms
        found = contacts()
        if default is None:
            default = found
            print(f"| {label} | {ms:.3f} | 1.00 | {sum(map(len, found))} | – | – | – |")
            continue
        moved, point, lost = [], [], 0
        for ref, alt in zip(default, found):
            for key, (dist, pos) in ref.items():
                if key not in alt:
                    lost += 1
                    continue
                moved.append(abs(alt[key][0] - dist)), point.append(np.linalg.norm(alt[key][1] - pos))
        print(f"| {label} | {ms:.3f} | {first_ms / ms:.2f} | {len(moved)} | {lost} | "
              f"{1e6 * np.percentile(moved, 99):.1f} / {1e6 * max(moved):.1f} | {1e6 * max(point):.0f} |")
    model.opt.ccd_iterations, model.opt.ccd_tolerance = CCD[0][1], CCD[0][2]


def cache(clock, rounds: int = 3, steps: int = 36 * 24) -> None:
    rng = np.random.default_rng(seeds.EXPERIMENTS + 9_300_000)
    print("\n| envs stepped in turn | physics per control step (ms CPU), best of 3 rounds |")
    print("|---|---|")
    for n in (1, 8):
        envs = [TactileGraspEnv(object="all") for _ in range(n)]
        for k, e in enumerate(envs):
            e.reset(seed=FIRST + k)
        best = np.inf
        for _ in range(rounds):
            clock.seconds = 0.0
            for k in range(steps):
                e = envs[k % n]
                _, _, terminated, truncated, _ = e.step(rng.uniform(-0.4, 0.4, 10))
                if terminated or truncated:
                    e.reset(seed=int(rng.integers(FIRST, FIRST + 10**6)))
            best = min(best, 1e3 * clock.seconds / steps)
        print(f"| {n} | {best:.3f} |")


def batch(env, policy) -> None:
    import torch

    torch.set_num_threads(1)
    obs, _ = env.reset(seed=FIRST, options={"object": "sphere"})
    seen, done = [obs], False
    while not done:
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        seen.append(obs)
        done = terminated or truncated
    rng = np.random.default_rng(seeds.EXPERIMENTS + 9_300_001)
    rows = np.concatenate([np.array(seen) + rng.normal(0, 0.01, (len(seen), len(obs))) for _ in range(10)]
                          ).astype(np.float32)
    one = np.array([policy(row) for row in rows])
    start = time.process_time()
    for row in rows:
        policy(row)
    single = (time.process_time() - start) / len(rows)
    print("\n| batch of | actions equal to one at a time, bit for bit | entries that differ | largest difference | "
          "CPU per row (us) |")
    print("|---|---|---|---|---|")
    print(f"| 1 | yes | 0 | 0 | {1e6 * single:.0f} |")
    for size in (2, 8, 32):
        start = time.process_time()
        batched = np.concatenate([policy(rows[k:k + size]) for k in range(0, len(rows), size)])
        per_row = (time.process_time() - start) / len(rows)
        differ = int((batched != one).sum())
        print(f"| {size} | {'yes' if differ == 0 else 'no'} | {differ} of {one.size} | "
              f"{np.abs(batched - one).max():.1e} | {1e6 * per_row:.0f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sections", default="objects,ccd,cache,batch",
                        help="comma-separated, from objects, ccd, cache, batch (default: all)")
    parser.add_argument("--episodes", type=int, default=6, help="episodes per object (default: 6)")
    args = parser.parse_args()
    sections = args.sections.split(",")
    unknown = sorted(set(sections) - {"objects", "ccd", "cache", "batch"})
    if unknown or args.episodes < 1:
        parser.error(f"--sections={args.sections!r} / --episodes={args.episodes} is invalid: allowed: sections from "
                     "objects, ccd, cache, batch; episodes >= 1")
    env = TactileGraspEnv(object="all")
    policy = load_policy(SHIPPED, env)
    with PhysicsClock() as clock:
        if "objects" in sections:
            objects(env, policy, clock, args.episodes)
        if "ccd" in sections:
            ccd(env, policy, clock, args.episodes)
        if "cache" in sections:
            cache(clock)
    if "batch" in sections:
        batch(env, policy)


if __name__ == "__main__":
    main()
