"""Where a training step's time goes, and which levers make it cheaper (issue 12). Measurement only: no default of
the library changes; every lever is applied here, to the compiled models of envs built with the defaults (or, for
the two env-code levers, to the env instances).

    .venv/bin/python benchmarks/train_speed.py [--steps 16384] [--episodes 20] [--trust-episodes 4] [--rounds 1]
                                               [--ppo-steps 8192] [--ppo-rounds 2] [--ppo-alternatives]
                                               [--sections breakdown,levers,sb3,batched,ppo]

About 5-7 minutes with the defaults on the shared 2-core machine (more while other work runs). For tighter ratios:
``--rounds 3`` (levers: best of 3 rounds per episode) and ``--ppo-rounds 3 --ppo-steps 16384``; ``--sections``
runs only some sections (sb3 needs breakdown's run and runs it). Prints Markdown.

1. **breakdown**: one instrumented ``training.train`` of the touch arm (the default ``TrainConfig``, ``--steps``
   steps, no validation), CPU time (``time.process_time``) split by wrapping the functions that do the work, each
   counted *exclusive* of what it calls: ``mj_step`` (``GraspPhysics.step``), further split by MuJoCo's own
   timers (``data.timer``, which MuJoCo 4 fills without any callback; they are wall-clock, so they only give the
   *shares* inside ``mj_step``), the sensor reads (``GraspPhysics.pad_forces``), the env's Python
   (``TactileGraspEnv.step``/``reset``), Monitor + ``DummyVecEnv``, ``VecNormalize``, the policy's forward pass,
   the rollout buffer, SB3's rollout loop and callbacks, PPO's update and the checkpoint write. Then one validation
   as ``training.validate`` runs it at every checkpoint (25 episodes x 4 objects), timed the same way, both
   projected onto a default run (250k steps: 62 updates, 5 validations); and a cProfile of the env's Python.
2. **levers**: each lever in an env of its own (``object="all"``), run side by side episode by episode (the order
   rotated every episode), ``--rounds`` times; a lever's speed is the default's CPU time of ``env.step`` over the
   lever's, summed over the episodes (best round per episode). The timestep is not an env argument: it is written
   into ``model.opt.timestep`` of *every* object scene of the lever's env after it is built, with ``frame_skip``
   chosen so that a control step stays 40 ms. Contact-bit levers rewrite the compiled models' masks (and each
   body's OR of them, which MuJoCo's broad phase reads). Two levers prototype library code changes that give the
   same numbers: ``CachedSchedule`` (the env's phase lookups memoized) and the touch sensors computed only in the
   last substep of a control step. Per lever: the oracle's success per object, the trusting grasp's (the task's
   floor), and the pads' readings against the default's (probe force and held touch, lift force, taxel travel and
   penetration); for the contact-bit levers, the geom pairs that can collide and those that reach the narrow phase.
3. **sb3**: per-run CPU estimates for rollout length, epochs, batch, number of envs and validation frequency and size,
   from measured unit costs (gradient step per batch size, policy forward per batch size) and the breakdown.
4. **batched**: ``mujoco.rollout`` stepping 8 envs' scenes one control step (``frame_skip`` substeps) at a time,
   against the loop of ``mj_step`` calls that ``DummyVecEnv`` makes, with the final states compared.
5. **ppo**: PPO timesteps per second (``PPO.learn``'s CPU and wall time) at 2 ms x 20 (every run before issue 12)
   against ``RECOMMENDED``, the 4 ms default (``--ppo-alternatives``: also 4.44 ms and 5 ms), ``training.train``
   with the lever applied to every training env, arms alternating over the rounds.

Since this benchmark was written, the library does the two code levers itself (``PhaseSchedule`` precomputes its
lookups; ``GraspPhysics.step`` computes the sensors in the last substep only), so their rows now measure a no-op
against a default that already has them, and the timestep is ``HandConfig(timestep=...)`` (the env's
``frame_skip`` follows it); the levers here still write the timestep into the compiled models themselves, so
the reference row is still 2 ms x 20 although the library's default is 4 ms x 10 since issue 12.

Seeds (``tactile_tutorial.seeds.EXPERIMENTS`` on; never the test seeds): the instrumented run's training envs
7,100,000 + i, its validation 7,200,000 (object k's shifted by ``VALIDATION_STAGGER``), lever episodes
7,300,000 + 1000 k + j for object k (the narrow-phase census 7,300,500 + 1000 k), the PPO comparison's training
envs 7,400,000 + 1000 r + i in round r, the env-Python profile 7,500,000 on.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import math
import tempfile
import time
import types
from collections import defaultdict
from dataclasses import dataclass

import gymnasium as gym
import mujoco
import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial.learn import checkpoints, training
from tactile_tutorial import seeds
from tactile_tutorial.grasp.baselines import oracle_policy, planned_pose_policy
from tactile_tutorial.touch.contacts import affinity_allows
from tactile_tutorial.learn.evaluation import LearnedPolicy
from tactile_tutorial.grasp.hand import HandConfig, geom_class
from tactile_tutorial.grasp.env import TactileGraspEnv, control_substeps
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.grasp.physics import GraspPhysics
from tactile_tutorial.grasp.rollout import rollout
from tactile_tutorial.grasp.schedule import PhaseSchedule

SEED_TRAIN = seeds.EXPERIMENTS + 100_000
SEED_VALIDATION = seeds.EXPERIMENTS + 200_000
SEED_LEVERS = seeds.EXPERIMENTS + 300_000
SEED_PPO = seeds.EXPERIMENTS + 400_000
SEED_PROFILE = seeds.EXPERIMENTS + 500_000
CONTROL_PERIOD = 0.040
"""seconds per env step today (2 ms x 20): every timestep lever keeps it."""
DEFAULT_STEPS = 250_000
"""a shipped run's budget (``TrainConfig.total_steps``)."""


# ------------------------------------------------------------------------------------------------ profiling
class Profiler:
    """CPU time per label, each exclusive of the labelled calls it makes (a stack of running labels)."""

    def __init__(self):
        self.exclusive, self.calls, self.stack, self.last = defaultdict(float), defaultdict(int), [], 0.0

    def enter(self, label):
        now = time.process_time()
        if self.stack:
            self.exclusive[self.stack[-1]] += now - self.last
        self.stack.append(label)
        self.calls[label] += 1
        self.last = now

    def leave(self):
        now = time.process_time()
        self.exclusive[self.stack.pop()] += now - self.last
        self.last = now

    def wrap(self, label):
        def make(fn):
            @functools.wraps(fn)
            def wrapped(*args, **kwargs):
                self.enter(label)
                try:
                    return fn(*args, **kwargs)
                finally:
                    self.leave()
            return wrapped
        return make


@contextlib.contextmanager
def patched(targets):
    """Replace ``owner.name`` by ``make(original)`` for each (owner, name, make); restore on exit."""
    saved = []
    try:
        for owner, name, make in targets:
            saved.append((owner, name, name in vars(owner), vars(owner).get(name)))
            setattr(owner, name, make(getattr(owner, name)))
        yield
    finally:
        for owner, name, had, old in reversed(saved):
            if had:
                setattr(owner, name, old)
            else:
                delattr(owner, name)


TIMER = mujoco.mjtTimer
MJ_PARTS = [  # (label, timers added, timers subtracted): shares of MuJoCo's own STEP timer
    ("collision: broad phase", ["mjTIMER_COL_BROAD"], []),
    ("collision: narrow phase", ["mjTIMER_COL_NARROW"], []),
    ("collision: rest (mid phase, contact setup)", ["mjTIMER_POS_COLLISION"],
     ["mjTIMER_COL_BROAD", "mjTIMER_COL_NARROW"]),
    ("kinematics, inertia, factor M", ["mjTIMER_POS_KINEMATICS", "mjTIMER_POS_INERTIA"], []),
    ("making the constraints (efc_*, projection)", ["mjTIMER_POS_MAKE", "mjTIMER_POS_PROJECT"], []),
    ("rest of the position stage", ["mjTIMER_POSITION"], ["mjTIMER_POS_KINEMATICS", "mjTIMER_POS_INERTIA",
                                                         "mjTIMER_POS_COLLISION", "mjTIMER_POS_MAKE",
                                                         "mjTIMER_POS_PROJECT"]),
    ("velocity stage (passive forces, bias)", ["mjTIMER_VELOCITY"], []),
    ("actuation", ["mjTIMER_ACTUATION"], []),
    ("constraint solver (Newton)", ["mjTIMER_CONSTRAINT"], []),
    ("rest of forward (acceleration, sensors)", ["mjTIMER_FORWARD"], ["mjTIMER_POSITION", "mjTIMER_VELOCITY",
                                                                     "mjTIMER_ACTUATION", "mjTIMER_CONSTRAINT"]),
    ("integrator (Euler)", ["mjTIMER_ADVANCE"], []),
    ("rest of mj_step (checks)", ["mjTIMER_STEP"], ["mjTIMER_FORWARD", "mjTIMER_ADVANCE"]),
]


class MjTimers:
    """Sums ``data.timer`` durations over every scene; ``mj_resetData`` clears them, so scenes are harvested just
    before each reset and once at the end. (A reset's own ``mj_forward``, 1 in 720 substeps, is counted too.)"""

    def __init__(self):
        self.total, self.scenes = defaultdict(float), []

    def harvest(self, data):
        for name in TIMER.__members__:
            if name != "mjNTIMER":
                self.total[name] += data.timer[getattr(TIMER, name)].duration

    def finish(self):
        for scene in self.scenes:
            self.harvest(scene.data)
        self.scenes = []

    def shares(self):
        step = self.total["mjTIMER_STEP"]
        return [(label, (sum(self.total[a] for a in add) - sum(self.total[s] for s in sub)) / step)
                for label, add, sub in MJ_PARTS]


def env_targets(prof, timers):
    def register(original):
        def init(self, *args, **kwargs):
            original(self, *args, **kwargs)
            timers.scenes.append(self)
        return init

    def harvest_first(original):
        def reset(self, *args, **kwargs):
            timers.harvest(self.data)
            return original(self, *args, **kwargs)
        return reset

    return [(GraspPhysics, "__init__", register), (GraspPhysics, "reset", harvest_first),
            (GraspPhysics, "step", prof.wrap("mj_step")), (GraspPhysics, "pad_forces", prof.wrap("sensor reads")),
            (TactileGraspEnv, "step", prof.wrap("env step (Python)")),
            (TactileGraspEnv, "reset", prof.wrap("env reset")),
            (TactileGraspEnv, "__init__", prof.wrap("env construction (4 scenes compiled)"))]


def sb3_modules():
    import stable_baselines3 as sb3
    from stable_baselines3.common.buffers import RolloutBuffer
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    return sb3, RolloutBuffer, ActorCriticPolicy, DummyVecEnv, VecNormalize


def seeds_with(**changes):
    """``tactile_tutorial.seeds`` with some ranges moved (``training`` reads ``seeds.TRAINING``/``VALIDATION``)."""
    return types.SimpleNamespace(**{**{k: getattr(seeds, k) for k in dir(seeds) if k.isupper()}, **changes})


# ------------------------------------------------------------------------------------------------ 1. breakdown
ROWS = [  # (label in the profile, row title)
    ("mj_step", None),
    ("sensor reads", "tactile sensor reads (Python: sensordata -> images)"),
    ("env step (Python)", "the env's Python in step (targets, reward, observation, info)"),
    ("env reset", "env reset (incl. its mj_forward)"),
    ("VecEnv + Monitor", "Monitor + DummyVecEnv"),
    ("VecNormalize", "VecNormalize (reward)"),
    ("policy forward", "policy forward (batch of 8)"),
    ("rollout buffer", "rollout buffer (add, returns and advantages)"),
    ("SB3 rollout loop", "SB3 rollout loop and callbacks (EpisodeLog)"),
    ("PPO update", "PPO update (8 epochs x 8 batches of 512)"),
    ("checkpoint write", "checkpoint write"),
    ("env construction (4 scenes compiled)", "env construction (8 envs x 4 scenes compiled)"),
    ("other", "rest of train() (SB3 setup, logging)"),
]


def breakdown(steps):
    sb3, RolloutBuffer, ActorCriticPolicy, DummyVecEnv, VecNormalize = sb3_modules()
    config = training.TrainConfig(touch=True, seed=0, total_steps=steps, n_validation=0)
    prof, timers = Profiler(), MjTimers()
    targets = env_targets(prof, timers) + [
        (DummyVecEnv, "step_wait", prof.wrap("VecEnv + Monitor")),
        (DummyVecEnv, "reset", prof.wrap("VecEnv + Monitor")),
        (VecNormalize, "step_wait", prof.wrap("VecNormalize")),
        (ActorCriticPolicy, "forward", prof.wrap("policy forward")),
        (RolloutBuffer, "add", prof.wrap("rollout buffer")),
        (RolloutBuffer, "compute_returns_and_advantage", prof.wrap("rollout buffer")),
        (sb3.PPO, "collect_rollouts", prof.wrap("SB3 rollout loop")), (sb3.PPO, "train", prof.wrap("PPO update")),
        (checkpoints, "write", prof.wrap("checkpoint write")), (training, "train", prof.wrap("other")),
        (training, "seeds", lambda _: seeds_with(TRAINING=SEED_TRAIN))]
    with tempfile.TemporaryDirectory() as out, patched(targets):
        wall = time.perf_counter()
        model = training.train(config, out, progress_bar=False)
        wall = time.perf_counter() - wall
    timers.finish()
    run = dict(prof=prof, shares=timers.shares(), steps=int(model.num_timesteps), wall=wall,
               updates=prof.calls["PPO update"], model=model, config=config)
    # one validation, as every checkpoint of a default run makes it (training.validate, its own env)
    vprof, vtimers = Profiler(), MjTimers()
    full = dataclasses.replace(config, n_validation=training.TrainConfig().n_validation)
    vtargets = env_targets(vprof, vtimers) + [
        (LearnedPolicy, "__call__", vprof.wrap("policy forward")), (training, "validate", vprof.wrap("other")),
        (training, "seeds", lambda _: seeds_with(VALIDATION=SEED_VALIDATION))]
    with patched(vtargets):
        wall = time.perf_counter()
        training.validate(LearnedPolicy(model.policy), full)
        vwall = time.perf_counter() - wall
    vtimers.finish()
    run.update(vprof=vprof, vwall=vwall, vsteps=vprof.calls["env step (Python)"], vepisodes=vprof.calls["env reset"])
    return run


def print_breakdown(run):
    prof, steps, shares = run["prof"], run["steps"], run["shares"]
    total = sum(prof.exclusive.values())
    per_run = DEFAULT_STEPS_ROUNDED / steps
    updates_default = DEFAULT_STEPS_ROUNDED // 4096
    vprof = run["vprof"]
    vtotal = sum(vprof.exclusive.values())
    n_val = validations(DEFAULT_STEPS_ROUNDED, 4096, training.TrainConfig().checkpoint_every)
    print(f"## 1. Where a training step's time goes\n\nOne `training.train` of the touch arm, default `TrainConfig` "
          f"but {steps:,} steps ({run['updates']} updates) and no validation: {total:.1f} s CPU, {run['wall']:.1f} s "
          f"wall. CPU seconds per component, each exclusive of the components it calls; the `mj_step` rows split "
          f"its CPU time by MuJoCo's own timers. \"Default run\" projects onto {DEFAULT_STEPS_ROUNDED:,} steps: "
          f"per-step rows x {per_run:.1f}, the update x {updates_default}/{run['updates']}, the checkpoint x "
          f"{n_val}, and {n_val} validations (below).\n")
    print("| component | CPU s | share | ms per env step | default run, CPU s |\n|---|---|---|---|---|")
    fixed = {"checkpoint write": n_val / max(prof.calls["checkpoint write"], 1),
             "env construction (4 scenes compiled)": 1.0, "other": 1.0,
             "PPO update": updates_default / run["updates"]}
    projected_total = 0.0
    for label, title in ROWS:
        seconds = prof.exclusive.get(label, 0.0)
        scale = fixed.get(label, per_run)
        projected_total += seconds * scale
        if label == "mj_step":
            hand = HandConfig()
            print(f"| **mj_step** ({control_substeps(hand.timestep)} substeps of {1e3 * hand.timestep:g} ms) | **{seconds:.2f}** | **{seconds / total:.1%}** | "
                  f"**{1e3 * seconds / steps:.3f}** | **{seconds * scale:.0f}** |")
            for part, share in shares:
                s = seconds * share
                print(f"| &nbsp;&nbsp;{part} | {s:.2f} | {s / total:.1%} | {1e3 * s / steps:.3f} | {s * scale:.0f} |")
        else:
            print(f"| {title} | {seconds:.2f} | {seconds / total:.1%} | {1e3 * seconds / steps:.3f} | "
                  f"{seconds * scale:.0f} |")
    vsec = vtotal * n_val
    projected_total += vsec
    print(f"| validation ({n_val} x {run['vepisodes']} episodes, below) | – | – | – | {vsec:.0f} |")
    print(f"| **total** | **{total:.1f}** | 100 % | **{1e3 * total / steps:.3f}** | **{projected_total:.0f}** |")
    print(f"\nTraining throughput: {steps / total:.0f} env steps per CPU second ({steps / run['wall']:.0f} per wall "
          f"second). A default run would take {projected_total:.0f} CPU s ({projected_total / 60:.1f} min) on one free "
          f"core.\n")
    print(f"One validation (`training.validate`, {run['vepisodes']} episodes, {run['vsteps']} env steps, one env, "
          f"policy on one observation at a time): {vtotal:.1f} s CPU ({run['vwall']:.1f} s wall), "
          f"{1e3 * vtotal / run['vsteps']:.2f} ms per env step.\n")
    print("| validation component | CPU s | share |\n|---|---|---|")
    for label in ("mj_step", "sensor reads", "env step (Python)", "env reset", "policy forward",
                  "env construction (4 scenes compiled)", "other"):
        s = vprof.exclusive.get(label, 0.0)
        title = {"policy forward": "policy action (`LearnedPolicy.__call__`, batch of 1)",
                 "other": "rollout loop, success_rates"}.get(label, label)
        print(f"| {title} | {s:.2f} | {s / vtotal:.1%} |")
    print()
    env_python_profile()


def env_python_profile(episodes=24):
    """cProfile of ``env.step`` on the training objects with training-like actions (Gaussian, std 0.37, the initial
    policy's), its own time grouped by module: where the env's Python goes (cProfile inflates Python against C, so
    the shares are of the Python part only)."""
    import cProfile
    import pstats
    config = training.TrainConfig()
    env = TactileGraspEnv(object=list(config.objects), noise_scale=config.train_noise_scale)
    rng, std = np.random.default_rng(SEED_PROFILE), np.exp(config.log_std_init)

    def policy(obs, task):
        return np.clip(rng.normal(0.0, std, task.action_space.shape), -1, 1)
    for k in range(3):
        rollout(env, policy, SEED_PROFILE + k)
    profile = cProfile.Profile()
    profile.enable()
    steps = sum(rollout(env, policy, SEED_PROFILE + 100 + k)["steps"] for k in range(episodes))
    profile.disable()
    groups, top = defaultdict(float), defaultdict(list)
    for (filename, line, name), (_, _, tottime, _, _) in pstats.Stats(profile).stats.items():
        if name in ("mj_step", "<built-in method mujoco._functions.mj_step>") or "mj_step" in name:
            continue
        if "tactile_tutorial" in filename:
            group = "tactile_tutorial/" + filename.split("tactile_tutorial/")[-1]
        elif "numpy" in filename or "numpy" in name:
            group = "numpy (Python and C)"
        elif "gymnasium" in filename:
            group = "gymnasium"
        elif filename == "~":
            group = "builtins and C methods (getattr, sum, ...)"
        else:
            group = "other"
        if "rollout.py" in filename or filename == __file__:
            continue  # the harness, not the env
        groups[group] += tottime
        top[group].append((tottime, f"{name}:{line}" if filename != "~" else name))
    total = sum(groups.values())
    print(f"The env's Python by module (cProfile of {episodes} episodes, {steps} steps, training-like actions; own "
          f"time, `mj_step` left out; {1e3 * total / steps:.3f} ms per step under the profiler):\n")
    print("| module | share | heaviest functions (own time) |\n|---|---|---|")
    for group, seconds in sorted(groups.items(), key=lambda kv: -kv[1])[:9]:
        heavy = ", ".join(f"`{n}` {t / total:.0%}" for t, n in sorted(top[group], reverse=True)[:3])
        print(f"| {group} | {seconds / total:.0%} | {heavy} |")
    print()


def validations(total_steps, rollout, every):
    """Checkpoints (each one validation) of a run, as ``training.train`` takes them: at the start of the rollout
    after a multiple of ``every`` was passed, and one at the end."""
    last, count = 0, 0
    for done in range(rollout, total_steps + rollout, rollout):
        if done >= total_steps:
            return count + (done > last)
        if done // every > last // every:
            last, count = done, count + 1
    return count


DEFAULT_STEPS_ROUNDED = math.ceil(DEFAULT_STEPS / 4096) * 4096


# ------------------------------------------------------------------------------------------------ 2. levers
INTEGRATORS = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}
SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG, "pgs": mujoco.mjtSolver.mjSOL_PGS}
JACOBIANS = {"sparse": mujoco.mjtJacobian.mjJAC_SPARSE, "dense": mujoco.mjtJacobian.mjJAC_DENSE}


@dataclass(frozen=True)
class Lever:
    name: str
    timestep: float = 0.002
    integrator: str = "euler"
    solver: str = "newton"
    jacobian: str = "sparse"
    """the scenes are compiled sparse (``pads.configure_for_taxels``); "dense" is MuJoCo's other layout."""
    iterations: int | None = None
    ls_iterations: int | None = None
    tolerance: float | None = None
    disable: tuple[str, ...] = ()
    """``mjtDisableBit`` names without the prefix: "WARMSTART", "MIDPHASE", "ISLAND", "REFSAFE"."""
    bits: tuple[str, ...] = ()
    """contact-bit rewrites (``BITS``)."""
    cached_schedule: bool = False
    """the env's Python: its ``PhaseSchedule`` lookups memoized (``CachedSchedule``; the same answers)."""
    sensors_last: bool = False
    """MuJoCo computes the 45 touch sensors only in the last substep of a control step (``mjDSBL_SENSOR`` on
    for the others): the env reads them only then, so the readings and the physics are the same."""

    @property
    def frame_skip(self) -> int:
        return int(round(CONTROL_PERIOD / self.timestep))


def lever_bits_within_pad(model, taxels_by_pad):
    """Taxels of one pad never meet (parallel slide joints 4.5 mm apart): pad k's taxels get contype 1 << (2 + k)
    and conaffinity 1 | the other pads' bits, so they still meet the object (1/3), the table (3/3) and the other
    pads' taxels, and not their own pad's."""
    pads = list(taxels_by_pad)
    for k, pad in enumerate(pads):
        others = sum(1 << (2 + j) for j in range(len(pads)) if j != k)
        for g in taxels_by_pad[pad]:
            model.geom_contype[g], model.geom_conaffinity[g] = 1 << (2 + k), 1 | others


def lever_bits_table(contype, conaffinity):
    def rewrite(model, taxels_by_pad):
        table = model.geom("table").id
        model.geom_contype[table], model.geom_conaffinity[table] = contype, conaffinity
    return rewrite


def lever_bits_notebook02(model, taxels_by_pad):
    """Notebook 02's scheme: taxels 2/0, links 1/1 (object 1/3 and table 3/3 unchanged)."""
    for g in range(model.ngeom):
        name = model.geom(g).name
        if "_taxel_" in name:
            model.geom_contype[g], model.geom_conaffinity[g] = 2, 0
        elif name == "palm" or name.endswith("_link"):
            model.geom_contype[g], model.geom_conaffinity[g] = 1, 1


BITS = {"within-pad": lever_bits_within_pad,
        "table-no-taxels": lever_bits_table(2, 2),   # meets the object (1/3) and the links (2/0), not taxels (1/1)
        "table-object-only": lever_bits_table(2, 0),  # meets only the object (its conaffinity 3 has bit 2)
        "notebook02": lever_bits_notebook02}


def taxel_geoms_by_pad(model):
    pads = defaultdict(list)
    for g in range(model.ngeom):
        name = model.geom(g).name
        if "_taxel_" in name:
            pads[name.split("_taxel_")[0]].append(g)
    return dict(pads)


def refresh_body_bits(model):
    for body in range(model.nbody):
        mine = model.geom_bodyid == body
        model.body_contype[body] = np.bitwise_or.reduce(model.geom_contype[mine], initial=0)
        model.body_conaffinity[body] = np.bitwise_or.reduce(model.geom_conaffinity[mine], initial=0)


def apply_lever(model, lever: Lever):
    opt = model.opt
    opt.timestep = lever.timestep
    opt.integrator = INTEGRATORS[lever.integrator]
    opt.solver = SOLVERS[lever.solver]
    opt.jacobian = JACOBIANS[lever.jacobian]
    for name in ("iterations", "ls_iterations", "tolerance"):
        if getattr(lever, name) is not None:
            setattr(opt, name, getattr(lever, name))
    for flag in lever.disable:
        opt.disableflags |= getattr(mujoco.mjtDisableBit, f"mjDSBL_{flag}")
    if lever.bits:
        pads = taxel_geoms_by_pad(model)
        for bits in lever.bits:
            BITS[bits](model, pads)
        refresh_body_bits(model)


class CachedSchedule(PhaseSchedule):
    """``PhaseSchedule`` with its lookups memoized: the env asks ``phase_at``, ``start``, ``end`` and ``total`` about
    50 times a step, and each call rebuilds the ``lengths`` dict (a quarter of the env's Python, section 1). A
    prototype of a library change, measured here: the answers are the same."""

    total = property(functools.lru_cache(maxsize=None)(PhaseSchedule.total.fget))
    start = functools.lru_cache(maxsize=None)(PhaseSchedule.start)
    end = functools.lru_cache(maxsize=None)(PhaseSchedule.end)
    phase_at = functools.lru_cache(maxsize=None)(PhaseSchedule.phase_at)
    progress = functools.lru_cache(maxsize=None)(PhaseSchedule.progress)
    acts = functools.lru_cache(maxsize=None)(PhaseSchedule.acts)


def sensors_in_last_substep(scene):
    """``scene.step(n)``: n - 1 substeps without sensors, then one with them (an instance attribute)."""
    model, data, flag = scene.model, scene.data, int(mujoco.mjtDisableBit.mjDSBL_SENSOR)

    def step(n):
        if n > 1:
            model.opt.disableflags |= flag
            try:
                mujoco.mj_step(model, data, nstep=n - 1)
            finally:
                model.opt.disableflags &= ~flag
        mujoco.mj_step(model, data)
    scene.step = step


def apply_to_env(env, lever: Lever):
    """Write the lever into every object scene of ``env`` (built with ``frame_skip=lever.frame_skip``)."""
    for name in env.objects:
        env.reset(seed=SEED_LEVERS, options={"object": name})
        apply_lever(env.model, lever)
        if lever.sensors_last:
            sensors_in_last_substep(env.physics)
    if lever.cached_schedule:
        env.schedule = CachedSchedule(**{f.name: getattr(env.schedule, f.name)
                                         for f in dataclasses.fields(PhaseSchedule)})
    return env


def lever_env(lever: Lever, objects="all", **kwargs):
    """An env built with the defaults (but ``frame_skip``), the lever written into every object scene."""
    return apply_to_env(TactileGraspEnv(object=objects, frame_skip=lever.frame_skip, **kwargs), lever)



def candidate_pairs(model):
    """Geom pairs past MuJoCo's static filters (not one welded body, not parent and child, bits allow), by class;
    taxel-taxel split into one pad / two pads."""
    weld = model.body_weldid[model.geom_bodyid]
    weld_parent = model.body_weldid[model.body_parentid[weld]]
    counts = defaultdict(int)
    for g1 in range(model.ngeom):
        for g2 in range(g1 + 1, model.ngeom):
            w1, w2 = weld[g1], weld[g2]
            if w1 == w2 or (w1 and w2 and (w1 == weld_parent[g2] or w2 == weld_parent[g1])):
                continue
            if affinity_allows(int(model.geom_contype[g1]), int(model.geom_conaffinity[g1]),
                               int(model.geom_contype[g2]), int(model.geom_conaffinity[g2])):
                key = "-".join(sorted((geom_class(model, g1), geom_class(model, g2))))
                if key == "taxel-taxel":
                    same = model.geom(g1).name.split("_taxel_")[0] == model.geom(g2).name.split("_taxel_")[0]
                    key += " (one pad)" if same else " (two pads)"
                counts[key] += 1
    return dict(counts)


class Measured(gym.Wrapper):
    """Times ``env.step`` (process time) and reads the pads after each step, outside the timed part."""

    def reset(self, **kwargs):
        self.cpu, self.lift_forces, self.probe = 0.0, [], None
        self.travel, self.penetration, self.probe_travel, self.probe_penetration = 0.0, 0.0, 0.0, 0.0
        return self.env.reset(**kwargs)

    def step(self, action):
        start = time.process_time()
        out = self.env.step(action)
        self.cpu += time.process_time() - start
        env = self.env.unwrapped
        m, d = env.model, env.data
        taxel_qpos, taxel_geom = taxel_indices(m)
        forces = env.pad_forces()
        phase = out[4]["phase"]
        travel, penetration = -d.qpos[taxel_qpos].min(), 0.0
        if d.ncon:
            touching = taxel_geom[d.contact.geom[:d.ncon]].any(axis=1)
            if touching.any():
                penetration = -d.contact.dist[:d.ncon][touching].min()
        self.travel, self.penetration = max(self.travel, travel), max(self.penetration, penetration)
        if phase == "probe":
            self.probe_travel = max(self.probe_travel, travel)
            self.probe_penetration = max(self.probe_penetration, penetration)
            if env.elapsed_steps == env.schedule.end("probe"):
                self.probe = forces.copy()   # what the observation holds
        if phase == "lift":
            self.lift_forces.append(forces.sum())
        return out


_TAXELS = {}


def taxel_indices(model):
    """(qpos addresses of the taxels' slide joints, a mask of the taxel geoms), cached per model."""
    if id(model) not in _TAXELS:
        qpos = np.array([model.jnt_qposadr[j] for j in range(model.njnt) if model.joint(j).name.endswith("_slide")])
        geom = np.array(["_taxel_" in model.geom(g).name for g in range(model.ngeom)])
        _TAXELS[id(model)] = (model, qpos, geom)  # the model is kept alive, so its id is not reused
    return _TAXELS[id(model)][1:]


RECOMMENDED = Lever("4 ms x 10 (the default since issue 12)", timestep=0.004)
"""the physics of the library's default since issue 12 (the two code levers are the library's own now); section
5 trains with it against the 2 ms step of every run before it. Until issue 12 chose 4 ms this was 5 ms x 8 + both
code levers (the tables in docs/lab_log.md, "Where a training step's time goes", measured that)."""


def default_levers():
    return [
        Lever("2 ms x 20 (the default before issue 12), Euler, Newton"),
        Lever("3.08 ms x 13", timestep=CONTROL_PERIOD / 13),
        Lever("4 ms x 10", timestep=0.004),
        Lever("4.44 ms x 9", timestep=CONTROL_PERIOD / 9),
        Lever("5 ms x 8", timestep=0.005),
        Lever("6.67 ms x 6", timestep=CONTROL_PERIOD / 6),
        Lever("8 ms x 5", timestep=0.008),
        Lever("4 ms, implicitfast", timestep=0.004, integrator="implicitfast"),
        Lever("2 ms, iterations 20, ls_iterations 10, tolerance 1e-6", iterations=20, ls_iterations=10,
              tolerance=1e-6),
        Lever("4 ms, iterations 10, ls_iterations 5, tolerance 1e-6", timestep=0.004, iterations=10, ls_iterations=5,
              tolerance=1e-6),
        Lever("2 ms, warmstart off", disable=("WARMSTART",)),
        Lever("2 ms, CG solver", solver="cg"),
        Lever("4 ms, PGS solver", timestep=0.004, solver="pgs"),
        Lever("4 ms, dense Jacobian", timestep=0.004, jacobian="dense"),
        Lever("4 ms, islands off", timestep=0.004, disable=("ISLAND",)),
        Lever("midphase off", disable=("MIDPHASE",)),
        Lever("bits: no taxel-taxel within a pad", bits=("within-pad",)),
        Lever("bits: table without taxels (2/2)", bits=("table-no-taxels",)),
        Lever("2 ms, schedule memoized (env Python)", cached_schedule=True),
        Lever("2 ms, sensors in the last substep only", sensors_last=True),
        Lever("4 ms x 10 + memoized + last-substep sensors", timestep=0.004, cached_schedule=True, sensors_last=True),
        Lever("4.44 ms x 9 + memoized + last-substep sensors", timestep=CONTROL_PERIOD / 9, cached_schedule=True,
              sensors_last=True),
        Lever("5 ms x 8 + memoized + last-substep sensors", timestep=0.005, cached_schedule=True, sensors_last=True),
    ]


def run_levers(levers, episodes, trust_episodes, rounds):
    envs = [Measured(lever_env(lever)) for lever in levers]
    plan = []
    for k, name in enumerate(OBJECT_NAMES):
        for j in range(episodes):
            plan.append(("oracle", name, SEED_LEVERS + 1000 * k + j))
        for j in range(trust_episodes):
            plan.append(("trust", name, SEED_LEVERS + 1000 * k + j))
    policies = {"oracle": oracle_policy, "trust": planned_pose_policy}
    results = [[None] * len(plan) for _ in levers]
    cpu = np.full((len(levers), len(plan)), np.inf)
    order = list(range(len(levers)))
    for r in range(rounds):
        for e, (policy, name, seed) in enumerate(plan):
            shift = (e + r) % len(order)
            for i in order[shift:] + order[:shift]:
                env = envs[i]
                out = rollout(env, policies[policy], seed, {"object": name})
                cpu[i, e] = min(cpu[i, e], env.cpu / out["steps"])
                results[i][e] = dict(policy=policy, object=name, success=bool(out["info"]["is_success"]),
                                     error=bool(out["info"]["physics_error"]), steps=out["steps"],
                                     lift=float(np.mean(env.lift_forces)) if env.lift_forces else 0.0,
                                     probe=env.probe, travel=env.travel, penetration=env.penetration,
                                     probe_travel=env.probe_travel, probe_penetration=env.probe_penetration)
    return plan, results, cpu


def narrow_phase_pairs(lever, seed):
    """Geom pairs that reach MuJoCo's geom filter (past the broad phase) per substep, by class: one oracle episode
    per object with a ``mjcb_contactfilter`` that counts them and applies the default rule."""
    env = lever_env(lever)
    counts, substeps = defaultdict(int), 0
    for k, name in enumerate(OBJECT_NAMES):
        env.reset(seed=seed, options={"object": name})
        m = env.model
        classes = [geom_class(m, g) for g in range(m.ngeom)]

        def count(model, data, g1, g2):
            counts["-".join(sorted((classes[g1], classes[g2])))] += 1
            return 0 if affinity_allows(int(model.geom_contype[g1]), int(model.geom_conaffinity[g1]),
                                        int(model.geom_contype[g2]), int(model.geom_conaffinity[g2])) else 1
        mujoco.set_mjcb_contactfilter(count)
        try:
            out = rollout(env, oracle_policy, seed + 1000 * k, {"object": name})
        finally:
            mujoco.set_mjcb_contactfilter(None)
        substeps += out["steps"] * env.frame_skip
    return {k: v / substeps for k, v in sorted(counts.items(), key=lambda kv: -kv[1])}


READING_SCALE = 0.1
"""the observation's ``log1p(F / 0.1 N)`` (``TactileFeatures``): held-touch differences are in these units."""


def print_levers(levers, plan, results, cpu, episodes, trust_episodes, rounds):
    print(f"## 2. Levers\n\nEach lever in its own env (`object=\"all\"`), run side by side with the others episode by "
          f"episode (order rotated), {rounds} round(s), best round per episode. **Speed** = the default's CPU time of "
          f"`env.step` over the lever's, summed over all {len(plan)} episodes ({episodes} oracle + {trust_episodes} "
          f"trusting per object); in brackets the 25th-75th percentile of the per-episode ratios. **Readings**, over "
          f"the oracle episodes: *probe*: total pad force at the probe's end (what the observation holds), and the "
          f"held touch's mean absolute difference from the default's on the same seed (the observation's units, "
          f"log1p(F / 0.1 N), per taxel); *grasp*: mean total pad force over the lift; *taxel*: the median over "
          f"episodes of the largest taxel travel (range 1.5 mm) and deepest taxel-contact penetration, in the probe "
          f"and in the whole episode (mm).\n")
    print("Candidate geom pairs (past MuJoCo's static filters), and the pairs that reach the geom filter per substep "
          "(past the broad phase; one oracle episode per object):\n")
    for lever in levers:
        if lever.bits or lever is levers[0]:
            model = lever_env(lever, objects="sphere").model
            counts = candidate_pairs(model)
            live = narrow_phase_pairs(lever, SEED_LEVERS + 500)
            print(f"- {lever.name}: {sum(counts.values())} candidates ("
                  + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
                  + f"); per substep {sum(live.values()):.1f} ("
                  + ", ".join(f"{k} {v:.1f}" for k, v in live.items()) + ")")
    base = cpu[0].sum()
    oracle = [e for e, p in enumerate(plan) if p[0] == "oracle"]
    print(f"\nToday: {1 / cpu[0].mean():.0f} env steps per CPU second (oracle and trusting episodes).\n")
    names = " / ".join(o[:3] for o in OBJECT_NAMES)
    print(f"| lever | speed | oracle success ({names}) | trusting success ({names}) | probe force (N) | held touch "
          f"vs today | lift force (N) | taxel travel, probe / episode (mm) | penetration, probe / episode (mm) | "
          f"physics errors |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for i, lever in enumerate(levers):
        rs = results[i]
        ratio = base / cpu[i].sum()
        q25, q75 = np.percentile(cpu[0] / cpu[i], [25, 75])

        def rate(policy):
            return " / ".join(f"{np.mean([r['success'] for r in rs if r['policy'] == policy and r['object'] == o]):.2f}"
                              for o in OBJECT_NAMES)

        def median(key):
            return 1e3 * np.median([rs[e][key] for e in oracle])
        held = np.mean([np.abs(np.log1p(rs[e]["probe"] / READING_SCALE)
                               - np.log1p(results[0][e]["probe"] / READING_SCALE)).mean() for e in oracle])
        print(f"| {lever.name} | {ratio:.2f} ({q25:.2f}-{q75:.2f}) | {rate('oracle')} | {rate('trust')} | "
              f"{np.mean([rs[e]['probe'].sum() for e in oracle]):.3f} | {held:.3f} | "
              f"{np.mean([rs[e]['lift'] for e in oracle]):.1f} | "
              f"{median('probe_travel'):.2f} / {median('travel'):.2f} | "
              f"{median('probe_penetration'):.2f} / {median('penetration'):.2f} | {sum(r['error'] for r in rs)} |")
    typical = np.mean([np.log1p(results[0][e]["probe"] / READING_SCALE).mean() for e in oracle])
    print(f"\nFor scale: today's held touch reads {typical:.3f} per taxel on average (log1p(F / 0.1 N)).\n")


# ------------------------------------------------------------------------------------------------ 3. SB3
def sb3_estimates(run, physics=None):
    """Per-run CPU estimates from unit costs: gradient step per batch, policy forward per batch, the breakdown.
    ``physics``: (title, env.step speed ratio) of the recommended physics, from section 2 (else none)."""
    import torch
    from stable_baselines3.common.utils import obs_as_tensor
    model, prof, steps = run["model"], run["prof"], run["steps"]
    ex, vex = prof.exclusive, run["vprof"].exclusive
    core = ("mj_step", "sensor reads", "env step (Python)", "env reset")   # what env.step is (section 2's speed)
    env_core = sum(ex[k] for k in core) / steps
    vec = (ex["VecEnv + Monitor"] + ex["VecNormalize"]) / steps
    loop = (ex["SB3 rollout loop"] + ex["rollout buffer"]) / steps
    obs_dim = model.observation_space.shape[0]
    forward = {}
    for n in (1, 4, 8, 16):
        obs = np.random.default_rng(0).normal(size=(n, obs_dim)).astype(np.float32)
        reps = 400
        start = time.process_time()
        for _ in range(reps):
            with torch.no_grad():
                actions, values, log_probs = model.policy(obs_as_tensor(obs, model.device))
            actions.cpu().numpy()
        forward[n] = (time.process_time() - start) / reps
    grad = {}
    saved = model.batch_size, model.n_epochs
    for batch in (256, 512, 1024, 2048, 4096):
        model.batch_size, model.n_epochs = batch, 1
        start = time.process_time()
        model.train()
        grad[batch] = (time.process_time() - start) / (4096 / batch)
    model.batch_size, model.n_epochs = saved
    v_fixed = vex["env construction (4 scenes compiled)"]
    v_env = sum(vex[k] for k in core) / run["vsteps"]
    v_rest = (sum(vex.values()) - v_fixed) / run["vsteps"] - v_env   # the batch-1 policy and the loop

    def estimate(n_envs=8, n_steps=512, batch=512, epochs=8, every=50_000, n_val=25, speed=1.0):
        rollout = n_envs * n_steps
        total = math.ceil(DEFAULT_STEPS / rollout) * rollout
        updates = total // rollout
        n_ckpt = validations(total, rollout, every)
        env_s = total * (env_core / speed + vec)
        roll_s = total / n_envs * forward[n_envs] + total * loop
        upd_s = updates * epochs * rollout / batch * grad[batch]
        val_s = n_ckpt * (v_fixed + n_val * 4 * 36 * (v_env / speed + v_rest))
        return dict(total=total, updates=updates, checkpoints=n_ckpt, env=env_s, rollout=roll_s, update=upd_s,
                    validation=val_s, sum=env_s + roll_s + upd_s + val_s)

    print("## 3. SB3 levers (estimated per run, CPU s)\n")
    print("Unit costs measured here: policy forward (+ tensor conversion) per call, batch "
          + ", ".join(f"{n}: {1e3 * t:.3f} ms" for n, t in forward.items())
          + "; one gradient step (PPO loss, backward, Adam), batch "
          + ", ".join(f"{b}: {1e3 * t:.1f} ms" for b, t in grad.items())
          + f"; from section 1, per env step: env.step {1e3 * env_core:.3f} ms, Monitor/VecEnv/VecNormalize "
          f"{1e3 * vec:.3f} ms, SB3 loop + buffer {1e3 * loop:.3f} ms; validation: env.step {1e3 * v_env:.2f} ms + "
          f"policy and loop {1e3 * v_rest:.2f} ms per env step, {v_fixed:.2f} s env construction.\n")
    rows = [("today (8 envs x 512, batch 512, 8 epochs, validation 25 x 4 every 50k)", {}),
            ("n_epochs 4", dict(epochs=4)), ("n_epochs 5", dict(epochs=5)), ("batch 1024", dict(batch=1024)),
            ("batch 2048", dict(batch=2048)), ("n_steps 256 (rollout 2,048)", dict(n_steps=256)),
            ("n_steps 1024 (rollout 8,192)", dict(n_steps=1024)),
            ("16 envs x 256", dict(n_envs=16, n_steps=256)), ("4 envs x 1024", dict(n_envs=4, n_steps=1024)),
            ("validation every 100k", dict(every=100_000)), ("validation 10 x 4", dict(n_val=10))]
    if physics is not None:
        title, speed = physics
        rows += [(f"{title} (env.step {speed:.2f}x)", dict(speed=speed)),
                 (f"{title} + validation every 100k", dict(speed=speed, every=100_000)),
                 (f"{title} + n_epochs 5 + validation every 100k", dict(speed=speed, epochs=5, every=100_000))]
    base = estimate()
    print("| setting | steps | updates | validations | env | rollout (policy, loop) | update | validation | total | "
          "vs today |\n|---|---|---|---|---|---|---|---|---|---|")
    for title, kwargs in rows:
        e = estimate(**kwargs)
        print(f"| {title} | {e['total']:,} | {e['updates']} | {e['checkpoints']} | {e['env']:.0f} | "
              f"{e['rollout']:.0f} | "
              f"{e['update']:.0f} | {e['validation']:.0f} | {e['sum']:.0f} | {base['sum'] / e['sum']:.2f}x |")
    print("\nThe estimates leave out setup and checkpoint writes (a few seconds). Whether a setting still trains to "
          "the shipped quality needs full runs; only the physics levers were checked here (section 2).\n")


# ------------------------------------------------------------------------------------------------ 4. batched
def batched(rounds=5):
    from mujoco import rollout as mjrollout
    env = TactileGraspEnv(object="all")
    models, datas, names = [], [], ("column", "capsule", "ellipsoid", "sphere") * 2
    for i, name in enumerate(names):
        out = rollout(env, oracle_policy, SEED_LEVERS + 1000 * i, {"object": name}, stop_at=20)  # in the grasp
        assert out["steps"] == 20
        data = mujoco.MjData(env.model)
        mujoco.mj_copyData(data, env.model, env.data)
        models.append(env.model)
        datas.append(data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    starts = np.array([np.empty(mujoco.mj_stateSize(models[0], spec)) for _ in models])
    for k, (m, d) in enumerate(zip(models, datas)):
        mujoco.mj_getState(m, d, starts[k], spec)
    controls = np.stack([np.tile(d.ctrl, (20, 1)) for d in datas])
    warm = np.stack([d.qacc_warmstart.copy() for d in datas])
    work = [mujoco.MjData(m) for m in models]
    finals = {}

    def loop():
        for m, d, src in zip(models, work, datas):
            mujoco.mj_copyData(d, m, src)
        t = time.process_time(), time.perf_counter()
        for m, d in zip(models, work):
            mujoco.mj_step(m, d, nstep=20)
        elapsed = time.process_time() - t[0], time.perf_counter() - t[1]
        finals["loop"] = np.array([state_of(m, d, spec) for m, d in zip(models, work)])
        return elapsed

    def per_env(back):
        scratch = [mujoco.MjData(m) for m in models]

        def run():
            t = time.process_time(), time.perf_counter()
            last = []
            for k, (m, d) in enumerate(zip(models, scratch)):
                state, _ = mjrollout.rollout(m, d, starts[k:k + 1], controls[k:k + 1], initial_warmstart=warm[k:k + 1])
                last.append(state[0, -1])
                if back:  # the env needs its own data at the new state: set it and recompute what it reads
                    mujoco.mj_setState(m, work[k], state[0, -1], spec)
                    mujoco.mj_forward(m, work[k])
            elapsed = time.process_time() - t[0], time.perf_counter() - t[1]
            finals["per_env" + "_back" * back] = np.array(last)
            return elapsed
        return run

    def batch(nthread):
        thread_datas = [mujoco.MjData(models[0]) for _ in range(nthread)]

        def run():
            t = time.process_time(), time.perf_counter()
            state, _ = mjrollout.rollout(models, thread_datas if nthread > 1 else thread_datas[0], starts, controls,
                                         initial_warmstart=warm, persistent_pool=nthread > 1)
            elapsed = time.process_time() - t[0], time.perf_counter() - t[1]
            finals[f"batch{nthread}"] = state[:, -1]
            return elapsed
        return run

    variants = {"loop of 8 mj_step(nstep=20) (what DummyVecEnv does today)": ("loop", loop),
                "8 calls of mujoco.rollout, one per env": ("per_env", per_env(False)),
                "the same + mj_setState/mj_forward back into the env's data": ("per_env_back", per_env(True)),
                "1 call of mujoco.rollout over the 8 models, 1 thread": ("batch1", batch(1)),
                "1 call of mujoco.rollout over the 8 models, 2 threads": ("batch2", batch(2))}
    times = {k: [] for k in variants}
    with warnings_silenced():
        for r in range(rounds):
            for title, (key, fn) in variants.items():
                times[title].append(fn())
    mjrollout.shutdown_persistent_pool()
    print("## 4. Batched stepping\n\nOne control step (20 substeps) of 8 scenes in mid-grasp (4 objects x 2, step 20 "
          f"of an oracle episode), best of {rounds} rounds; `mujoco.rollout` from the same states, warm starts and "
          "controls (held over the substeps). Last column: the largest difference of the final state from the "
          "loop's.\n")
    print("| variant | CPU ms | wall ms | max abs state difference vs the loop |\n|---|---|---|---|")
    for title, (key, _) in variants.items():
        ts = times[title]
        diff = np.abs(finals[key] - finals["loop"])
        broken = ~np.isfinite(diff).all(axis=1)
        shown = (f"{diff[~broken].max():.1e}" if (~broken).any() else "-") + \
            (f" ({int(broken.sum())} of 8 scenes NaN: "
             + ", ".join(sorted({names[k] for k in np.flatnonzero(broken)})) + ")"
             if broken.any() else "")
        print(f"| {title} | {1e3 * min(t[0] for t in ts):.2f} | {1e3 * min(t[1] for t in ts):.2f} | {shown} |")
    print()


def state_of(model, data, spec):
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


@contextlib.contextmanager
def warnings_silenced():
    """MuJoCo's warnings go to stderr through ``mju_user_warning``; the NaN case prints hundreds."""
    import os
    import sys
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(devnull)
        os.close(saved)


# ------------------------------------------------------------------------------------------------ 5. PPO
def ppo_compare(steps, rounds, arms):
    """``arms``: (title, Lever, TrainConfig changes); the first is the reference."""
    sb3 = sb3_modules()[0]
    times = {title: [] for title, _, _ in arms}
    for r in range(rounds):
        for title, lever, changes in arms[r % len(arms):] + arms[:r % len(arms)]:
            class LeverEnv(TactileGraspEnv):
                def __init__(self, *args, _lever=lever, **kwargs):
                    super().__init__(*args, **{**kwargs, "frame_skip": _lever.frame_skip})
                    apply_to_env(self, _lever)

            config = training.TrainConfig(touch=True, seed=r, total_steps=steps, n_validation=0, **changes)
            clock = {}

            def timed_learn(original):
                def learn(self, *args, **kwargs):
                    t = time.process_time(), time.perf_counter()
                    try:
                        return original(self, *args, **kwargs)
                    finally:
                        clock["cpu"], clock["wall"] = time.process_time() - t[0], time.perf_counter() - t[1]
                return learn
            with tempfile.TemporaryDirectory() as out, patched([
                    (training, "TactileGraspEnv", lambda _: LeverEnv), (sb3.PPO, "learn", timed_learn),
                    (training, "seeds", lambda _: seeds_with(TRAINING=SEED_PPO + 1000 * r))]):
                model = training.train(config, out, progress_bar=False)
            times[title].append((model.num_timesteps / clock["cpu"], model.num_timesteps / clock["wall"]))
    print(f"## 5. PPO throughput, the 2 ms step against the 4 ms default\n\n`training.train` (touch arm, {steps:,} steps, no "
          f"validation, training envs with the lever written into every scene), {rounds} round(s), arms alternating, "
          f"best round; timesteps per second of `PPO.learn`.\n")
    print("| config | timesteps/s (CPU) | timesteps/s (wall) | ratio (CPU) | ratio (wall) |\n|---|---|---|---|---|")
    ref = arms[0][0]
    base_cpu, base_wall = max(t[0] for t in times[ref]), max(t[1] for t in times[ref])
    for title, ts in times.items():
        c, w = max(t[0] for t in ts), max(t[1] for t in ts)
        print(f"| {title} | {c:.0f} | {w:.0f} | {c / base_cpu:.2f} | {w / base_wall:.2f} |")
    print()


PPO_ARMS = [("2 ms x 20 (the default before issue 12)", Lever("2 ms x 20"), {}), (RECOMMENDED.name, RECOMMENDED, {})]
PPO_ALTERNATIVES = [(f"alternative: {lever.name}", lever, {}) for lever in (
    Lever("4.44 ms x 9", timestep=CONTROL_PERIOD / 9), Lever("5 ms x 8", timestep=0.005))]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=16384, help="steps of the instrumented training run (16384)")
    parser.add_argument("--episodes", type=int, default=20, help="oracle episodes per object and lever (20)")
    parser.add_argument("--trust-episodes", type=int, default=4, help="trusting episodes per object and lever (4)")
    parser.add_argument("--rounds", type=int, default=1, help="rounds over the lever episodes (1)")
    parser.add_argument("--ppo-steps", type=int, default=8192, help="steps per PPO comparison run (8192)")
    parser.add_argument("--ppo-rounds", type=int, default=2, help="rounds of the PPO comparison (2)")
    parser.add_argument("--ppo-alternatives", action="store_true",
                        help="section 5 also trains the 4 ms and 4.44 ms variants of the recommendation")
    parser.add_argument("--sections", default="all", help="comma-separated: breakdown, levers, sb3, batched, ppo")
    args = parser.parse_args()
    sections = {"breakdown", "levers", "sb3", "batched", "ppo"} if args.sections == "all" else \
        set(args.sections.split(","))
    import torch
    torch.set_num_threads(1)
    start = time.perf_counter()
    run = None
    if sections & {"breakdown", "sb3"}:
        run = breakdown(args.steps)
        if "breakdown" in sections:
            print_breakdown(run)
    physics = None
    if "levers" in sections:
        levers = default_levers()
        plan, results, cpu = run_levers(levers, args.episodes, args.trust_episodes, args.rounds)
        print_levers(levers, plan, results, cpu, args.episodes, args.trust_episodes, args.rounds)
        chosen = [i for i, lever in enumerate(levers) if lever == RECOMMENDED]
        if chosen:
            physics = (RECOMMENDED.name, cpu[0].sum() / cpu[chosen[0]].sum())
    if "sb3" in sections:
        sb3_estimates(run, physics)
    if "batched" in sections:
        batched()
    if "ppo" in sections:
        ppo_compare(args.ppo_steps, args.ppo_rounds, PPO_ARMS + (PPO_ALTERNATIVES if args.ppo_alternatives else []))
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
