"""Every argument checked, nothing silently wrong (issue 10, part C).

``CASES`` is one table of bad inputs across the library and the CLI: ``(what, thunk, exception, regex)``. Each
thunk must raise ``exception`` with a message matching ``regex``, which names the parameter (and mostly the
value): a raw traceback from numpy, MuJoCo, SB3 or pickle, a silent result or a hang fails its case.
``run_case`` classifies one case (named / raw / silent / hang); ``tests/bad_inputs_table.py`` runs the table
with it and writes ``docs/bad_inputs.md``, so the document is the table's own output.

Cases in files another change owns carry ``owner``: they are expected to fail (``xfail``, not strict) until that
file is fixed, and the document lists them with their current behaviour.
"""
from __future__ import annotations

import contextlib
import ctypes.util
import functools
import io
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")

import tactile_tutorial as tt  # noqa: E402, I001  (first: it sets MUJOCO_GL before mujoco is imported)
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from tactile_tutorial import seeds  # noqa: E402
from tactile_tutorial.grasp import hand, noise, objects, observation, recording, reward, rollout, schedule  # noqa: E402
from tactile_tutorial.lab import sweeps  # noqa: E402
from tactile_tutorial.learn import information, learning_curves, statistics  # noqa: E402
from tactile_tutorial.show import rendering  # noqa: E402
from tactile_tutorial.touch import constraints, contacts, fidelity, pads, sensors  # noqa: E402
from tactile_tutorial.learn.training import TrainConfig  # noqa: E402
from tactile_tutorial.grasp.baselines import planned_pose_policy  # noqa: E402
from tactile_tutorial.grasp.env import TactileGraspEnv  # noqa: E402
from tactile_tutorial.touch.pads import TaxelPadConfig, add_taxel_pad, configure_for_taxels, pad_spec  # noqa: E402

ROOT = Path(__file__).parents[1]
NAN, INF = float("nan"), float("inf")
TIMEOUT = 120
"""seconds a case may take before it counts as a hang."""


@dataclass(frozen=True)
class Case:
    what: str
    """the call, as a reader would write it."""
    thunk: Callable
    exception: type | tuple
    """the exception(s) a named refusal raises."""
    match: str
    """a regex the message must match (``re.search``): it names the parameter."""
    owner: str | None = None
    """the file whose fix this case waits for (another change owns it), or None."""


# ------------------------------------------------------------------------------------------ shared objects
@functools.lru_cache(maxsize=None)
def pad_model():
    model = pad_spec().compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


@functools.lru_cache(maxsize=None)
def small_pad_model():
    model = pad_spec(TaxelPadConfig(rows=2, cols=2)).compile()
    return model, mujoco.MjData(model)


@functools.lru_cache(maxsize=None)
def env():
    """One sphere env, reset: the reset and step cases share it (each leaves it reset or refused)."""
    e = TactileGraspEnv(object="sphere")
    e.reset(seed=0)
    return e


def fresh_env():
    e = env()
    e.reset(seed=0)
    return e


def finished_env():
    e = fresh_env()
    while True:
        _, _, terminated, truncated, _ = e.step(np.zeros(e.action_space.shape))
        if terminated or truncated:
            return e


def noisy_state() -> dict:
    """The state of a sphere env with tactile noise, one step into an episode (a plain env refuses it)."""
    e = TactileGraspEnv(object="sphere", tactile_noise={"force_sigma": 0.1})
    e.reset(seed=0)
    e.step(np.zeros(e.action_space.shape))
    return e.get_state()


def blown_up_env():
    """An env whose episode ended early on a physics error (a huge velocity put in by hand)."""
    e = TactileGraspEnv(object="sphere")
    e.reset(seed=0)
    e.data.qvel[:] = 1e30
    with tempfile.TemporaryDirectory() as scratch, contextlib.chdir(scratch):  # MuJoCo logs the warning here
        _, _, terminated, _, info = e.step(np.zeros(e.action_space.shape))
    assert terminated and info["physics_error"]
    return e


def spec_with_world():
    spec = configure_for_taxels(mujoco.MjSpec())
    return spec, spec.worldbody


def pad_on(**kwargs):
    spec, world = spec_with_world()
    return add_taxel_pad(spec, world, **kwargs)


def object_on(*args, **kwargs):
    return objects.add_object(hand.hand_scene(), *args, **kwargs)


def twice(f):
    f()
    return f()


STEPS = np.arange(1, 5001) * 100
RETURNS = np.ones(5000)
SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)


# --------------------------------------------------------------------------------------------- the CLI
class CliExit(SystemExit):
    """``SystemExit`` from the CLI, its message what the user saw (argparse's stderr or the exit message)."""


def cli(*argv):
    """``tactile_tutorial.lab.cli.main(argv)`` in a scratch folder, with training (in-process and sweeps') refused (a case
    that got that far would count as accepted); a refusal re-raised as ``CliExit`` carrying the message."""
    from unittest import mock

    from tactile_tutorial.lab import cli as cli_module, sweeps as sweeps_module
    from tactile_tutorial.learn import training

    def refuse(*args, **kwargs):
        raise AssertionError("the command was accepted: it would have trained")

    err = io.StringIO()
    with tempfile.TemporaryDirectory() as scratch, contextlib.chdir(scratch), \
            mock.patch.object(training, "train", refuse), mock.patch.object(sweeps_module, "train_one", refuse), \
            contextlib.redirect_stderr(err):
        try:
            cli_module.main([a.replace("{scratch}", scratch) for a in argv])
        except SystemExit as exc:
            if exc.code in (0, None):
                return "exited 0"
            message = (err.getvalue() + (exc.code if isinstance(exc.code, str) else "")).strip()
            errors = [line for line in message.splitlines() if "error:" in line]
            message = errors[-1] if errors else message  # argparse's usage lines say nothing about the error
            raise CliExit(message.replace(scratch, "{scratch}")) from None
    return "ran"


TRAIN = ("train", "--touch", "on", "--out", "run")


# ------------------------------------------------------------------------------ rendering in a subprocess
class ChildCrashed(Exception):
    """The subprocess died without reporting (MuJoCo aborted the process)."""


class Hang(BaseException):
    """A case that did not answer within ``TIMEOUT`` seconds."""


CHILD = """
import json, sys, traceback
try:
{code}
    print(json.dumps({{"ok": repr(result)[:200]}}))
except BaseException as exc:
    print(json.dumps({{"type": type(exc).__name__, "message": str(exc)}}))
"""


def in_subprocess(code: str, mujoco_gl: str | None):
    """Run ``code`` (which sets ``result``) in a fresh Python with ``MUJOCO_GL`` as given (None: unset), so this
    process's OpenGL is untouched; its exception is re-raised here by type name (RuntimeError stays one)."""
    # a fresh shell on a machine without a screen, whatever this one has
    env_vars = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY",
                                                                  "WAYLAND_DISPLAY")}
    if mujoco_gl is not None:
        env_vars["MUJOCO_GL"] = mujoco_gl
    body = "\n".join("    " + line for line in code.strip().splitlines())
    try:
        with tempfile.TemporaryDirectory() as scratch:  # MuJoCo's MUJOCO_LOG.TXT lands there, not in the checkout
            done = subprocess.run([sys.executable, "-c", CHILD.format(code=body)], capture_output=True, text=True,
                                  env=env_vars, cwd=scratch, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        raise Hang() from None
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if not lines:
        raise ChildCrashed(f"exit code {done.returncode}: {done.stderr.strip()[-300:]}")
    report = json.loads(lines[-1])
    if "ok" in report:
        return report["ok"]
    kind = {"RuntimeError": RuntimeError, "ValueError": ValueError, "TypeError": TypeError}.get(report["type"])
    if kind is None:
        raise ChildCrashed(f"{report['type']}: {report['message']}")
    raise kind(report["message"])


RENDER_PAD = """
import tactile_tutorial
from tactile_tutorial.touch.pads import pad_spec
from tactile_tutorial.show.rendering import render
import mujoco
model = pad_spec().compile()
result = render(model, mujoco.MjData(model))
"""
MUJOCO_FIRST = "import mujoco\n"
RENDER_ENV = """
import tactile_tutorial
from tactile_tutorial.grasp.env import TactileGraspEnv
env = TactileGraspEnv(object="sphere", render_mode="rgb_array")
env.reset(seed=0)
result = env.render()
"""
RENDER_TWICE = RENDER_PAD + """
try:
    render(model, mujoco.MjData(model))
except RuntimeError:
    pass
result = render(model, mujoco.MjData(model))
"""
GL_FIX = r"MuJoCo loaded the OpenGL backend '\w+'.*set MUJOCO_GL=egl before mujoco is imported.*" \
         r"osmesa and glfw do not work headless"
"""the fix hint of a renderer that failed (``rendering.rendering_help``)."""



def gl_fix(also: str = "") -> str:
    """``GL_FIX``, and the message also saying ``also`` (a literal), anywhere in it."""
    return "(?s)" + (f"(?=.*{q(also)})" if also else "") + GL_FIX


def module(name: str):
    """``tactile_tutorial.<name>``, imported when a case runs (the modules another change is rewriting stay out
    of this file's import, so one broken mid-edit fails its own cases only)."""
    import importlib

    return importlib.import_module(f"tactile_tutorial.{name}")


def q(text: str) -> str:
    """A literal piece of a message, as a regex."""
    return re.escape(text)


# --- run folders and records, doctored in a scratch copy of a shipped run ----------------------------------
SHIPPED = ROOT / "assets" / "checkpoints" / "touch_seed0"
TINY_SWEEP = ROOT / "sweeps" / "tiny.toml"
TRAIN_NO_OUT = ("train", "--touch", "on")


def long_sweep():
    """A sweep whose grid values name a run folder longer than a file name's 255 bytes."""
    terms = ("contact", "hand_displacement", "finger_deviation", "object_position", "object_orientation", "lift",
             "success")
    return sweeps.expand({"steps": 256, "grid": {"touch": [True], "seed": [0], "reward": [
        {"scales": {t: 1.0 for t in terms}}, {"scales": {t: 1.0 + 1e-13 for t in terms}}],
        "tactile_noise": [{"force_sigma": 0.1 + 1e-13}, {"force_sigma": 0.2 + 1e-13}]}}, name="long")


def read_doctored(name: str, change):
    """``runs.read_state`` / ``read_model_card`` of a copy of the shipped run whose ``name`` is ``change(record)``."""
    import shutil

    from tactile_tutorial.learn import runs

    with tempfile.TemporaryDirectory() as scratch:
        run = Path(scratch) / "run"
        run.mkdir()
        for file in ("state.json", "model_card.json"):
            shutil.copy(SHIPPED / file, run / file)
        (run / name).write_text(json.dumps(change(json.loads((run / name).read_text()))))
        return (runs.read_state if name == "state.json" else runs.read_model_card)(run)


def verify_doctored(change):
    """``checkpoints.verify`` of a copy of the shipped best checkpoint whose manifest is ``change(manifest)``, or
    a link to /dev/zero (``change`` None)."""
    import shutil

    from tactile_tutorial.learn import checkpoints, runs

    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch) / "step"
        shutil.copytree(runs.checkpoint_dir(SHIPPED, "best"), folder)
        manifest = folder / checkpoints.MANIFEST
        if change is None:
            manifest.unlink()
            manifest.symlink_to("/dev/zero")
        else:
            manifest.write_text(json.dumps(change(json.loads(manifest.read_text()))))
        return checkpoints.verify(folder)


def include_doctored():
    """``sweeps.locate`` of a sweep whose include folder holds a run with a state.json that is a list."""
    with tempfile.TemporaryDirectory() as scratch:
        run = Path(scratch) / "runs" / "touch_seed0"
        run.mkdir(parents=True)
        (run / "model_card.json").write_text((SHIPPED / "model_card.json").read_text())
        (run / "state.json").write_text("[1]")
        sweep = sweeps.expand({"grid": {"touch": [True], "seed": [0]}, "include": [str(run.parent)]}, name="inc")
        return sweeps.locate(sweep, Path(scratch) / "out")


def train_into_foreign():
    """``train`` into a folder holding a file no run writes (which must survive)."""
    from tactile_tutorial.learn.training import train

    with tempfile.TemporaryDirectory() as scratch:
        (Path(scratch) / "notes.txt").write_text("mine")
        try:
            return train(TrainConfig(total_steps=256, n_envs=2, n_steps=128, batch_size=128), scratch)
        finally:
            assert (Path(scratch) / "notes.txt").read_text() == "mine"


def train_into_locked():
    """``train`` into a folder whose lock another writer holds."""
    from tactile_tutorial.learn import runs
    from tactile_tutorial.learn.training import train

    with tempfile.TemporaryDirectory() as scratch, runs.locked(scratch):
        return train(TrainConfig(total_steps=256, n_envs=2, n_steps=128, batch_size=128), scratch)


# ----------------------------------------------------------------------------------------------- the table
E = functools.partial(TactileGraspEnv, object="sphere")
T = "tactile_tutorial/learn/training.py (another change)"
EV = "tactile_tutorial/learn/evaluation.py (another change)"
RU = "tactile_tutorial/learn/runs.py (another change)"

CASES: list[Case] = [Case(*row) for row in [
    # --- the env's constructor -------------------------------------------------------------------------
    ("TactileGraspEnv(success_height=-1)", lambda: E(success_height=-1), ValueError, q("success_height=-1 is invalid: allowed:")),
    ("TactileGraspEnv(touch='no')", lambda: E(touch="no"), ValueError, q("touch='no' is invalid: allowed: True or False")),
    ("TactileGraspEnv(hold_joints=1)", lambda: E(hold_joints=1), ValueError, q("hold_joints=1 is invalid")),
    ("TactileGraspEnv(max_hand_step=-1)", lambda: E(max_hand_step=-1), ValueError, q("max_hand_step=-1 is invalid")),
    ("TactileGraspEnv(max_hand_step=nan)", lambda: E(max_hand_step=NAN), ValueError, q("max_hand_step=nan is invalid")),
    ("TactileGraspEnv(max_yaw_step=0)", lambda: E(max_yaw_step=0), ValueError, q("max_yaw_step=0 is invalid")),
    ("TactileGraspEnv(max_finger_step=inf)", lambda: E(max_finger_step=INF), ValueError, q("max_finger_step=inf is invalid")),
    ("TactileGraspEnv(frame_skip=2.5)", lambda: E(frame_skip=2.5), ValueError, q("frame_skip=2.5 is invalid: allowed: an integer")),
    ("TactileGraspEnv(frame_skip=0)", lambda: E(frame_skip=0), ValueError, q("frame_skip=0 is invalid")),
    ("TactileGraspEnv(lift_height=nan)", lambda: E(lift_height=NAN), ValueError, q("lift_height=nan is invalid")),
    ("TactileGraspEnv(workspace=-1)", lambda: E(workspace=-1), ValueError, q("workspace=-1 is invalid")),
    ("TactileGraspEnv(grasp_height_offset='a')", lambda: E(grasp_height_offset="a"), ValueError, q("grasp_height_offset='a' is invalid")),
    ("TactileGraspEnv(table_clearance=nan)", lambda: E(table_clearance=NAN), ValueError, q("table_clearance=nan is invalid")),
    ("TactileGraspEnv(probe_gain=0)", lambda: E(probe_gain=0), ValueError, q("probe_gain=0 is invalid")),
    ("TactileGraspEnv(probe_gain=1.5)", lambda: E(probe_gain=1.5), ValueError, q("probe_gain=1.5 is invalid")),
    ("TactileGraspEnv(noise_scale=-1)", lambda: E(noise_scale=-1), ValueError, q("noise_scale=-1 is invalid")),
    ("TactileGraspEnv(pose_noise=(0.01, 0.003))", lambda: E(pose_noise=(0.01, 0.003)), ValueError, q("pose_noise=(0.01, 0.003) is invalid")),
    ("TactileGraspEnv(yaw_noise=nan)", lambda: E(yaw_noise=NAN), ValueError, q("yaw_noise=nan is invalid")),
    ("TactileGraspEnv(estimate_jitter='a')", lambda: E(estimate_jitter="a"), ValueError, q("estimate_jitter='a' is invalid")),
    ("TactileGraspEnv(tactile_stride=0)", lambda: E(tactile_stride=0), ValueError, q("tactile_stride=0 is invalid")),
    ("TactileGraspEnv(tactile_stride=3) on a 3x5 pad", lambda: E(tactile_stride=3), ValueError, q("stride=3 does not divide the pad 3x5") + ".*allowed strides"),
    ("TactileGraspEnv(probe_steps=-1)", lambda: E(probe_steps=-1), ValueError, q("probe_steps=-1 is invalid")),
    ("TactileGraspEnv(lift_steps=0)", lambda: E(lift_steps=0), ValueError, q("lift_steps=0 are invalid")),
    ("TactileGraspEnv(hand_phases='grasp')", lambda: E(hand_phases="grasp"), ValueError, q("hand_phases='grasp' is invalid")),
    ("TactileGraspEnv(finger_phases=('grip',))", lambda: E(finger_phases=("grip",)), ValueError, q("finger_phases=('grip',) is invalid")),
    ("TactileGraspEnv(object='cube')", lambda: TactileGraspEnv(object="cube"), ValueError, q("object='cube' is invalid: allowed:")),
    ("TactileGraspEnv(object=[])", lambda: TactileGraspEnv(object=[]), ValueError, q("object=[] is invalid")),
    ("TactileGraspEnv(object=3)", lambda: TactileGraspEnv(object=3), ValueError, q("object=3 is invalid")),
    ("TactileGraspEnv(render_mode='human')", lambda: E(render_mode="human"), ValueError, q("render_mode='human' is invalid")),
    ("TactileGraspEnv(reward={'contact': nan})", lambda: E(reward={"contact": NAN}), ValueError, q("RewardConfig.scales['contact']=nan is invalid")),
    ("TactileGraspEnv(reward={'hand_displacment': -5})", lambda: E(reward={"hand_displacment": -5}), ValueError, q("unknown keys ['hand_displacment']")),
    ("TactileGraspEnv(reward='big')", lambda: E(reward="big"), ValueError, q("reward='big' is invalid")),
    ("TactileGraspEnv(hand='big')", lambda: E(hand="big"), ValueError, q("hand='big' is invalid")),
    ("TactileGraspEnv(hand={'finger_kp': nan})", lambda: E(hand={"finger_kp": NAN}), ValueError, q("HandConfig.finger_kp=nan is invalid")),
    ("TactileGraspEnv(hand={'sensor': {'pitch': 'a'}})", lambda: E(hand={"sensor": {"pitch": "a"}}), ValueError, q("TaxelPadConfig.pitch='a' is invalid")),
    ("TactileGraspEnv(tactile_noise={'force_sigma': -0.1})", lambda: E(tactile_noise={"force_sigma": -0.1}), ValueError, q("TactileNoise.force_sigma=-0.1 is invalid: allowed: a finite number >= 0")),
    ("TactileGraspEnv(tactile_noise={'dead_fraction': 1.5})", lambda: E(tactile_noise={"dead_fraction": 1.5}), ValueError, q("TactileNoise.dead_fraction=1.5 is invalid: allowed: a finite number >= 0 and <= 1")),
    ("TactileGraspEnv(tactile_noise={'gain_sigma': nan})", lambda: E(tactile_noise={"gain_sigma": NAN}), ValueError, q("TactileNoise.gain_sigma=nan is invalid")),
    ("TactileGraspEnv(tactile_noise={'delay': 2})", lambda: E(tactile_noise={"delay": 2}), ValueError, q("TactileNoise.delay=2 is invalid: allowed: 0 or 1")),
    ("TactileGraspEnv(tactile_noise={'sigma': 0.1})", lambda: E(tactile_noise={"sigma": 0.1}), ValueError, q("tactile_noise={'sigma': 0.1} is invalid: unknown fields ['sigma']; allowed: ['force_sigma'")),
    ("TactileGraspEnv(tactile_noise=0.1)", lambda: E(tactile_noise=0.1), ValueError, q("tactile_noise=0.1 is invalid: allowed: None, a TactileNoise or a dict")),
    ("TactileGraspEnv(objekt='sphere')", lambda: TactileGraspEnv(objekt="sphere"), TypeError, q("unexpected keyword argument 'objekt'")),
    # --- reset and step --------------------------------------------------------------------------------
    ("env.reset(options={'pose_error': [nan, 0, 0, 0]})", lambda: fresh_env().reset(seed=0, options={"pose_error": [NAN, 0, 0, 0]}), ValueError, q("options['pose_error']=[nan, 0, 0, 0] is invalid: allowed: 4 finite numbers")),
    ("env.reset(options={'pose_error': [0, 0, 0]})", lambda: fresh_env().reset(seed=0, options={"pose_error": [0, 0, 0]}), ValueError, q("options['pose_error']=[0, 0, 0] is invalid")),
    ("env.reset(options={'pose_error': 'big'})", lambda: fresh_env().reset(seed=0, options={"pose_error": "big"}), ValueError, q("options['pose_error']='big' is invalid")),
    ("env.set_state(a state saved with tactile noise)", lambda: TactileGraspEnv(object="sphere").set_state(noisy_state()), ValueError, q("state is invalid: it was saved with tactile noise")),
    ("env.reset(options={'object': 'cube'})", lambda: fresh_env().reset(seed=0, options={"object": "cube"}), ValueError, q("options['object']='cube' is invalid: allowed: ['sphere']")),
    ("env.reset(options={'object': ''})", lambda: fresh_env().reset(seed=0, options={"object": ""}), ValueError, q("options['object']='' is invalid")),
    ("env.reset(options={'object': ['sphere']})", lambda: fresh_env().reset(seed=0, options={"object": ["sphere"]}), ValueError, q("options['object']=['sphere'] is invalid")),
    ("env.reset(options={'objekt': 'sphere'})", lambda: fresh_env().reset(seed=0, options={"objekt": "sphere"}), ValueError, q("unknown keys ['objekt']; allowed: ['object', 'pose_error']")),
    ("env.reset(options=[1])", lambda: fresh_env().reset(seed=0, options=[1]), ValueError, q("options=[1] is invalid")),
    ("env.reset(seed='a')", lambda: fresh_env().reset(seed="a"), ValueError, q("seed='a' is invalid: allowed: None or a Python integer >= 0")),
    ("env.reset(seed=-1)", lambda: fresh_env().reset(seed=-1), ValueError, q("seed=-1 is invalid")),
    ("env.step(action) before reset", lambda: E().step(np.zeros(10)), RuntimeError, q("step() before reset()")),
    ("env.step(action of shape (3,))", lambda: fresh_env().step(np.zeros(3)), ValueError, q("action has shape (3,): allowed: (10,)")),
    ("env.step(action of shape (2, 10))", lambda: fresh_env().step(np.zeros((2, 10))), ValueError, q("action has shape (2, 10)")),
    ("env.step(NaN action)", lambda: fresh_env().step(np.full(10, NAN)), ValueError, q("action=[nan") + ".*allowed: finite numbers"),
    ("env.step(inf action)", lambda: fresh_env().step(np.full(10, INF)), ValueError, q("action=[inf") + ".*finite"),
    ("env.step('a')", lambda: fresh_env().step("a"), ValueError, q("action='a' is invalid")),
    ("env.step(None)", lambda: fresh_env().step(None), ValueError, q("action has shape ()")),
    ("env.step(action) after the episode ended", lambda: finished_env().step(np.zeros(10)), RuntimeError, q("step() after the episode ended (36 steps)")),
    ("env.step(action) after a physics error ended the episode", lambda: blown_up_env().step(np.zeros(10)), RuntimeError, q("step() after the episode ended (a physics error")),
    # --- pads ------------------------------------------------------------------------------------------
    ("TaxelPadConfig(size='1')", lambda: TaxelPadConfig(size="1"), ValueError, q("TaxelPadConfig.size='1' is invalid: allowed: a finite number > 0")),
    ("TaxelPadConfig(pitch='a')", lambda: TaxelPadConfig(pitch="a"), ValueError, q("TaxelPadConfig.pitch='a' is invalid")),
    ("TaxelPadConfig(pitch=0.003) (taxels overlap)", lambda: TaxelPadConfig(pitch=0.003), ValueError, q("TaxelPadConfig.pitch=0.003 is invalid: allowed: > 2 * size")),
    ("TaxelPadConfig(mass='x')", lambda: TaxelPadConfig(mass="x"), ValueError, q("TaxelPadConfig.mass='x' is invalid")),
    ("TaxelPadConfig(alpha=0)", lambda: TaxelPadConfig(alpha=0), ValueError, q("TaxelPadConfig.alpha=0 is invalid")),
    ("TaxelPadConfig(stiffness=None)", lambda: TaxelPadConfig(stiffness=None), ValueError, q("TaxelPadConfig.stiffness=None is invalid")),
    ("TaxelPadConfig(damping=-1)", lambda: TaxelPadConfig(damping=-1), ValueError, q("TaxelPadConfig.damping=-1 is invalid")),
    ("TaxelPadConfig(armature=nan)", lambda: TaxelPadConfig(armature=NAN), ValueError, q("TaxelPadConfig.armature=nan is invalid")),
    ("TaxelPadConfig(backing_thickness=inf)", lambda: TaxelPadConfig(backing_thickness=INF), ValueError, q("TaxelPadConfig.backing_thickness=inf is invalid")),
    ("TaxelPadConfig(rows=2.0)", lambda: TaxelPadConfig(rows=2.0), ValueError, q("TaxelPadConfig.rows=2.0 is invalid: allowed: an integer >= 1")),
    ("TaxelPadConfig(cols=0)", lambda: TaxelPadConfig(cols=0), ValueError, q("TaxelPadConfig.cols=0 is invalid")),
    ("TaxelPadConfig(geom='cylinder')", lambda: TaxelPadConfig(geom="cylinder"), ValueError, q("TaxelPadConfig.geom='cylinder' is invalid: allowed: one of ['box', 'mesh', 'sphere']")),
    ("TaxelPadConfig(mount='glued')", lambda: TaxelPadConfig(mount="glued"), ValueError, q("TaxelPadConfig.mount='glued' is invalid")),
    ("TaxelPadConfig(friction=(nan, 0.005, 0.0001))", lambda: TaxelPadConfig(friction=(NAN, 0.005, 0.0001)), ValueError, q("TaxelPadConfig.friction=(nan, 0.005, 0.0001) is invalid")),
    ("TaxelPadConfig(friction='abc')", lambda: TaxelPadConfig(friction="abc"), ValueError, q("TaxelPadConfig.friction='abc' is invalid")),
    ("TaxelPadConfig(friction=(1, -0.1, 0))", lambda: TaxelPadConfig(friction=(1, -0.1, 0)), ValueError, q("TaxelPadConfig.friction=(1, -0.1, 0) is invalid")),
    ("TaxelPadConfig(range=(nan, 0.0))", lambda: TaxelPadConfig(range=(NAN, 0.0)), ValueError, q("TaxelPadConfig.range=(nan, 0.0) is invalid: allowed: (low, high)")),
    ("TaxelPadConfig(range=(1, 2, 3))", lambda: TaxelPadConfig(range=(1, 2, 3)), ValueError, q("TaxelPadConfig.range=(1, 2, 3) is invalid")),
    ("TaxelPadConfig(range=(0.001, 0.002)) (no room to press)", lambda: TaxelPadConfig(range=(0.001, 0.002)), ValueError, q("TaxelPadConfig.range=(0.001, 0.002) is invalid")),
    ("TaxelPadConfig(solref=(nan, 1.0))", lambda: TaxelPadConfig(solref=(NAN, 1.0)), ValueError, q("TaxelPadConfig.solref=(nan, 1.0) is invalid")),
    ("TaxelPadConfig(solref=(0.004, -1))", lambda: TaxelPadConfig(solref=(0.004, -1)), ValueError, q("TaxelPadConfig.solref=(0.004, -1) is invalid")),
    ("TaxelPadConfig(solimp with midpoint nan)", lambda: TaxelPadConfig(solimp=(0.9, 0.95, 0.001, NAN, 2.0)), ValueError, q("TaxelPadConfig.solimp=(0.9, 0.95, 0.001, nan, 2.0) is invalid")),
    ("TaxelPadConfig(solimp with midpoint 2)", lambda: TaxelPadConfig(solimp=(0.9, 0.95, 0.001, 2, 2.0)), ValueError, q("TaxelPadConfig.solimp=(0.9, 0.95, 0.001, 2, 2.0) is invalid") + ".*0 < midpoint < 1"),
    ("TaxelPadConfig(solimp with power 0.5)", lambda: TaxelPadConfig(solimp=(0.9, 0.95, 0.001, 0.5, 0.5)), ValueError, q("TaxelPadConfig.solimp=(0.9, 0.95, 0.001, 0.5, 0.5) is invalid") + ".*power >= 1"),
    ("TaxelPadConfig(contype=-1)", lambda: TaxelPadConfig(contype=-1), ValueError, q("TaxelPadConfig.contype=-1 is invalid: allowed: an integer bit mask")),
    ("TaxelPadConfig(conaffinity=True)", lambda: TaxelPadConfig(conaffinity=True), ValueError, q("TaxelPadConfig.conaffinity=True is invalid")),
    ("add_taxel_pad(pos=(nan, 0, 0))", lambda: pad_on(pos=(NAN, 0, 0)), ValueError, q("add_taxel_pad: pos=(nan, 0, 0) is invalid: allowed: 3 finite numbers")),
    ("add_taxel_pad(pos=(0, 0))", lambda: pad_on(pos=(0, 0)), ValueError, q("add_taxel_pad: pos=(0, 0) is invalid")),
    ("add_taxel_pad(quat=(0, 0, 0, 0))", lambda: pad_on(quat=(0, 0, 0, 0)), ValueError, q("add_taxel_pad: quat=") + ".*not all zero"),
    ("add_taxel_pad(quat='up')", lambda: pad_on(quat="up"), ValueError, q("add_taxel_pad: quat=") + ".*4 finite numbers"),
    ("add_taxel_pad(config={})", lambda: pad_on(config={}), TypeError, q("add_taxel_pad: config={} is invalid: allowed: a TaxelPadConfig")),
    ("add_taxel_pad(name='')", lambda: pad_on(name=""), ValueError, q("add_taxel_pad: name='' is invalid")),
    ("add_taxel_pad(name=3)", lambda: pad_on(name=3), ValueError, q("add_taxel_pad: name=3 is invalid")),
    ("add_taxel_pad(None, None)", lambda: add_taxel_pad(None, None), TypeError, q("add_taxel_pad: spec=None is invalid")),
    ("add_taxel_pad(spec, parent='world')", lambda: add_taxel_pad(mujoco.MjSpec(), "world"), TypeError, q("add_taxel_pad: parent='world' is invalid")),
    ("add_taxel_pad twice with name='pad'", lambda: twice(functools.partial(add_taxel_pad, *spec_with_world())), ValueError, q("add_taxel_pad: name='pad' is invalid: the spec already has a body of that name")),
    ("pad_spec(config={})", lambda: pad_spec({}), TypeError, q("pad_spec: config={} is invalid")),
    ("pad_spec(timestep=0)", lambda: pad_spec(timestep=0), ValueError, q("timestep=0 is invalid: allowed: a finite number > 0")),
    ("pad_spec(timestep=nan)", lambda: pad_spec(timestep=NAN), ValueError, q("timestep=nan is invalid")),
    ("pad_spec(name='')", lambda: pad_spec(name=""), ValueError, q("pad_spec: name='' is invalid")),
    ("pad_spec(floor='yes')", lambda: pad_spec(floor="yes"), ValueError, q("pad_spec: floor='yes' is invalid: allowed: True or False")),
    ("configure_for_taxels(spec, timestep=-1)", lambda: configure_for_taxels(mujoco.MjSpec(), -1), ValueError, q("timestep=-1 is invalid")),
    ("configure_for_taxels(None)", lambda: configure_for_taxels(None), TypeError, q("configure_for_taxels: spec=None is invalid")),
    # --- tactile ---------------------------------------------------------------------------------------
    ("TactileReader(model, 'nopad')", lambda: tt.TactileReader(pad_model()[0], "nopad"), ValueError, q("TactileReader: pad='nopad' is not in the model; pads in this model: ['pad']")),
    ("TactileReader(model, 'pad', 4, 4) on a 3x3 pad", lambda: tt.TactileReader(pad_model()[0], "pad", 4, 4), ValueError, q("TactileReader: pad='pad' has no touch or force sensor") + ".*shape \\(4, 4\\)"),
    ("TactileReader(model, 'pad', 0, 3)", lambda: tt.TactileReader(pad_model()[0], "pad", 0, 3), ValueError, q("TactileReader: rows=0 is invalid")),
    ("TactileReader(model, 'pad', 2.5, 3)", lambda: tt.TactileReader(pad_model()[0], "pad", 2.5, 3), ValueError, q("TactileReader: rows=2.5 is invalid")),
    ("TactileReader(model, 'pad', rows=2) (no cols)", lambda: tt.TactileReader(pad_model()[0], "pad", rows=2), ValueError, q("TactileReader: rows=2, cols=None are invalid")),
    ("TactileReader(None)", lambda: tt.TactileReader(None), TypeError, q("TactileReader: model=None is invalid")),
    ("TactileReader(model, pad=3)", lambda: tt.TactileReader(pad_model()[0], 3), ValueError, q("TactileReader: pad=3 is invalid")),
    ("downsample(1-D image, 2)", lambda: tt.downsample(np.ones(5), 2), ValueError, q("downsample: image of shape (5,)") + ".*at least 2 dimensions"),
    ("downsample(3.0, 1)", lambda: tt.downsample(3.0, 1), ValueError, q("downsample: image of shape ()")),
    ("downsample(image of strings, 1)", lambda: tt.downsample(np.array([["a", "b"], ["c", "d"]]), 1), ValueError, q("downsample: image of shape (2, 2) and dtype <U1 is invalid")),
    ("downsample(image, stride=0)", lambda: tt.downsample(np.ones((5, 5)), 0), ValueError, q("stride=0 is invalid: allowed: an integer >= 1")),
    ("downsample(5x5 image, stride=3)", lambda: tt.downsample(np.ones((5, 5)), 3), ValueError, q("stride=3 does not divide the pad 5x5") + ".*\\[1, 2, 4\\]"),
    ("TactileFeatures().taxels(a 1-D array)", lambda: sensors.TactileFeatures().taxels(np.ones(15)), ValueError, q("downsample: image of shape (15,) and dtype float64 is invalid: allowed: an array of numbers of at least 2 dimensions")),
    ("downsample(image, stride=True)", lambda: tt.downsample(np.ones((5, 5)), True), ValueError, q("stride=True is invalid")),
    ("transform(image, 'sqrt')", lambda: tt.transform(np.ones((3, 3)), "sqrt"), ValueError, q("transform: kind='sqrt' is invalid: allowed: one of ['raw', 'binary', 'log']")),
    ("transform(image, 'log', scale=nan)", lambda: tt.transform(np.ones((3, 3)), "log", scale=NAN), ValueError, q("transform: scale=nan is invalid")),
    ("transform(image, 'log', scale='a')", lambda: tt.transform(np.ones((3, 3)), "log", scale="a"), ValueError, q("transform: scale='a' is invalid")),
    ("transform(image, 'log', scale=0)", lambda: tt.transform(np.ones((3, 3)), "log", scale=0), ValueError, q("transform: scale=0 is invalid")),
    ("transform(image, 'binary', threshold=nan)", lambda: tt.transform(np.ones((3, 3)), "binary", threshold=NAN), ValueError, q("transform: threshold=nan is invalid")),
    ("transform('abc')", lambda: tt.transform("abc"), ValueError, q("transform: image='abc' is invalid")),
    ("add_sensor_noise(image, None)", lambda: tt.add_sensor_noise(np.ones((3, 3)), None), TypeError, q("add_sensor_noise: rng=None is invalid: allowed: a np.random.Generator")),
    ("add_sensor_noise(image, 0) (a seed, not a Generator)", lambda: tt.add_sensor_noise(np.ones((3, 3)), 0), TypeError, q("add_sensor_noise: rng=0 is invalid")),
    ("add_sensor_noise(image, np.random) (unseeded global state)", lambda: tt.add_sensor_noise(np.ones((3, 3)), np.random), TypeError, q("add_sensor_noise: rng=<module 'numpy.random'")),
    ("add_sensor_noise(image, RandomState(0))", lambda: tt.add_sensor_noise(np.ones((3, 3)), np.random.RandomState(0)), TypeError, q("add_sensor_noise: rng=RandomState")),
    ("add_sensor_noise(image, rng, std=nan)", lambda: tt.add_sensor_noise(np.ones((3, 3)), np.random.default_rng(0), std=NAN), ValueError, q("add_sensor_noise: std=nan is invalid")),
    ("add_sensor_noise(image, rng, std='a')", lambda: tt.add_sensor_noise(np.ones((3, 3)), np.random.default_rng(0), std="a"), ValueError, q("add_sensor_noise: std='a' is invalid")),
    ("add_sensor_noise(image, rng, relative=-1)", lambda: tt.add_sensor_noise(np.ones((3, 3)), np.random.default_rng(0), relative=-1), ValueError, q("add_sensor_noise: relative=-1 is invalid")),
    ("add_sensor_noise(NaN image, rng)", lambda: tt.add_sensor_noise(np.full((3, 3), NAN), np.random.default_rng(0)), ValueError, q("add_sensor_noise: image=") + ".*NaN"),
    ("force_centroid(image, pitch=-1)", lambda: tt.force_centroid(np.ones((3, 3)), pitch=-1), ValueError, q("force_centroid: pitch=-1 is invalid: allowed: a finite number > 0")),
    ("force_centroid(image, pitch=0)", lambda: tt.force_centroid(np.ones((3, 3)), pitch=0), ValueError, q("force_centroid: pitch=0 is invalid")),
    ("force_centroid(image with a negative force)", lambda: tt.force_centroid(np.array([[1.0, -2.0, 0], [0, 0, 0], [0, 0, 0]])), ValueError, q("force_centroid: image=") + ".*allowed: forces \\(N\\) >= 0 \\(its minimum is -2\\)"),
    ("force_centroid(image summing to a negative force)", lambda: tt.force_centroid(-np.ones((3, 3))), ValueError, q("force_centroid: image=") + ".*>= 0"),
    ("force_centroid(NaN image)", lambda: tt.force_centroid(np.full((3, 3), NAN)), ValueError, q("force_centroid: image=") + ".*NaN"),
    ("force_centroid(1-D image)", lambda: tt.force_centroid(np.ones(3)), ValueError, q("force_centroid: image of shape (3,) is invalid: allowed: a 2-D array")),
    ("force_centroid('abc')", lambda: tt.force_centroid("abc"), ValueError, q("force_centroid: image='abc' is invalid")),
    # --- constraints -----------------------------------------------------------------------------------
    ("impedance(r, solimp of 2 numbers)", lambda: constraints.impedance(0.001, (0.9, 0.95)), ValueError, q("impedance: solimp=(0.9, 0.95) is invalid: allowed: (dmin, dmax, width, midpoint, power)")),
    ("impedance(r, solimp with width 0)", lambda: constraints.impedance(0.001, (0.9, 0.95, 0, 0.5, 2)), ValueError, q("impedance: solimp=(0.9, 0.95, 0, 0.5, 2) is invalid")),
    ("impedance(r, solimp with dmax = 1)", lambda: constraints.impedance(0.001, (0.9, 1.0, 0.001, 0.5, 2)), ValueError, q("impedance: solimp=(0.9, 1.0, 0.001, 0.5, 2) is invalid")),
    ("TaxelPadConfig(solimp with dmin > dmax)", lambda: TaxelPadConfig(solimp=(0.99, 0.5, 0.001, 0.5, 2)), ValueError, q("TaxelPadConfig.solimp=(0.99, 0.5, 0.001, 0.5, 2) is invalid") + ".*dmin <= dmax"),
    ("impedance(nan, solimp)", lambda: constraints.impedance(NAN, SOLIMP), ValueError, q("impedance: r=nan is invalid")),
    ("impedance('a', solimp)", lambda: constraints.impedance("a", SOLIMP), ValueError, q("impedance: r='a' is invalid")),
    ("solref_to_bk(solref of 1 number, ...)", lambda: constraints.solref_to_bk((0.02,), SOLIMP, 0, 0.002), ValueError, q("solref_to_bk: solref=(0.02,) is invalid")),
    ("solref_to_bk((0.02, -1), ...) (mixed signs)", lambda: constraints.solref_to_bk((0.02, -1), SOLIMP, 0, 0.002), ValueError, q("solref_to_bk: solref=(0.02, -1) is invalid")),
    ("solref_to_bk((0.02, 0), ...) (dampratio 0)", lambda: constraints.solref_to_bk((0.02, 0), SOLIMP, 0, 0.002), ValueError, q("solref_to_bk: solref=(0.02, 0) is invalid")),
    ("solref_to_bk(..., timestep=0)", lambda: constraints.solref_to_bk((0.02, 1), SOLIMP, 0, 0), ValueError, q("solref_to_bk: timestep=0 is invalid")),
    ("solref_to_bk(..., timestep=nan)", lambda: constraints.solref_to_bk((0.02, 1), SOLIMP, 0, NAN), ValueError, q("solref_to_bk: timestep=nan is invalid")),
    ("solref_to_bk(..., r=[0, 1], ...)", lambda: constraints.solref_to_bk((0.02, 1), SOLIMP, [0, 1], 0.002), ValueError, q("solref_to_bk: r=[0, 1] is invalid")),
    ("solref_to_bk(..., refsafe='yes')", lambda: constraints.solref_to_bk((0.02, 1), SOLIMP, 0, 0.002, refsafe="yes"), ValueError, q("solref_to_bk: refsafe='yes' is invalid")),
    ("constraint_dynamics(None, data)", lambda: constraints.constraint_dynamics(None, pad_model()[1]), TypeError, q("constraint_dynamics: model=None is invalid")),
    ("constraint_dynamics(data, model) (swapped)", lambda: constraints.constraint_dynamics(pad_model()[1], pad_model()[0]), TypeError, q("constraint_dynamics: model=<mujoco._structs.MjData")),
    ("constraint_dynamics(model, data of another model)", lambda: constraints.constraint_dynamics(small_pad_model()[0], pad_model()[1]), ValueError, q("constraint_dynamics: data is invalid: it was made for another model")),
    ("constraint_jacobian(model, data of another model)", lambda: constraints.constraint_jacobian(small_pad_model()[0], pad_model()[1]), ValueError, q("constraint_jacobian: data is invalid")),
    ("inverse_inertia(None, data)", lambda: constraints.inverse_inertia(None, pad_model()[1]), TypeError, q("inverse_inertia: model=None")),
    ("exact_impedance(model, data of another model)", lambda: constraints.exact_impedance(small_pad_model()[0], pad_model()[1]), ValueError, q("exact_impedance: data is invalid")),
    ("force_residual(model, None)", lambda: constraints.force_residual(pad_model()[0], None), TypeError, q("force_residual: data=None")),
    ("ConstraintDynamics.relative_residual(d of the wrong shape)", lambda: constraints.constraint_dynamics(*pad_model()).relative_residual(d=[1, 2, 3]), ValueError, q("relative_residual: d of shape (3,) is invalid")),
    # --- contacts --------------------------------------------------------------------------------------
    ("affinity_allows('1', 1, 1, 1)", lambda: contacts.affinity_allows("1", 1, 1, 1), ValueError, q("affinity_allows: contype_a='1' is invalid: allowed: an integer bit mask")),
    ("affinity_allows(1, 1.5, 1, 1)", lambda: contacts.affinity_allows(1, 1.5, 1, 1), ValueError, q("affinity_allows: conaffinity_a=1.5 is invalid")),
    ("affinity_allows(1, 1, -1, 1)", lambda: contacts.affinity_allows(1, 1, -1, 1), ValueError, q("affinity_allows: contype_b=-1 is invalid")),
    ("affinity_matrix(masks, names with an unknown name)", lambda: contacts.affinity_matrix({"a": (1, 1)}, ["a", "b"]), ValueError, q("affinity_matrix: names ['b'] are invalid")),
    ("affinity_matrix({'a': (1,)})", lambda: contacts.affinity_matrix({"a": (1,)}), ValueError, q("affinity_matrix: masks['a']=(1,) is invalid")),
    ("affinity_matrix([1, 2])", lambda: contacts.affinity_matrix([1, 2]), ValueError, q("affinity_matrix: masks=[1, 2] is invalid")),
    ("overlap_spec(masks, static=['b']) (not a geom)", lambda: contacts.overlap_spec({"a": (1, 1)}, static=["b"]), ValueError, q("overlap_spec: static=['b'] are not geoms")),
    ("overlap_spec(masks, static='ab') (a string)", lambda: contacts.overlap_spec({"ab": (1, 1)}, static="ab"), ValueError, q("overlap_spec: static='ab' is invalid: allowed: a list of geom names")),
    ("overlap_spec(masks, radius=0)", lambda: contacts.overlap_spec({"a": (1, 1)}, radius=0), ValueError, q("overlap_spec: radius=0 is invalid")),
    ("overlap_spec(masks, radius=nan)", lambda: contacts.overlap_spec({"a": (1, 1)}, radius=NAN), ValueError, q("overlap_spec: radius=nan is invalid")),
    ("overlap_spec({'a': (-1, 1)})", lambda: contacts.overlap_spec({"a": (-1, 1)}), ValueError, q("overlap_spec: masks['a'] contype=-1 is invalid")),
    ("overlap_spec({})", lambda: contacts.overlap_spec({}), ValueError, q("overlap_spec: masks={} is invalid")),
    ("overlap_spec({3: (1, 1)})", lambda: contacts.overlap_spec({3: (1, 1)}), ValueError, q("overlap_spec: masks key=3 is invalid")),
    ("contact_matrix(model, data, ['nope'])", lambda: contacts.contact_matrix(*pad_model(), ["nope"]), ValueError, q("contact_matrix: names[0]='nope' is invalid: no geom of that name")),
    ("contact_matrix(model, data, 'pad_backing') (a string)", lambda: contacts.contact_matrix(*pad_model(), "pad_backing"), ValueError, q("contact_matrix: names='pad_backing' is invalid")),
    ("contact_force_on(model, data, 'nope')", lambda: contacts.contact_force_on(*pad_model(), "nope"), ValueError, q("contact_force_on: geom='nope' is invalid")),
    ("contact_force_on(model, data, geom, others=3)", lambda: contacts.contact_force_on(*pad_model(), "pad_backing", 3), ValueError, q("contact_force_on: others=3 is invalid")),
    ("total_force_between(model, data, 'nope', 'pad_backing')", lambda: contacts.total_force_between(*pad_model(), "nope", "pad_backing"), ValueError, q("total_force_between: geom_a='nope' is invalid")),
    ("mixed_friction(model, 'pad_backing', 'nope')", lambda: contacts.mixed_friction(pad_model()[0], "pad_backing", "nope"), ValueError, q("mixed_friction: geom_b='nope' is invalid")),
    ("contact_pairs(None, data)", lambda: contacts.contact_pairs(None, pad_model()[1]), TypeError, q("contact_pairs: model=None is invalid")),
    ("contact_forces(model, data of another model)", lambda: contacts.contact_forces(small_pad_model()[0], pad_model()[1]), ValueError, q("contact_forces: data is invalid")),
    ("geom_name(model, 999)", lambda: contacts.geom_name(pad_model()[0], 999), ValueError, q("geom_name: geom_id=999 is invalid")),
    # --- rendering -------------------------------------------------------------------------------------
    ("render(model, data, width='a')", lambda: rendering.render(*pad_model(), width="a"), ValueError, q("width='a' is invalid: allowed: an integer in [1, 640]")),
    ("render(model, data, width=0)", lambda: rendering.render(*pad_model(), width=0), ValueError, q("width=0 is invalid")),
    ("render(model, data, height=5000)", lambda: rendering.render(*pad_model(), height=5000), ValueError, q("height=5000 is invalid: allowed: an integer in [1, 480]")),
    ("render(model, data, camera='nocam')", lambda: rendering.render(*pad_model(), camera="nocam"), ValueError, q("camera='nocam' is invalid: allowed: a camera of the model ['oblique', 'top']")),
    ("render(model, data, camera=99)", lambda: rendering.render(*pad_model(), camera=99), ValueError, q("camera=99 is invalid")),
    ("render(model, data of another model)", lambda: rendering.render(small_pad_model()[0], pad_model()[1]), ValueError, q("render: data is invalid")),
    ("force_colors(forces, full_scale=0)", lambda: rendering.force_colors(np.ones(3), 0), ValueError, q("full_scale=0 is invalid")),
    ("force_colors(forces, full_scale=nan)", lambda: rendering.force_colors(np.ones(3), NAN), ValueError, q("full_scale=nan is invalid")),
    ("color_taxels(model, data, reader=None)", lambda: rendering.color_taxels(*pad_model(), None), TypeError, q("color_taxels: reader=None is invalid")),
    ("record_with_taxels(..., n_frames=-1, ...)", lambda: rendering.record_with_taxels(*pad_model(), tt.TactileReader(pad_model()[0]), -1, 1), ValueError, q("record_with_taxels: n_frames=-1 is invalid")),
    ("record_with_taxels(..., steps_per_frame=0)", lambda: rendering.record_with_taxels(*pad_model(), tt.TactileReader(pad_model()[0]), 2, 0), ValueError, q("record_with_taxels: steps_per_frame=0 is invalid")),
    ("record_with_taxels(..., control=3)", lambda: rendering.record_with_taxels(*pad_model(), tt.TactileReader(pad_model()[0]), 1, 1, control=3), TypeError, q("record_with_taxels: control=3 is invalid")),
    ("MUJOCO_GL= ; import mujoco, tactile_tutorial; render(...)", lambda: in_subprocess(MUJOCO_FIRST + RENDER_PAD, ""), RuntimeError, gl_fix("MUJOCO_GL ''")),
    ("MUJOCO_GL unset; import mujoco first; env.render()", lambda: in_subprocess(MUJOCO_FIRST + RENDER_ENV, None), RuntimeError, gl_fix()),
    ("MUJOCO_GL= ; mujoco first; render(...) again after a failure", lambda: in_subprocess(MUJOCO_FIRST + RENDER_TWICE, ""), RuntimeError, gl_fix()),
    ("MUJOCO_GL=glfw (no screen); render(...)", lambda: in_subprocess(RENDER_PAD, "glfw"), RuntimeError, gl_fix("MUJOCO_GL='glfw'")),
    ("MUJOCO_GL=bogus; import tactile_tutorial", lambda: in_subprocess("import tactile_tutorial\nresult = 1", "bogus"), RuntimeError, q("MUJOCO_GL='bogus' is invalid") + ".*allowed: egl"),
    # --- objects and the hand --------------------------------------------------------------------------
    ("ObjectShape('x', 'cone', (0.1,), 0.1)", lambda: objects.ObjectShape("x", "cone", (0.1,), 0.1), ValueError, q("ObjectShape.geom='cone' is invalid: allowed: one of")),
    ("ObjectShape(size=(nan,))", lambda: objects.ObjectShape("x", "sphere", (NAN,), 0.1), ValueError, q("ObjectShape.size=(nan,) is invalid: allowed: 1 finite number > 0 (m) for a sphere")),
    ("ObjectShape(size=(-0.1,))", lambda: objects.ObjectShape("x", "sphere", (-0.1,), 0.1), ValueError, q("ObjectShape.size=(-0.1,) is invalid")),
    ("ObjectShape('x', 'box', (0.1,), ...) (a box needs 3)", lambda: objects.ObjectShape("x", "box", (0.1,), 0.1), ValueError, q("ObjectShape.size=(0.1,) is invalid: allowed: 3 finite numbers > 0 (m) for a box")),
    ("ObjectShape(size='a')", lambda: objects.ObjectShape("x", "sphere", "a", 0.1), ValueError, q("ObjectShape.size='a' is invalid")),
    ("ObjectShape(rest_height=nan)", lambda: objects.ObjectShape("x", "sphere", (0.1,), NAN), ValueError, q("ObjectShape.rest_height=nan is invalid")),
    ("ObjectShape(name=3)", lambda: objects.ObjectShape(3, "sphere", (0.1,), 0.1), ValueError, q("ObjectShape.name=3 is invalid")),
    ("ObjectShape(quat=(0, 0, 0, 0))", lambda: objects.ObjectShape("x", "sphere", (0.1,), 0.1, quat=(0, 0, 0, 0)), ValueError, q("ObjectShape.quat=(0, 0, 0, 0) is invalid")),
    ("ObjectShape(yaw_period='a')", lambda: objects.ObjectShape("x", "sphere", (0.1,), 0.1, yaw_period="a"), ValueError, q("ObjectShape.yaw_period='a' is invalid: allowed: None or a number > 0")),
    ("ObjectShape(yaw_period=0)", lambda: objects.ObjectShape("x", "sphere", (0.1,), 0.1, yaw_period=0), ValueError, q("ObjectShape.yaw_period=0 is invalid")),
    ("add_object(spec, 'cube')", lambda: object_on("cube"), ValueError, q("object='cube' is unknown: allowed:")),
    ("add_object(spec, ['sphere'])", lambda: object_on(["sphere"]), ValueError, q("object=['sphere'] is unknown")),
    ("add_object(spec, 'sphere', pos=(nan, 0))", lambda: object_on("sphere", pos=(NAN, 0)), ValueError, q("add_object: pos=(nan, 0) is invalid: allowed: 2 finite numbers")),
    ("add_object(spec, 'sphere', pos=(0,))", lambda: object_on("sphere", pos=(0,)), ValueError, q("add_object: pos=(0,) is invalid")),
    ("add_object(spec, 'sphere', yaw=nan)", lambda: object_on("sphere", yaw=NAN), ValueError, q("add_object: yaw=nan is invalid")),
    ("add_object(spec, 'sphere', friction=(-1, 0, 0))", lambda: object_on("sphere", friction=(-1, 0, 0)), ValueError, q("add_object: friction=(-1, 0, 0) is invalid")),
    ("add_object(spec, 'sphere', contype=-1)", lambda: object_on("sphere", contype=-1), ValueError, q("add_object: contype=-1 is invalid")),
    ("add_object twice on one spec", lambda: (lambda s: (objects.add_object(s, "sphere"), objects.add_object(s, "column")))(hand.hand_scene()), ValueError, q("add_object: name='column': the spec already has an object")),
    ("add_object(None, 'sphere')", lambda: objects.add_object(None, "sphere"), TypeError, q("add_object: spec=None is invalid")),
    ("HandConfig(timestep=0)", lambda: hand.HandConfig(timestep=0), ValueError, q("HandConfig.timestep=0 is invalid: allowed: a finite number > 0 and <= 0.02")),
    ("HandConfig(timestep=nan)", lambda: hand.HandConfig(timestep=NAN), ValueError, q("HandConfig.timestep=nan is invalid")),
    ("HandConfig(timestep=0.05) (past the taxel spring's stability)", lambda: hand.HandConfig(timestep=0.05), ValueError, q("HandConfig.timestep=0.05 is invalid")),
    ("TactileGraspEnv(hand={'timestep': 0.003}) (not a divisor of the 40 ms control step)", lambda: TactileGraspEnv(hand={"timestep": 0.003}), ValueError, q("HandConfig.timestep=0.003 is invalid with frame_skip=None: allowed: a timestep that divides the 0.04 s control step")),
    ("hand_scene({})", lambda: hand.hand_scene({}), TypeError, q("hand_scene: cfg={} is invalid: allowed: a HandConfig")),
    ("add_hand(spec, pos=(0, 0))", lambda: hand.add_hand(mujoco.MjSpec(), pos=(0, 0)), ValueError, q("add_hand: pos=(0, 0) is invalid")),
    ("add_hand twice on one spec", lambda: hand.add_hand(hand.hand_scene()), ValueError, q("add_hand: spec already has a hand")),
    ("HandConfig(finger_kp=nan)", lambda: hand.HandConfig(finger_kp=NAN), ValueError, q("HandConfig.finger_kp=nan is invalid")),
    ("HandConfig(wrist_kp=-1)", lambda: hand.HandConfig(wrist_kp=-1), ValueError, q("HandConfig.wrist_kp=-1 is invalid")),
    ("HandConfig(distal_length='4 cm')", lambda: hand.HandConfig(distal_length="4 cm"), ValueError, q("HandConfig.distal_length='4 cm' is invalid")),
    ("HandConfig(palm_half=(nan, 1, 1))", lambda: hand.HandConfig(palm_half=(NAN, 1, 1)), ValueError, q("HandConfig.palm_half=(nan, 1, 1) is invalid")),
    ("HandConfig(palm_half='abc')", lambda: hand.HandConfig(palm_half="abc"), ValueError, q("HandConfig.palm_half='abc' is invalid")),
    ("HandConfig(joint_range=(1, 0))", lambda: hand.HandConfig(joint_range=(1, 0)), ValueError, q("HandConfig.joint_range=(1, 0) is invalid")),
    ("HandConfig(sensor=3)", lambda: hand.HandConfig(sensor=3), ValueError, q("HandConfig.sensor=3 is invalid")),
    ("HandConfig(sensor={'design': 'gel'})", lambda: hand.HandConfig(sensor={"design": "gel"}), ValueError, q("sensor design='gel' is unknown: allowed: ['mesh_taxel_pad', 'no_sensor', 'tactile_sensor', 'taxel_pad', 'touch_grid', 'touch_site_pad']")),
    ("HandConfig(sensor={'design': ['x']})", lambda: hand.HandConfig(sensor={"design": ["x"]}), ValueError, q("sensor design=['x'] is unknown")),
    ("HandConfig(sensor={'rowz': 3})", lambda: hand.HandConfig(sensor={"rowz": 3}), ValueError, q("unknown fields ['rowz']")),
    ("HandConfig(fingers=())", lambda: hand.HandConfig(fingers=()), ValueError, q("HandConfig.fingers=() is invalid")),
    ("HandConfig(fingers='abc')", lambda: hand.HandConfig(fingers="abc"), ValueError, q("HandConfig.fingers='abc' is invalid")),
    ("HandConfig(fingers=(thumb, thumb))", lambda: hand.HandConfig(fingers=hand.ROBOTIQ_FINGERS[:1] * 2), ValueError, q("distinct names")),
    ("HandConfig(fingers=({'name': 'a'},))", lambda: hand.HandConfig(fingers=({"name": "a"},)), ValueError, q("HandConfig.fingers[0]={'name': 'a'} is invalid: missing fields ['x', 'side']")),
    ("HandConfig(fingers=({'name': 'a', 'x': 0, 'side': 1, 'gain': 2},))", lambda: hand.HandConfig(fingers=({"name": "a", "x": 0, "side": 1, "gain": 2},)), ValueError, q("unknown fields ['gain']")),
    ("HandConfig.from_dict([1])", lambda: hand.HandConfig.from_dict([1]), ValueError, q("hand=[1] is invalid")),
    ("HandConfig.from_dict({'foo': 1})", lambda: hand.HandConfig.from_dict({"foo": 1}), ValueError, q("hand={'foo': 1} is invalid")),
    ("FingerConfig('a b', 0, 1)", lambda: hand.FingerConfig("a b", 0, 1), ValueError, q("FingerConfig.name='a b' is invalid")),
    ("FingerConfig('a', 0, 0)", lambda: hand.FingerConfig("a", 0, 0), ValueError, q("FingerConfig.side=0 is invalid: allowed: +1 or -1")),
    ("FingerConfig('a', 0, True)", lambda: hand.FingerConfig("a", 0, True), ValueError, q("FingerConfig.side=True is invalid")),
    ("FingerConfig('a', nan, 1)", lambda: hand.FingerConfig("a", NAN, 1), ValueError, q("FingerConfig.x=nan is invalid")),
    ("FingerConfig('a', 0, 1, gain_scale=0)", lambda: hand.FingerConfig("a", 0, 1, 0), ValueError, q("FingerConfig.gain_scale=0 is invalid")),
    # --- sensors, schedule, noise, observation, reward -------------------------------------------------
    ("TactileFeatures(stride=0)", lambda: sensors.TactileFeatures(stride=0), ValueError, q("TactileFeatures.stride=0 is invalid")),
    ("TactileFeatures(stride=1.5)", lambda: sensors.TactileFeatures(stride=1.5), ValueError, q("TactileFeatures.stride=1.5 is invalid")),
    ("TactileFeatures(kind='sqrt')", lambda: sensors.TactileFeatures(kind="sqrt"), ValueError, q("TactileFeatures.kind='sqrt' is invalid")),
    ("TactileFeatures(scale=nan)", lambda: sensors.TactileFeatures(scale=NAN), ValueError, q("TactileFeatures.scale=nan is invalid")),
    ("TactileFeatures(scale=True)", lambda: sensors.TactileFeatures(scale=True), ValueError, q("TactileFeatures.scale=True is invalid")),
    ("TaxelPad(config={})", lambda: sensors.TaxelPad(config={}), ValueError, q("TaxelPad.config={} is invalid")),
    ("sensor_from_dict({'design': 'gel'})", lambda: sensors.sensor_from_dict({"design": "gel"}), ValueError, q("sensor design='gel' is unknown")),
    ("sensor_from_dict({'design': 'touch_grid', 'geom': 'mesh'}) (a taxel pad's field on a rigid grid)", lambda: sensors.sensor_from_dict({"design": "touch_grid", "geom": "mesh"}), ValueError, q("unknown fields ['geom']")),
    ("sensor_from_dict({'design': 'touch_grid', 'rows': 0})", lambda: sensors.sensor_from_dict({"design": "touch_grid", "rows": 0}), ValueError, q("TouchGridPad.rows=0 is invalid")),
    ("sensor_from_dict({'design': 'tactile_sensor', 'pitch': -1})", lambda: sensors.sensor_from_dict({"design": "tactile_sensor", "pitch": -1}), ValueError, q("NativeTactilePad.pitch=-1 is invalid")),
    ("sweeps.expand({'grid': {'seed': 3}}) (not a list)", lambda: sweeps.expand({"grid": {"seed": 3}}), ValueError, q("sweep 'sweep': grid.seed=3 is invalid: allowed: a non-empty list")),
    ("sweeps.expand({'grid': {'noise_scale': [-1.0]}})", lambda: sweeps.expand({"grid": {"noise_scale": [-1.0]}}), ValueError, q("sweep 'sweep': run touch_seed0: noise_scale=-1.0 is invalid")),
    ("sweeps.expand({'train': {'n_envz': 3}})", lambda: sweeps.expand({"train": {"n_envz": 3}}), ValueError, q("train keys ['n_envz'] are invalid: allowed: the TrainConfig fields")),
    ("sweeps.expand({'evaluate': {'trials': 0}})", lambda: sweeps.expand({"evaluate": {"trials": 0}}), ValueError, q("evaluate.trials=0 is invalid")),
    ("sweeps.expand({'evaluate': {'noise_scales': 2}})", lambda: sweeps.expand({"evaluate": {"noise_scales": 2}}), ValueError, q("evaluate.noise_scales=2 is invalid")),
    ("sweeps.expand({'evaluate': {'objects': ['cube']}})", lambda: sweeps.expand({"evaluate": {"objects": ["cube"]}}), ValueError, q("evaluate.objects=['cube'] is invalid")),
    ("sweeps.expand({'evaluate': {'conditions': {'x': {'force_sigma': -1}}}})", lambda: sweeps.expand({"evaluate": {"conditions": {"x": {"force_sigma": -1}}}}), ValueError, q("evaluate.conditions.x: ")),
    ("sweeps.expand({'include': 'assets/checkpoints'}) (not a list)", lambda: sweeps.expand({"include": "assets/checkpoints"}), ValueError, q("include='assets/checkpoints' is invalid: allowed: a list of folders")),
    ("sweeps.locate(sweep with include=['nowhere'], root)", lambda: sweeps.locate(sweeps.expand({"include": ["nowhere"]}), "unused"), FileNotFoundError, q("include folder 'nowhere' does not exist")),
    ("sweeps.expand({'also': {'seed': [1]}}) (a table, not a list of them)", lambda: sweeps.expand({"also": {"seed": [1]}}), ValueError, q("also={'seed': [1]} is invalid: allowed: a list of grid tables")),
    ("sweeps.expand({'grid': {'seed': [0]}, 'also': [{'seed': [0]}]}) (the same point twice)", lambda: sweeps.expand({"grid": {"seed": [0]}, "also": [{"seed": [0]}]}), ValueError, q("two runs would share the folder 'touch_seed0'")),
    ("sweeps.expand({'evaluate': {'baselines': ['oracel']}})", lambda: sweeps.expand({"evaluate": {"baselines": ["oracel"]}}), ValueError, q("evaluate.baselines=['oracel'] is invalid: allowed: a list of ['floor', 'oracle', 'decoder_touch', 'decoder_no_touch']")),
    ("sweeps.expand({'evaluate': {'compare': 'stride=2'}}) (no such group)", lambda: sweeps.expand({"evaluate": {"compare": "stride=2"}}), ValueError, q("evaluate.compare='stride=2' is invalid: allowed: one of the sweep's groups")),
    ("statistics.crossing_level([1, 2], [0.9], 0.8) (lengths differ)", lambda: statistics.crossing_level([1, 2], [0.9], 0.8), ValueError, q("crossing_level: levels (2) and success (1) are invalid")),
    ("statistics.crossing_level([2, 1], [0.9, 0.8], 0.8) (decreasing)", lambda: statistics.crossing_level([2, 1], [0.9, 0.8], 0.8), ValueError, q("crossing_level: levels=[2.0, 1.0] is invalid: allowed: increasing levels")),
    ("statistics.drop_difference_interval with unpaired shapes", lambda: __import__("tactile_tutorial.learn.statistics", fromlist=["_"]).drop_difference_interval([[1, 0]], [[1]], [[1, 0]], [[1, 0]]), ValueError, q("are not paired")),
    ("sweeps.expand({'evaluate': {'noise_scales': [1, 1.0]}}) (one level twice)", lambda: sweeps.expand({"evaluate": {"noise_scales": [1, 1.0]}}), ValueError, q("evaluate.noise_scales=[1, 1.0] is invalid: allowed: distinct levels")),
    ("sweeps.expand({'evaluate': {'baselines': [['floor']]}}) (a list in the list)", lambda: sweeps.expand({"evaluate": {"baselines": [["floor"]]}}), ValueError, q("evaluate.baselines=[['floor']] is invalid")),
    ("sweeps.expand({'env': {'touch': True}}) (the arm is a grid key)", lambda: sweeps.expand({"env": {"touch": True}}), ValueError, q("['touch'] in [env] or a grid is invalid")),
    ("sweeps.run(sweep, root, backend='dask')", lambda: sweeps.run(sweeps.expand({}), "unused", backend="dask"), ValueError, q("run: backend='dask' is invalid")),
    ("sensor_from_dict({'design': 'touch_grid', 'view_height': 0})", lambda: sensors.sensor_from_dict({"design": "touch_grid", "view_height": 0}), ValueError, q("TouchGridPad.view_height=0 is invalid")),
    ("fidelity.press(pad, 1, timestep=0)", lambda: fidelity.press(sensors.TaxelPad(), 1, timestep=0), ValueError, q("press: timestep=0 is invalid")),
    ("sweeps.expand({'evaluate': {'conditions': {'clean': {}}}}) (the built-in name)", lambda: sweeps.expand({"evaluate": {"conditions": {"clean": {}}}}), ValueError, q("evaluate.conditions.clean is invalid")),
    ("sweeps.expand({'evaluate': {'conditions': {'x': 0.2}}})", lambda: sweeps.expand({"evaluate": {"conditions": {"x": 0.2}}}), ValueError, q("evaluate.conditions.x: 0.2 is not a table of TactileNoise fields")),
    ("NoSensor(width=0)", lambda: sensors.NoSensor(width=0), ValueError, q("NoSensor.width=0 is invalid")),
    ("TaxelPadConfig(surface='cone')", lambda: TaxelPadConfig(surface="cone"), ValueError, q("TaxelPadConfig.surface='cone' is invalid")),
    ("TaxelPadConfig(readout='pressure')", lambda: TaxelPadConfig(readout="pressure"), ValueError, q("TaxelPadConfig.readout='pressure' is invalid")),
    ("TaxelPadConfig(surface='cylinder', surface_radius=0.005) (more than a quarter turn)", lambda: TaxelPadConfig(surface="cylinder", surface_radius=0.005), ValueError, q("TaxelPadConfig.surface_radius=0.005 is invalid")),
    ("TaxelPadConfig(surface_radius=0)", lambda: TaxelPadConfig(surface_radius=0), ValueError, q("TaxelPadConfig.surface_radius=0 is invalid")),
    ("taxel_cap_vertices(0)", lambda: pads.taxel_cap_vertices(0), ValueError, q("taxel_cap_vertices: size=0 is invalid")),
    ("fidelity.press(pad, load=0)", lambda: fidelity.press(sensors.TaxelPad(), 0), ValueError, q("press: load=0 is invalid")),
    ("fidelity.press(pad, 1, offset=(0,))", lambda: fidelity.press(sensors.TaxelPad(), 1, offset=(0,)), ValueError, q("press: offset=(0,) is invalid")),
    ("fidelity.drag(pad, 1, distance=0.5) (off the rig)", lambda: fidelity.drag(sensors.TaxelPad(), 1, distance=0.5), ValueError, q("drag: distance=0.5 is invalid")),
    ("fidelity.rig_spec(pad, indenter_mass=0)", lambda: fidelity.rig_spec(sensors.TaxelPad(), indenter_mass=0), ValueError, q("rig_spec: indenter_mass=0 is invalid")),
    ("winkler_patch_radius(1, stiffness=0, pitch=0.004)", lambda: fidelity.winkler_patch_radius(1, 0, 0.004), ValueError, q("winkler_patch_radius: stiffness=0 is invalid")),
    ("register_sensor('')", lambda: sensors.register_sensor("")(type("X", (), {})), ValueError, q("register_sensor: name='' is invalid")),
    ("register_sensor('x')(a function)", lambda: sensors.register_sensor("x")(len), TypeError, q("register_sensor('x') decorates") + ".*allowed: a class"),
    ("PhaseSchedule(probe=-1)", lambda: schedule.PhaseSchedule(probe=-1), ValueError, q("probe_steps=-1 is invalid")),
    ("PhaseSchedule(probe=1.5)", lambda: schedule.PhaseSchedule(probe=1.5), ValueError, q("probe_steps=1.5 is invalid")),
    ("PhaseSchedule(grasp=0)", lambda: schedule.PhaseSchedule(grasp=0), ValueError, q("grasp_steps=0, lift_steps=10 are invalid")),
    ("PhaseSchedule(hand_phases=('grab',))", lambda: schedule.PhaseSchedule(hand_phases=("grab",)), ValueError, q("hand_phases=('grab',) is invalid")),
    ("PhaseSchedule().start('grip')", lambda: schedule.PhaseSchedule().start("grip"), ValueError, q("phase='grip' is invalid")),
    ("PhaseSchedule().acts('arm', 'grasp')", lambda: schedule.PhaseSchedule().acts("arm", "grasp"), ValueError, q("actor='arm' is invalid")),
    ("PhaseSchedule().phase_at(-1)", lambda: schedule.PhaseSchedule().phase_at(-1), ValueError, q("step=-1 is invalid")),
    ("PhaseSchedule().phase_at(nan)", lambda: schedule.PhaseSchedule().phase_at(NAN), ValueError, q("step=nan is invalid")),
    ("PhaseSchedule().progress('a')", lambda: schedule.PhaseSchedule().progress("a"), ValueError, q("step='a' is invalid")),
    ("PhaseSchedule().applied(1 phase, 2 rows of actions)", lambda: schedule.PhaseSchedule().applied(["grasp"], np.zeros((2, 10))), ValueError, q("applied: phases (1) and actions of shape (2, 10) are invalid")),
    ("PoseNoise(sigma=(-1, 0, 0))", lambda: noise.PoseNoise(sigma=(-1, 0, 0)), ValueError, q("pose_noise=(-1, 0, 0) is invalid")),
    ("PoseNoise(yaw_sigma=nan)", lambda: noise.PoseNoise(yaw_sigma=NAN), ValueError, q("yaw_noise=nan is invalid")),
    ("PoseNoise(scale=-1)", lambda: noise.PoseNoise(scale=-1), ValueError, q("noise_scale=-1 is invalid")),
    ("PoseNoise(jitter='a')", lambda: noise.PoseNoise(jitter="a"), ValueError, q("estimate_jitter='a' is invalid")),
    ("TactileNoise(force_sigma='a')", lambda: noise.TactileNoise(force_sigma="a"), ValueError, q("TactileNoise.force_sigma='a' is invalid")),
    ("TactileNoise(dead_fraction=-0.1)", lambda: noise.TactileNoise(dead_fraction=-0.1), ValueError, q("TactileNoise.dead_fraction=-0.1 is invalid")),
    ("TactileNoise(gain_sigma=-1)", lambda: noise.TactileNoise(gain_sigma=-1), ValueError, q("TactileNoise.gain_sigma=-1 is invalid")),
    ("TactileNoise(delay=1.0)", lambda: noise.TactileNoise(delay=1.0), ValueError, q("TactileNoise.delay=1.0 is invalid: allowed: 0 or 1")),
    ("TactileNoise(delay=True)", lambda: noise.TactileNoise(delay=True), ValueError, q("TactileNoise.delay=True is invalid")),
    ("TactileNoise.from_dict([0.1])", lambda: noise.TactileNoise.from_dict([0.1]), ValueError, q("tactile_noise=[0.1] is invalid")),
    ("TactileNoise().episode(np.random, (3, 3, 5))", lambda: noise.TactileNoise().episode(np.random, (3, 3, 5)), TypeError, q("TactileNoise.episode: source=<module 'numpy.random'> is invalid")),
    ("Slice(name='')", lambda: observation.Slice("", "d", "1", lambda env: 1, lambda env, f: [0]), ValueError, q("Slice.name='' is invalid")),
    ("Slice(fill=3)", lambda: observation.Slice("x", "d", "1", lambda env: 1, 3), TypeError, q("Slice.fill=3 is invalid")),
    ("RewardConfig(scales={'foo': 1})", lambda: reward.RewardConfig(scales={"foo": 1}), ValueError, q("RewardConfig.scales: unknown terms ['foo']")),
    ("RewardConfig(scales=[1])", lambda: reward.RewardConfig(scales=[1]), ValueError, q("reward scales=[1] is invalid")),
    ("RewardConfig(scales={'lift': nan})", lambda: reward.RewardConfig(scales={"lift": NAN}), ValueError, q("RewardConfig.scales['lift']=nan is invalid")),
    ("RewardConfig(caps={'object_position': -1})", lambda: reward.RewardConfig(caps={"object_position": -1}), ValueError, q("RewardConfig.caps['object_position']=-1 is invalid")),
    ("RewardConfig(caps={'object_position': nan})", lambda: reward.RewardConfig(caps={"object_position": NAN}), ValueError, q("RewardConfig.caps['object_position']=nan is invalid")),
    ("RewardConfig(contact_threshold=nan)", lambda: reward.RewardConfig(contact_threshold=NAN), ValueError, q("RewardConfig.contact_threshold=nan is invalid")),
    ("RewardConfig(lift_full_height=0)", lambda: reward.RewardConfig(lift_full_height=0), ValueError, q("RewardConfig.lift_full_height=0 is invalid")),
    ("RewardConfig().replace(foo=1)", lambda: reward.RewardConfig().replace(foo=1), ValueError, q("unknown terms ['foo']")),
    ("RewardConfig().weigh({'contact': 1}) (terms missing)", lambda: reward.RewardConfig().weigh({"contact": 1}), ValueError, q("weigh: raw={'contact': 1} is invalid") + ".*missing"),
    ("RewardConfig().weigh_array(raw of shape (3, 2))", lambda: reward.RewardConfig().weigh_array(np.zeros((3, 2))), ValueError, q("weigh_array: raw of shape (3, 2) is invalid: allowed: (steps, 7)")),
    ("Term(name='x', scale=nan)", lambda: reward.Term("x", "m", NAN, lambda s: 0.0), ValueError, q("Term.scale=nan is invalid")),
    ("Term(raw=3)", lambda: reward.Term("x", "m", 1.0, 3), TypeError, q("Term.raw=3 is invalid")),
    ("add_term(an existing term)", lambda: reward.add_term(reward.DEFINITIONS["contact"]), ValueError, q("term=Term(name='contact'") + ".*not one of"),
    # --- rollout and recording -------------------------------------------------------------------------
    ("rollout(env, policy, 0, record=('obs',))", lambda: rollout.rollout(env(), planned_pose_policy, 0, record=("obs",)), ValueError, q("record=('obs',) is invalid: unknown ['obs']")),
    ("rollout(env, policy, 0, record='actions')", lambda: rollout.rollout(env(), planned_pose_policy, 0, record="actions"), ValueError, q("record='actions' is invalid") + ".*\\['actions'\\]"),
    ("rollout(env, policy, 0, record=3)", lambda: rollout.rollout(env(), planned_pose_policy, 0, record=3), ValueError, q("record=3 is invalid")),
    ("rollout(env, policy, 0, record=('frames',)) without frames=", lambda: rollout.rollout(env(), planned_pose_policy, 0, record=("frames",)), ValueError, q("record=('frames',) is invalid")),
    ("rollout(env, policy, 0, frames=0)", lambda: rollout.rollout(env(), planned_pose_policy, 0, frames=0), ValueError, q("frames=0 is invalid")),
    ("rollout(env, policy, 0, frames=['a'])", lambda: rollout.rollout(env(), planned_pose_policy, 0, frames=["a"]), ValueError, q("frames=['a'] is invalid")),
    ("rollout(env without render_mode, policy, 0, frames=5)", lambda: rollout.rollout(env(), planned_pose_policy, 0, frames=5), ValueError, q("frames=5 is invalid for an env with render_mode=None")),
    ("rollout(env, policy, start=3)", lambda: rollout.rollout(env(), planned_pose_policy, start=3), ValueError, q("rollout: start=int is invalid: allowed: None or the result of a rollout with keep_state=True")),
    ("rollout(env, policy, start=a result without its state)", lambda: rollout.rollout(env(), planned_pose_policy, start=rollout.rollout(env(), planned_pose_policy, 0, stop_at=2)), ValueError, q("rollout: start=dict is invalid: allowed: None or the result of a rollout with keep_state=True")),
    ("rollout(env, policy, start=..., record=True)", lambda: rollout.rollout(env(), planned_pose_policy, start=rollout.rollout(env(), planned_pose_policy, 0, stop_at=2, keep_state=True), record=True), ValueError, q("rollout: start is invalid with a wrapped env, record or frames")),
    ("rollout(env, 3, 0)", lambda: rollout.rollout(env(), 3, 0), TypeError, q("policy=3 is invalid")),
    ("rollout(env, policy, 0, stop_at=-1)", lambda: rollout.rollout(env(), planned_pose_policy, 0, stop_at=-1), ValueError, q("rollout: stop_at=-1 is invalid")),
    ("rollout(env, policy, 0, stop_at='a')", lambda: rollout.rollout(env(), planned_pose_policy, 0, stop_at="a"), ValueError, q("rollout: stop_at='a' is invalid")),
    ("rollout(env, policy, 0, options=[1])", lambda: rollout.rollout(env(), planned_pose_policy, 0, options=[1]), ValueError, q("options=[1] is invalid")),
    ("rollout(None, policy, 0)", lambda: rollout.rollout(None, planned_pose_policy, 0), TypeError, q("rollout: env=None is invalid")),
    ("rollout(env, a policy returning 3 actions, 0)", lambda: rollout.rollout(env(), lambda o, e: np.zeros(3), 0), ValueError, q("action has shape (3,)")),
    ("DecisionRecorder(env).arrays(objects='sphere')", lambda: recording.DecisionRecorder(env()).arrays("sphere"), ValueError, q("objects='sphere' is invalid") + ".*\\['sphere'\\]"),
    ("EpisodeRecorder(None)", lambda: recording.EpisodeRecorder(None), TypeError, q("EpisodeRecorder: env=None is invalid")),
    # --- statistics, learning curves, the decoder baseline, budgets -----------------------------------
    ("wilson_interval(5, 3) (k > n)", lambda: statistics.wilson_interval(5, 3), ValueError, q("wilson_interval: successes=5 is invalid: allowed: an integer >= 0 and <= 3")),
    ("wilson_interval(-1, 3)", lambda: statistics.wilson_interval(-1, 3), ValueError, q("wilson_interval: successes=-1 is invalid")),
    ("wilson_interval(0, 0)", lambda: statistics.wilson_interval(0, 0), ValueError, q("wilson_interval: n=0 is invalid")),
    ("wilson_interval(1, 2.5)", lambda: statistics.wilson_interval(1, 2.5), ValueError, q("wilson_interval: n=2.5 is invalid")),
    ("wilson_interval(1.5, 3)", lambda: statistics.wilson_interval(1.5, 3), ValueError, q("wilson_interval: successes=1.5 is invalid")),
    ("wilson_interval(1, 2, z=-1)", lambda: statistics.wilson_interval(1, 2, z=-1), ValueError, q("wilson_interval: z=-1 is invalid")),
    ("wilson_interval(1, 2, z=nan)", lambda: statistics.wilson_interval(1, 2, z=NAN), ValueError, q("wilson_interval: z=nan is invalid")),
    ("compare_arms(0, 0, 1, 2) (n_a = 0)", lambda: statistics.compare_arms(0, 0, 1, 2), ValueError, q("compare_arms: n_a=0 is invalid")),
    ("compare_arms(1, 2, 0, 0) (n_b = 0)", lambda: statistics.compare_arms(1, 2, 0, 0), ValueError, q("compare_arms: n_b=0 is invalid")),
    ("compare_arms(5, 2, 1, 2) (k > n)", lambda: statistics.compare_arms(5, 2, 1, 2), ValueError, q("compare_arms: successes_a=5 is invalid")),
    ("compare_arms(1, 2, -1, 2)", lambda: statistics.compare_arms(1, 2, -1, 2), ValueError, q("compare_arms: successes_b=-1 is invalid")),
    ("fit_line([1, 2, 3], [1, 2])", lambda: statistics.fit_line([1, 2, 3], [1, 2]), ValueError, q("fit_line: x and y of lengths 3 and 2 are invalid")),
    ("fit_line([], [])", lambda: statistics.fit_line([], []), ValueError, q("fit_line: x and y of lengths 0 and 0 are invalid")),
    ("fit_line([1, nan], [1, 2])", lambda: statistics.fit_line([1, NAN], [1, 2]), ValueError, q("fit_line: x=[1, nan] is invalid")),
    ("seed_permutation_test([], [1])", lambda: statistics.seed_permutation_test([], [1]), ValueError, q("seed_permutation_test: rates_a (0 seeds)")),
    ("seed_permutation_test([nan], [1])", lambda: statistics.seed_permutation_test([NAN], [1]), ValueError, q("seed_permutation_test: rates_a=[nan] is invalid")),
    ("seed_permutation_test(30 seeds, 30 seeds) (would run for years)", lambda: statistics.seed_permutation_test([0.5] * 30, [0.5] * 30), ValueError, q("seed_permutation_test: 30 and 30 seeds are invalid") + ".*relabellings"),
    ("converged_at(steps, returns, window=10)", lambda: learning_curves.converged_at(STEPS, RETURNS, window=10), ValueError, q("window=10 is invalid: allowed: >= 1000 steps")),
    ("converged_at(steps, returns, window='a')", lambda: learning_curves.converged_at(STEPS, RETURNS, window="a"), ValueError, q("window='a' is invalid")),
    ("converged_at(steps, returns, tolerance=-1)", lambda: learning_curves.converged_at(STEPS, RETURNS, tolerance=-1), ValueError, q("converged_at: tolerance=-1 is invalid")),
    ("converged_at(steps, returns, tolerance=nan)", lambda: learning_curves.converged_at(STEPS, RETURNS, tolerance=NAN), ValueError, q("converged_at: tolerance=nan is invalid")),
    ("converged_at(steps, returns, smooth=0)", lambda: learning_curves.converged_at(STEPS, RETURNS, smooth=0), ValueError, q("converged_at: smooth=0 is invalid")),
    ("converged_at(10 steps, 5000 returns)", lambda: learning_curves.converged_at(STEPS[:10], RETURNS, smooth=5), ValueError, q("converged_at: steps (10) and returns ((5000,)) are invalid")),
    ("converged_at(steps in decreasing order, returns)", lambda: learning_curves.converged_at(STEPS[::-1], RETURNS), ValueError, q("converged_at: steps are invalid: allowed: non-decreasing")),
    ("binned(steps, values, width=0)", lambda: learning_curves.binned(STEPS, RETURNS, width=0), ValueError, q("binned: width=0 is invalid")),
    ("binned(3 steps, 5000 values)", lambda: learning_curves.binned(STEPS[:3], RETURNS), ValueError, q("binned: steps (3) and values ((5000,)) are invalid")),
    ("binned([], [])", lambda: learning_curves.binned([], []), ValueError, q("binned: steps=[] is invalid")),
    ("moving_average(x, 0)", lambda: learning_curves.moving_average(RETURNS, 0), ValueError, q("moving_average: n=0 is invalid")),
    ("moving_average(2-D x, 3)", lambda: learning_curves.moving_average(np.ones((3, 3)), 3), ValueError, q("moving_average: x of shape (3, 3) is invalid")),
    ("locate_phases(steps, returns, smooth=0)", lambda: learning_curves.locate_phases(STEPS, RETURNS, smooth=0), ValueError, q("locate_phases: smooth=0 is invalid")),
    ("locate_phases(steps, returns, low=0.9, high=0.1)", lambda: learning_curves.locate_phases(STEPS, RETURNS, low=0.9, high=0.1), ValueError, q("locate_phases: low=0.9, high=0.1 are invalid")),
    ("locate_phases(steps, returns, end_fraction=0)", lambda: learning_curves.locate_phases(STEPS, RETURNS, end_fraction=0), ValueError, q("locate_phases: end_fraction=0 is invalid")),
    ("seed_curves([])", lambda: learning_curves.seed_curves([]), ValueError, q("seed_curves: runs=[] is invalid")),
    ("decoder_baseline(True, n_fit=0)", lambda: information.decoder_baseline(True, n_fit=0, n_eval=1), ValueError, q("decoder_baseline: n_fit=0 is invalid: allowed: an integer >= 5")),
    ("decoder_baseline(True, n_fit=2.5)", lambda: information.decoder_baseline(True, n_fit=2.5, n_eval=1), ValueError, q("decoder_baseline: n_fit=2.5 is invalid")),
    ("decoder_baseline(True, n_fit=20, n_eval=0)", lambda: information.decoder_baseline(True, n_fit=20, n_eval=0), ValueError, q("decoder_baseline: n_eval=0 is invalid")),
    ("decoder_baseline(True, model='svm')", lambda: information.decoder_baseline(True, model="svm"), ValueError, q("decoder_baseline: model='svm' is invalid: allowed: one of ['knn', 'ridge']")),
    ("decoder_baseline('yes')", lambda: information.decoder_baseline("yes"), ValueError, q("decoder_baseline: touch='yes' is invalid")),
    ("results.baseline_row('median')", lambda: __import__("tactile_tutorial.lab.results", fromlist=["x"]).baseline_row("median", 1), ValueError, q("baseline_row: label='median' is invalid: allowed: one of ['trust the estimate (scripted floor)'")),
    ("GraspPhysics.step(0) (silently one substep before)", lambda: env().physics.step(0), ValueError, q("GraspPhysics.step: n=0 is invalid: allowed: an integer >= 1")),
    ("decoder_baseline(True, n_fit=10**7)", lambda: information.decoder_baseline(True, n_fit=10**7), ValueError, q("decoder_baseline: n_fit=10000000 is invalid: allowed: an integer >= 5 and <= 1,000,000")),
    ("decoder_baseline(True, seed=seeds.DECODER_FIT) (scored on its own fitting seeds)", lambda: information.decoder_baseline(True, n_fit=5, seed=seeds.DECODER_FIT), ValueError, q("decoder_baseline: seed=2000000 is invalid: allowed: evaluation seeds outside the fitting range")),
    ("TrainConfig(seed=1000) (training seeds would leave their range)", lambda: TrainConfig(seed=1000), ValueError, q("TrainConfig.seed=1000 is invalid: allowed: an integer >= 0 and <= 999")),
    ("TrainConfig(n_validation=20000)", lambda: TrainConfig(n_validation=20000), ValueError, q("TrainConfig.n_validation=20000 is invalid: allowed: an integer >= 0 and <= 10000")),
    ("decoder_baseline(True, n_fit=20, n_eval=1, seed=-1)", lambda: information.decoder_baseline(True, n_fit=20, n_eval=1, seed=-1), ValueError, q("decoder_baseline: seed=-1 is invalid")),
    ("decoder_baseline(True, n_fit=20, n_eval=1, objekt='x')", lambda: information.decoder_baseline(True, n_fit=20, n_eval=1, objekt="x"), TypeError, q("unexpected keyword argument 'objekt'")),
    ("decision_point_dataset(env, -1)", lambda: information.decision_point_dataset(env(), -1), ValueError, q("decision_point_dataset: n_episodes=-1 is invalid")),
    ("decision_point_dataset(env, 2, options=[{}]) (one dict for two episodes)", lambda: information.decision_point_dataset(env(), 2, options=[{}]), ValueError, q("decision_point_dataset: options=[{}] is invalid: allowed: None or a list of n_episodes=2")),
    ("decision_point_dataset(env, 1, options=[{'objekt': 'sphere'}])", lambda: information.decision_point_dataset(env(), 1, options=[{"objekt": "sphere"}]), ValueError, q("unknown keys ['objekt']")),
    ("decision_point_dataset(env, 1, lag=100) (past the episode)", lambda: information.decision_point_dataset(env(), 1, lag=100), ValueError, q("decision_point_dataset: lag=100 is invalid: allowed: an integer >= 0 and <= 23")),
    ("RidgeModel.fit(X, Y of other rows)", lambda: information.RidgeModel.fit(np.ones((4, 2)), np.ones((3, 2))), ValueError, q("RidgeModel.fit: X of shape (4, 2) and Y of shape (3, 2) are invalid")),
    ("NearestNeighbours.fit(X, Y, k=10) with 4 rows", lambda: information.NearestNeighbours.fit(np.eye(4), np.ones((4, 2)), k=10), ValueError, q("NearestNeighbours.fit: k=10 is invalid")),
    ("RecenterController(model, base=3)", lambda: information.RecenterController(information.RidgeModel(np.zeros(1), np.ones(1), np.zeros((3, 2))), base=3), TypeError, q("RecenterController: base=3 is invalid: allowed: None or a policy")),
    ("RecenterController(3)", lambda: information.RecenterController(3), TypeError, q("RecenterController: model=3 is invalid")),
    ("tt.budget(full='a', fast=1)", lambda: tt.budget(full="a", fast=1), ValueError, q("budget: full='a', fast=1 are invalid")),
    ("tt.budget(full=100, fast='10')", lambda: tt.budget(full=100, fast="10"), ValueError, q("budget: full=100, fast='10' are invalid")),
    ("tt.budget(full=True, fast=10)", lambda: tt.budget(full=True, fast=10), ValueError, q("budget: full=True, fast=10 are invalid")),
    ("tt.budget(full=[1, 2], fast=(1,)) (a list and a tuple)", lambda: tt.budget(full=[1, 2], fast=(1,)), ValueError, q("budget: full=[1, 2], fast=(1,) are invalid")),
    ("tt.budget(full=nan, fast=1)", lambda: tt.budget(full=NAN, fast=1), ValueError, q("budget: full=nan, fast=1 are invalid")),
    ("tt.budget(full=1, fast=1, name=3)", lambda: tt.budget(full=1, fast=1, name=3), ValueError, q("budget: name=3 is invalid")),
    ("tt.budget(full=1, fast=1, verbose='no')", lambda: tt.budget(full=1, fast=1, verbose="no"), ValueError, q("budget: verbose='no' is invalid")),
    # --- library edges: empty inputs, foreign data, absurd sizes -----------------------------------------
    ("TactileReader(model).read(None)", lambda: tt.TactileReader(pad_model()[0]).read(None), TypeError, q("TactileReader('pad').read: data=None is invalid: allowed: a mujoco.MjData")),
    ("TactileReader(model).read(data of another model)", lambda: tt.TactileReader(pad_model()[0]).read(small_pad_model()[1]), ValueError, q("TactileReader('pad').read: data is invalid: it was made for another model") + ".*" + q("allowed: mujoco.MjData(model) of this model")),
    ("TactileReader(model).read_shear(None)", lambda: tt.TactileReader(pad_model()[0]).read_shear(None), TypeError, q("TactileReader('pad').read_shear: data=None is invalid")),
    ("load_policy(a shipped run, None)", lambda: module("learn.evaluation").load_policy("assets/checkpoints/touch_seed0", None), TypeError, q("load_policy: env=None is invalid: allowed: a TactileGraspEnv (or a wrapper of one)")),
    ("load_policy(a shipped run, env, expected_digest=123)", lambda: module("learn.evaluation").load_policy("assets/checkpoints/touch_seed0", env(), expected_digest=123), ValueError, q("load_policy: expected_digest=123 is invalid: allowed: None or a sha256 digest, 64 hex digits")),
    ("load_policy(a shipped run, env, other_physics='yes')", lambda: module("learn.evaluation").load_policy("assets/checkpoints/touch_seed0", env(), other_physics="yes"), ValueError, q("load_policy: other_physics='yes' is invalid: allowed: True or False")),
    ("env.set_state({})", lambda: E().set_state({}), ValueError, q("set_state: state={} is invalid: missing keys ['started', 'rng']; allowed: a dict from env.get_state()")),
    ("env.set_state({'started': True, 'rng': ...}) (an episode's keys missing)", lambda: (lambda e: e.set_state({"started": True, "rng": e.np_random.bit_generator.state}))(E()), ValueError, q("missing keys ['object', 'physics', 'step', 'held', 'estimate'")),
    ("env.set_state(None)", lambda: E().set_state(None), TypeError, q("set_state: state=None is invalid: allowed: a dict from env.get_state()")),
    ("bootstrap_interval(outcomes, seed=-1)", lambda: statistics.bootstrap_interval(np.ones((2, 5)), seed=-1), ValueError, q("bootstrap_interval: seed=-1 is invalid: allowed: an integer >= 0")),
    ("bootstrap_interval(outcomes, n_boot=10**10)", lambda: statistics.bootstrap_interval(np.ones((2, 5)), n_boot=10**10), ValueError, q("bootstrap_interval: n_boot=10000000000 is invalid: allowed: an integer >= 100 and <= 1,000,000")),
    ("drop_difference_interval(..., seed=None)", lambda: statistics.drop_difference_interval(*[np.ones((2, 5))] * 4, seed=None), ValueError, q("drop_difference_interval: seed=None is invalid")),
    ("moving_average([], 3)", lambda: learning_curves.moving_average([], 3), ValueError, q("moving_average: x of shape (0,) is invalid: allowed: a 1-D array of at least one number")),
    ("seed_curves([{}])", lambda: learning_curves.seed_curves([{}]), ValueError, q("seed_curves: runs[0]={} is invalid: allowed: a run of runs.load_logs whose 'episodes' log holds")),
    ("TactileGraspEnv(probe_steps=10**9)", lambda: E(probe_steps=10**9), ValueError, q("probe_steps=1000000000 is invalid: allowed: an integer >= 0 and <= 975 (an episode's phases take at most MAX_EPISODE_STEPS = 1000 control steps")),
    ("TactileGraspEnv(hand={'sensor': {'rows': 10}}) (longer than the fingertip)", lambda: E(hand={"sensor": {"rows": 10}}), ValueError, q("HandConfig.sensor: rows=10 at pitch=0.0045 is invalid on this hand: the pad would be 45 mm long") + ".*" + q("allowed: at most 8 rows and 5 columns at this 4.5 mm pitch")),
    ("TactileGraspEnv(hand={'sensor': {'cols': 6}}) (two fingers' pads overlap)", lambda: E(hand={"sensor": {"cols": 6}}), ValueError, q("HandConfig.sensor: cols=6 at pitch=0.0045 is invalid on this hand") + ".*overlap.*" + q("at most 8 rows and 5 columns")),
    ("TactileGraspEnv(reward={'contact': 1e308})", lambda: E(reward={"contact": 1e308}), ValueError, q("RewardConfig.scales['contact']=1e+308 is invalid: allowed: a finite number >= -1e+06 and <= 1e+06")),
    ("RewardConfig(scales={'success': -1e308})", lambda: reward.RewardConfig(scales={"success": -1e308}), ValueError, q("RewardConfig.scales['success']=-1e+308 is invalid")),
    ("TactileGraspEnv(tactile_noise={'force_sigma': 1e308})", lambda: E(tactile_noise={"force_sigma": 1e308}), ValueError, q("TactileNoise.force_sigma=1e+308 is invalid: allowed: a finite number >= 0 and <= 100")),
    ("TactileNoise(gain_sigma=1e308)", lambda: noise.TactileNoise(gain_sigma=1e308), ValueError, q("TactileNoise.gain_sigma=1e+308 is invalid: allowed: a finite number >= 0 and <= 100")),
    ("tactile_heatmap(ax, np.zeros((0, 0)))", lambda: (lambda p: p.tactile_heatmap(p.plt.figure().add_subplot(), np.zeros((0, 0))))(module("show.plots")), ValueError, q("tactile_heatmap: image of shape (0, 0) is invalid: allowed: a 2-D tactile image (rows, cols)")),
    ("tactile_heatmap(ax, [])", lambda: (lambda p: p.tactile_heatmap(p.plt.figure().add_subplot(), []))(module("show.plots")), ValueError, q("tactile_heatmap: image of shape (0,) is invalid")),
    ("heatmap_grid({})", lambda: module("show.plots").heatmap_grid({}), ValueError, q("heatmap_grid: grid={} is invalid: allowed: a non-empty dict of row title -> {column title -> 2-D tactile image}")),
    ("heatmap_grid(rows with other columns)", lambda: module("show.plots").heatmap_grid({"a": {"x": np.ones((2, 2))}, "b": {"y": np.ones((2, 2))}}), ValueError, q("heatmap_grid: grid['b'] has the columns ['y']: allowed: the same column titles in every row, ['x']")),
    ("heatmap_row({})", lambda: module("show.plots").heatmap_row({}), ValueError, q("heatmap_row: images={} is invalid: allowed: a non-empty dict of title -> 2-D tactile image")),
    ("heatmap_row({'a': np.zeros((0, 0))})", lambda: module("show.plots").heatmap_row({"a": np.zeros((0, 0))}), ValueError, q("heatmap_row: images['a'] of shape (0, 0) is invalid")),
    ("frames_and_heatmaps({}, {})", lambda: module("show.plots").frames_and_heatmaps({}, {}), ValueError, q("frames_and_heatmaps: images={} is invalid: allowed: a non-empty dict")),
    ("frames_and_heatmaps({}, {'a': image}) (no frame for 'a')", lambda: module("show.plots").frames_and_heatmaps({}, {"a": np.ones((3, 5))}), ValueError, q("frames_and_heatmaps: frames={} is invalid: allowed: a dict of the titles of images ['a']")),
    ("heatmap_rgb(np.zeros((0, 0)), 1.0, 10)", lambda: module("show.plots").heatmap_rgb(np.zeros((0, 0)), 1.0, 10), ValueError, q("heatmap_rgb: image of shape (0, 0) is invalid")),
    ("heatmap_rgb(3x5 image, 1.0, height=0)", lambda: module("show.plots").heatmap_rgb(np.ones((3, 5)), 1.0, 0), ValueError, q("heatmap_rgb: height=0 is invalid: allowed: an integer >= 3")),
    ("side_by_side()", lambda: module("show.plots").side_by_side(), ValueError, q("side_by_side: pictures=() is invalid: allowed: one or more RGB pictures")),
    ("plot_taxel_traces(ax, [], [])", lambda: (lambda p: p.plot_taxel_traces(p.plt.figure().add_subplot(), [], []))(module("show.plots")), ValueError, q("plot_taxel_traces: images of shape (0,) is invalid: allowed: a (steps, rows, cols) array")),
    ("plot_taxel_traces(ax, 3 times, 4 images)", lambda: (lambda p: p.plot_taxel_traces(p.plt.figure().add_subplot(), np.arange(3), np.ones((4, 3, 5))))(module("show.plots")), ValueError, q("plot_taxel_traces: times of shape (3,) and images of shape (4, 3, 5) are invalid")),
    ("plot_reward_terms(ax, {}, [])", lambda: (lambda p: p.plot_reward_terms(p.plt.figure().add_subplot(), {}, []))(module("show.plots")), ValueError, q("plot_reward_terms: terms={} is invalid: allowed: a (steps, n) array of numbers")),
    ("plot_reward_terms(ax, terms of 7 columns, 3 names)", lambda: (lambda p: p.plot_reward_terms(p.plt.figure().add_subplot(), np.zeros((4, 7)), ["a", "b", "c"]))(module("show.plots")), ValueError, q("plot_reward_terms: names=['a', 'b', 'c'] is invalid: allowed: 7 term names")),
    ("sweep_curves(ax, {})", lambda: module("lab.sweep_plots").sweep_curves(module("show.plots").plt.figure().add_subplot(), {}), ValueError, q("sweep_curves: results={} is invalid: allowed: a sweep's results (its results.json, from sweeps.score) with the keys ['noise_scales', 'curves']")),
    ("sweep_advantage(ax, {'noise_scales': [], 'advantage': {}})", lambda: module("lab.sweep_plots").sweep_advantage(module("show.plots").plt.figure().add_subplot(), {"noise_scales": [], "advantage": {}}), ValueError, q("sweep_advantage: results['noise_scales']=[] is invalid: allowed: a non-empty list")),
    ("where_touch_pays({})", lambda: module("lab.sweep_plots").where_touch_pays({}), ValueError, q("where_touch_pays: results={} is invalid: allowed: a sweep's results")),
    ("condition_bars(ax, {})", lambda: module("lab.sweep_plots").condition_bars(module("show.plots").plt.figure().add_subplot(), {}), ValueError, q("condition_bars: results={} is invalid: allowed: a sweep's results")),
    ("frame_with_heatmap_row(frame, {}, 1.0)", lambda: module("show.plots").frame_with_heatmap_row(np.zeros((40, 60, 3), np.uint8), {}, 1.0), ValueError, q("frame_with_heatmap_row: images={} is invalid: allowed: a non-empty list of 2-D tactile images")),
    ("video_with_heatmap([], [], 1.0)", lambda: module("show.plots").video_with_heatmap([], [], 1.0), ValueError, q("video_with_heatmap: frames=[] is invalid: allowed: a non-empty list of RGB frames")),
    # --- the CLI (argparse and the library's own checks; cli.py is not edited here) --------------------
    ("cli: train --touch maybe", lambda: cli("train", "--touch", "maybe", "--out", "run"), SystemExit, q("--touch 'maybe' is invalid: allowed: on, off")),
    ("cli: train without --touch", lambda: cli("train", "--out", "run"), SystemExit, q("the following arguments are required: --touch")),
    ("cli: sweep missing.toml", lambda: cli("sweep", "missing.toml"), SystemExit, q("sweep file 'missing.toml' does not exist")),
    ("cli: sweep FILE --backend spark", lambda: cli("sweep", "sweeps/tiny.toml", "--backend", "spark"), SystemExit, q("argument --backend: invalid choice: 'spark'")),
    ("cli: sweep FILE --jobs 0", lambda: cli("sweep", "sweeps/tiny.toml", "--jobs", "0"), SystemExit, q("argument --jobs: '0' is invalid: allowed: an integer >= 1")),
    ("cli: train --seed -1", lambda: cli(*TRAIN, "--seed", "-1"), SystemExit, q("argument --seed: '-1' is invalid: allowed: an integer >= 0")),
    ("cli: train --seed 1.5", lambda: cli(*TRAIN, "--seed", "1.5"), SystemExit, q("argument --seed: invalid int value: '1.5'")),
    ("cli: train --steps 0", lambda: cli(*TRAIN, "--steps", "0"), SystemExit, q("argument --steps: '0' is invalid")),
    ("cli: train --n-envs 0", lambda: cli(*TRAIN, "--n-envs", "0"), SystemExit, q("--n-envs: TrainConfig.n_envs=0 is invalid")),
    ("cli: train --learning-rate fast", lambda: cli(*TRAIN, "--learning-rate", "fast"), SystemExit, q("argument --learning-rate: invalid float value: 'fast'")),
    ("cli: train --clip-range -1", lambda: cli(*TRAIN, "--clip-range", "-1"), SystemExit, q("--clip-range: TrainConfig.clip_range=-1.0 is invalid")),
    ("cli: train --gamma nan", lambda: cli(*TRAIN, "--gamma", "nan"), SystemExit, q("argument --gamma: 'nan' is invalid: allowed: a finite number")),
    ("cli: train --objects banana", lambda: cli(*TRAIN, "--objects", "banana"), SystemExit, q("--objects: TrainConfig.objects=['banana'] is invalid")),
    ("cli: train --train-kwargs '{\"lr\": 0.1}'", lambda: cli(*TRAIN, "--train-kwargs", '{"lr": 0.1}'), SystemExit, q("unknown fields ['lr']")),
    ("cli: train --train-kwargs '{\"learning_rate\": \"fast\"}'", lambda: cli(*TRAIN, "--train-kwargs", '{"learning_rate": "fast"}'), SystemExit, q("learning_rate='fast' is invalid")),
    ("cli: train --env-kwargs '{bad json'", lambda: cli(*TRAIN, "--env-kwargs", "{bad json"), SystemExit, q("--env-kwargs") + ".*not valid JSON"),
    ("cli: train --env-kwargs '[1, 2]'", lambda: cli(*TRAIN, "--env-kwargs", "[1, 2]"), SystemExit, q("--env-kwargs") + ".*allowed: a JSON object"),
    ("cli: train --env-kwargs '{\"probe_stepz\": 8}'", lambda: cli(*TRAIN, "--env-kwargs", '{"probe_stepz": 8}'), SystemExit, q("unknown TactileGraspEnv arguments ['probe_stepz']")),
    ("cli: train --env-kwargs '{\"object\": \"sphere\"}'", lambda: cli(*TRAIN, "--env-kwargs", '{"object": "sphere"}'), SystemExit, q("'object' is set by --objects")),
    ("cli: train --env-kwargs '{\"success_height\": -1}'", lambda: cli(*TRAIN, "--env-kwargs", '{"success_height": -1}'), SystemExit, q("success_height=-1 is invalid")),
    ("cli: train --env-kwargs '{\"frame_skip\": 2.5}'", lambda: cli(*TRAIN, "--env-kwargs", '{"frame_skip": 2.5}'), SystemExit, q("frame_skip=2.5 is invalid")),
    ("cli: train --env-kwargs '{\"lift_height\": NaN}'", lambda: cli(*TRAIN, "--env-kwargs", '{"lift_height": NaN}'), SystemExit, q("lift_height=nan is invalid")),
    ("cli: train --env-kwargs '{\"reward\": {\"contact\": NaN}}'", lambda: cli(*TRAIN, "--env-kwargs", '{"reward": {"contact": NaN}}'), SystemExit, q("RewardConfig.scales['contact']=nan is invalid")),
    ("cli: train --env-kwargs '{\"hand\": {\"sensor\": {\"size\": \"1\"}}}'", lambda: cli(*TRAIN, "--env-kwargs", '{"hand": {"sensor": {"size": "1"}}}'), SystemExit, q("TaxelPadConfig.size='1' is invalid")),
    ("cli: train --env-kwargs '{\"hand\": {\"sensor\": {\"friction\": [NaN, 0, 0]}}}'", lambda: cli(*TRAIN, "--env-kwargs", '{"hand": {"sensor": {"friction": [NaN, 0, 0]}}}'), SystemExit, q("TaxelPadConfig.friction=(nan, 0, 0) is invalid")),
    ("cli: train --env-kwargs '{\"hand\": {\"fingers\": [{\"name\": \"a\"}]}}'", lambda: cli(*TRAIN, "--env-kwargs", '{"hand": {"fingers": [{"name": "a"}]}}'), SystemExit, q("HandConfig.fingers[0]={'name': 'a'} is invalid")),
    ("cli: train --env-kwargs '{\"tactile_noise\": {\"delay\": 2}}'", lambda: cli(*TRAIN, "--env-kwargs", '{"tactile_noise": {"delay": 2}}'), SystemExit, q("TactileNoise.delay=2 is invalid: allowed: 0 or 1")),
    ("cli: evaluate {scratch}/missing.zip", lambda: cli("evaluate", "{scratch}/missing.zip"), SystemExit, q("missing.zip") + ".*(does not exist|no )"),
    ("cli: evaluate run --trials 0", lambda: cli("evaluate", "run", "--trials", "0"), SystemExit, q("argument --trials: '0' is invalid")),
    ("cli: reproduce --seeds 0 0", lambda: cli("reproduce", "--seeds", "0", "0"), SystemExit, q("--seeds 0 0 is invalid: seeds [0] repeat")),
    ("cli: reproduce --jobs 0", lambda: cli("reproduce", "--jobs", "0"), SystemExit, q("argument --jobs: '0' is invalid")),
    ("cli: results --out {scratch} (no runs)", lambda: cli("results", "--out", "{scratch}"), SystemExit, q("no trained runs")),
    ("cli: fly (an unknown command)", lambda: cli("fly"), SystemExit, q("invalid choice: 'fly'")),
    # --- training, evaluation and the run folder ------------------------------------------------------
    ("evaluate(policy, env, ['cube'], n_trials=1)", lambda: module("learn.evaluation").evaluate(planned_pose_policy, env(), ["cube"], n_trials=1), ValueError, q("'cube' is invalid: allowed: ['sphere']")),
    ("evaluate(policy, env, ['sphere'], n_trials=0)", lambda: module("learn.evaluation").evaluate(planned_pose_policy, env(), ["sphere"], n_trials=0), ValueError, q("n_trials=0 is invalid")),
    ("success_rates(policy, env, ['sphere'], n_trials=0)", lambda: module("learn.evaluation").success_rates(planned_pose_policy, env(), ["sphere"], n_trials=0), ValueError, q("n_trials=0 is invalid")),
    ("evaluate(policy, env, 'sphere', n_trials=1) (a string)", lambda: module("learn.evaluation").evaluate(planned_pose_policy, env(), "sphere", n_trials=1), ValueError, q("objects='sphere' is invalid")),
    ("evaluate_many({}, env, ['sphere'])", lambda: module("learn.evaluation").evaluate_many({}, env(), ["sphere"], n_trials=1), ValueError, q("policies={} is invalid: allowed: a non-empty dict {name: policy}")),
    ("evaluate_many([policy], env, ['sphere']) (a list)", lambda: module("learn.evaluation").evaluate_many([planned_pose_policy], env(), ["sphere"], n_trials=1), ValueError, q("is invalid: allowed: a non-empty dict {name: policy}")),
    ("evaluate_many({'a': 3}, env, ['sphere'])", lambda: module("learn.evaluation").evaluate_many({"a": 3}, env(), ["sphere"], n_trials=1), TypeError, q("policy=3 is invalid")),
    ("load_policy('/nonexistent/run', env)", lambda: module("learn.evaluation").load_policy("/nonexistent/run", env()), (FileNotFoundError, ValueError), q("/nonexistent/run")),
    ("pose_error_grid(levels=[-0.01], 2)", lambda: module("learn.evaluation").pose_error_grid([-0.01], 2), ValueError, q("levels=[-0.01] is invalid: allowed: a list of |x| errors >= 0 and <= 0.1 (m)")),
    ("pose_error_grid([0.02], per_level=0)", lambda: module("learn.evaluation").pose_error_grid([0.02], 0), ValueError, q("per_level=0 is invalid")),
    ("evaluate_errors(errors of shape (3,))", lambda: module("learn.evaluation").evaluate_errors(lambda o, e: np.zeros(10), env(), "sphere", np.zeros(3)), ValueError, q("errors of shape (3,) is invalid: allowed: at least one finite pose error (x, y, z within +/- 0.1 m, yaw within +/- pi), shape (..., 4)")),
    ("evaluate_errors(object='teapot')", lambda: module("learn.evaluation").evaluate_errors(lambda o, e: np.zeros(10), env(), "teapot", np.zeros((1, 4))), ValueError, q("object='teapot' is invalid: allowed: one of this env's")),
    ("pose_error_grid(levels in mm: [18])", lambda: module("learn.evaluation").pose_error_grid([18], 2), ValueError, q("levels=[18] is invalid: allowed: a list of |x| errors >= 0 and <= 0.1 (m)")),
    ("pose_error_grid([0.02], 2, seed=None)", lambda: module("learn.evaluation").pose_error_grid([0.02], 2, seed=None), ValueError, q("seed=None is invalid: allowed: an integer >= 0")),
    ("evaluate_errors(errors='x')", lambda: module("learn.evaluation").evaluate_errors(lambda o, e: np.zeros(10), env(), "sphere", "x"), ValueError, q("errors='x' is invalid: allowed: an array of finite numbers")),
    ("evaluate_errors(no errors: shape (0, 4))", lambda: module("learn.evaluation").evaluate_errors(lambda o, e: np.zeros(10), env(), "sphere", np.zeros((0, 4))), ValueError, q("errors of shape (0, 4) is invalid: allowed: at least one")),
    ("drawn_pose_errors(count=0)", lambda: module("learn.evaluation").drawn_pose_errors(env(), "sphere", 0, 0), ValueError, q("count=0 is invalid: allowed: an integer >= 1")),
    ("LearnedPolicy(obs of the wrong size)", lambda: module("learn.evaluation").load_policy("assets/checkpoints/touch_seed0", module("grasp.env").TactileGraspEnv(object="sphere"))(np.zeros(3)), ValueError, q("obs of shape (3,) is invalid: allowed: an observation of shape")),
    ("load_policy(a shipped run, an env stepping 5 ms)", lambda: module("learn.evaluation").load_policy("assets/checkpoints/touch_seed0", module("grasp.env").TactileGraspEnv(object="sphere", hand={"timestep": 0.005})), ValueError, q("substeps, but the env steps 5 ms x 8; build the env with hand=")),
    ("TrainConfig(clip_range=-1)", lambda: module("learn.training").TrainConfig(clip_range=-1), ValueError, q("TrainConfig.clip_range=-1 is invalid")),
    ("TrainConfig(learning_rate='fast')", lambda: module("learn.training").TrainConfig(learning_rate="fast"), ValueError, q("TrainConfig.learning_rate='fast' is invalid")),
    ("TrainConfig(train_noise_scale='a')", lambda: module("learn.training").TrainConfig(train_noise_scale="a"), ValueError, q("TrainConfig.train_noise_scale='a' is invalid")),
    ("TrainConfig(total_steps=True)", lambda: module("learn.training").TrainConfig(total_steps=True), ValueError, q("TrainConfig.total_steps=True is invalid")),
    ("TrainConfig(net_arch=64)", lambda: module("learn.training").TrainConfig(net_arch=64), ValueError, q("TrainConfig.net_arch=64 is invalid")),
    ("TrainConfig(net_arch=(True,))", lambda: module("learn.training").TrainConfig(net_arch=(True,)), ValueError, q("TrainConfig.net_arch=(True,) is invalid")),
    ("TrainConfig(objects='column') (a string)", lambda: module("learn.training").TrainConfig(objects="column"), ValueError, q("TrainConfig.objects='column' is invalid")),
    ("TrainConfig(normalize_reward='yes')", lambda: module("learn.training").TrainConfig(normalize_reward="yes"), ValueError, q("TrainConfig.normalize_reward='yes' is invalid")),
    ("TrainConfig(env_kwargs={'objekt': 1})", lambda: module("learn.training").TrainConfig(env_kwargs={"objekt": 1}), (ValueError, TypeError), q("objekt")),
    ("run_name(True, -1)", lambda: module("learn.runs").run_name(True, -1), ValueError, q("seed=-1 is invalid")),
    # --- run folders, records and file-system paths: named, and nothing deleted --------------------------
    ("cli: train --out ''", lambda: cli(*TRAIN_NO_OUT, "--out", ""), SystemExit, q("--out '' is invalid: allowed: the path of a folder")),
    ("cli: train --out /dev/null", lambda: cli(*TRAIN_NO_OUT, "--out", "/dev/null"), SystemExit, q("--out '/dev/null' is invalid: /dev/null exists and is not a folder")),
    ("cli: train --out FILE/sub", lambda: cli(*TRAIN_NO_OUT, "--out", f"{ROOT}/README.md/sub"), SystemExit, q("README.md exists and is not a folder")),
    ("cli: reproduce --out /dev/null", lambda: cli("reproduce", "--out", "/dev/null"), SystemExit, q("--out '/dev/null' is invalid: /dev/null exists and is not a folder")),
    ("cli: sweep FILE --out /dev/null", lambda: cli("sweep", str(TINY_SWEEP), "--out", "/dev/null"), SystemExit, q("--out '/dev/null' is invalid: /dev/null exists and is not a folder")),
    ("cli: sweep FILE --evaluate --out /dev/null", lambda: cli("sweep", str(TINY_SWEEP), "--evaluate", "--out", "/dev/null"), SystemExit, q("--out '/dev/null' is invalid")),
    ("cli: sweep sweeps (a folder)", lambda: cli("sweep", str(ROOT / "sweeps")), SystemExit, q("is invalid: it is a folder; allowed: a TOML file")),
    ("cli: sweep /dev/zero", lambda: cli("sweep", "/dev/zero"), SystemExit, q("sweep file '/dev/zero' is invalid: it is not a file")),
    ("cli: results --out /dev/null", lambda: cli("results", "--out", "/dev/null"), SystemExit, q("--out '/dev/null' is invalid: allowed: a folder of trained runs")),
    ("cli: sweep FILE --backend ray --address 127.0.0.1:1 (nothing listens)", lambda: cli("sweep", str(TINY_SWEEP), "--backend", "ray", "--address", "127.0.0.1:1", "--out", "{scratch}/s"), SystemExit, q("--address 127.0.0.1:1: nothing answers there")),
    ("cli: sweep FILE --backend ray --address nowhere", lambda: cli("sweep", str(TINY_SWEEP), "--backend", "ray", "--address", "nowhere", "--out", "{scratch}/s"), SystemExit, q("--address 'nowhere' is invalid: allowed: HOST:PORT")),
    ("sweep grid values naming a folder over 255 bytes", lambda: long_sweep(), ValueError, q("its folder name is") + ".*" + q("allowed: at most 251")),
    ("train(out_dir='')", lambda: module("learn.training").train(TrainConfig(), ""), ValueError, q("out_dir='' is invalid: allowed: the path of a folder")),
    ("train into a folder that holds other files", lambda: train_into_foreign(), module("learn.resume").RunExists, q("is not a run folder: it holds notes.txt, which no run writes")),
    ("train into a folder another process writes", lambda: train_into_locked(), module("learn.runs").RunBusy, q("is being written by another process")),
    ("TrainConfig(net_arch=(200000, 200000))", lambda: TrainConfig(net_arch=(200000, 200000)), ValueError, q("TrainConfig.net_arch=(200000, 200000) is invalid: allowed: a tuple of 1 to 8 layer widths, integers from 1 to 4096")),
    ("TrainConfig(log_std_init=1e6)", lambda: TrainConfig(log_std_init=1e6), ValueError, q("TrainConfig.log_std_init=1000000.0 is invalid")),
    ("TrainConfig(ent_coef=1e308)", lambda: TrainConfig(ent_coef=1e308), ValueError, q("TrainConfig.ent_coef=1e+308 is invalid")),
    ("state.json that is a list", lambda: read_doctored("state.json", lambda r: [1]), ValueError, q("state.json is invalid: allowed: a JSON object, not a list")),
    ("state.json whose config is {}", lambda: read_doctored("state.json", lambda r: {**r, "config": {}}), ValueError, q("state.json: config: touch is missing")),
    ("state.json steps 'abc'", lambda: read_doctored("state.json", lambda r: {**r, "steps": "abc"}), ValueError, q("state.json: steps='abc' is invalid: allowed: an integer >= 0")),
    ("state.json logs [1]", lambda: read_doctored("state.json", lambda r: {**r, "logs": [1]}), ValueError, q("state.json: logs=[1] is invalid: allowed: an object of names to integers")),
    ("state.json checkpoint '../../etc'", lambda: read_doctored("state.json", lambda r: {**r, "checkpoint": "../../etc"}), ValueError, q("state.json: checkpoint='../../etc' is invalid: allowed: a checkpoint folder of the run")),
    ("model_card.json that is []", lambda: read_doctored("model_card.json", lambda r: []), ValueError, q("model_card.json is invalid: allowed: a JSON object, not a list")),
    ("model_card.json checkpoint 5", lambda: read_doctored("model_card.json", lambda r: {**r, "checkpoint": 5}), ValueError, q("model_card.json: checkpoint=5 is invalid")),
    ("model_card.json sha256 an int", lambda: read_doctored("model_card.json", lambda r: {**r, "sha256": 123}), ValueError, q("model_card.json: sha256=123 is invalid: allowed: a sha256: 64 hexadecimal digits")),
    ("manifest.json without observation_shape", lambda: verify_doctored(lambda m: {k: v for k, v in m.items() if k != "observation_shape"}), ValueError, q("manifest.json: observation_shape is missing")),
    ("manifest.json config without net_arch", lambda: verify_doctored(lambda m: {**m, "config": {k: v for k, v in m["config"].items() if k != "net_arch"}}), ValueError, q("manifest.json: config: net_arch is missing")),
    ("manifest.json log_std_init 'abc'", lambda: verify_doctored(lambda m: {**m, "config": {**m["config"], "log_std_init": "abc"}}), ValueError, q("manifest.json: config: log_std_init='abc' is invalid: allowed: a finite number")),
    ("manifest.json net_arch [200000, 200000] (160 GB of weights)", lambda: verify_doctored(lambda m: {**m, "config": {**m["config"], "net_arch": [200000, 200000]}}), ValueError, q("manifest.json: config: net_arch=[200000, 200000] is invalid")),
    ("manifest.json a link to /dev/zero", lambda: verify_doctored(None), ValueError, q("manifest.json is invalid: allowed: a regular file")),
    ("sweep include holding a run whose state.json is a list", lambda: include_doctored(), ValueError, q("state.json is invalid: allowed: a JSON object, not a list")),
]]

assert len({c.what for c in CASES}) == len(CASES), "every case has its own description"


# ------------------------------------------------------------------------------------------- classifying
@dataclass(frozen=True)
class Outcome:
    kind: str
    """"named" (the expected exception, its message names the parameter), "raw" (another exception, or a
    message that does not say what is wrong), "silent" (no error) or "hang" (over ``TIMEOUT`` seconds)."""
    error: str
    """``Type: message`` as raised (or the value returned)."""


def run_case(case: Case, timeout: int = TIMEOUT) -> Outcome:
    """Run one case's thunk (with a timeout) and say how it refused the bad input, if it did."""
    def alarm(signum, frame):
        raise Hang()

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(timeout)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy's RuntimeWarnings of a silent case: its result is reported
            result = case.thunk()
    except Hang:
        return Outcome("hang", f"no answer within {timeout} s")
    except BaseException as exc:  # noqa: BLE001  (SystemExit from the CLI is an answer too)
        if isinstance(exc, KeyboardInterrupt):
            raise
        message = " ".join(str(exc).split())
        error = f"{type(exc).__name__}: {message}"
        named = isinstance(exc, case.exception) and re.search(case.match, str(exc)) is not None
        return Outcome("named" if named else "raw", error)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    return Outcome("silent", f"returned {' '.join(repr(result).split())[:120]}")


def case_id(case: Case) -> str:
    return case.what


OUTCOMES: dict[str, Outcome] = {}
"""each case's outcome once it has run in this session (the document test reuses them)."""


def outcome_of(case: Case) -> Outcome:
    if case.what not in OUTCOMES:
        OUTCOMES[case.what] = run_case(case)
    return OUTCOMES[case.what]


@pytest.mark.parametrize("case", [pytest.param(c, id=case_id(c), marks=[pytest.mark.xfail(
    reason=f"waits for a fix in {c.owner}", strict=False)] if c.owner else []) for c in CASES])
def test_bad_input_is_refused_by_name(case):
    OUTCOMES.pop(case.what, None)
    outcome = outcome_of(case)
    assert outcome.kind == "named", f"{case.what}: {outcome.kind}: {outcome.error}"


def test_the_table_is_large_enough():
    assert len(CASES) >= 130


def test_an_empty_mujoco_gl_counts_as_unset():
    """``MUJOCO_GL=`` with the package imported first: it chooses egl, and rendering works."""
    got = in_subprocess("import os, tactile_tutorial\nfrom tactile_tutorial.show.rendering import check_rendering\n"
                        "result = (os.environ['MUJOCO_GL'], check_rendering(verbose=False))", "")
    assert got == repr(("egl", True))


@pytest.mark.skipif(ctypes.util.find_library("OSMesa") is not None, reason="libOSMesa is installed: osmesa renders")
def test_osmesa_without_libosmesa_says_how_to_fix():
    """Not in the table: whether it fails depends on the machine (here it has no libOSMesa)."""
    with pytest.raises(RuntimeError, match=gl_fix("MUJOCO_GL='osmesa'")):
        in_subprocess(RENDER_PAD, "osmesa")


def test_valid_inputs_still_pass_the_checks():
    """The checks refuse only what is wrong: the shipped defaults and the documented forms pass them."""
    TaxelPadConfig(friction=[1, 0.005, 0.0001], range=[-0.001, 0.0], solref=(-1000.0, -10.0))
    objects.ObjectShape("egg", geom="ellipsoid", size=(0.03, 0.021, 0.021), rest_height=0.021)
    assert noise.TactileNoise.from_dict({"force_sigma": 0.5, "dead_fraction": 1, "gain_sigma": 0.5,
                                         "delay": np.int64(1)}).active and not noise.TactileNoise().active
    hand.HandConfig.from_dict({"fingers": [{"name": "a", "x": 0.0, "side": 1}], "sensor": {"rows": 2}})
    assert tt.force_centroid(np.zeros((3, 3)))[1] == 0.0
    assert tt.budget(full=True, fast=False, verbose=False) in (True, False)
    assert tt.budget(full=0.25, fast=1.0, verbose=False) in (0.25, 1.0)   # notebook 03: a coarser step when fast
    assert tt.budget(full=[0.005, 0.01, 0.02], fast=[0.005, 0.02], verbose=False)
    assert statistics.wilson_interval(np.int64(3), np.int64(3))[1] == 1.0
    assert statistics.seed_permutation_test([1.0] * 3, [0.0] * 3) == pytest.approx(0.05)
    schedule.PhaseSchedule().phase_at(np.int64(99))
    assert constraints.impedance(0.0, (0.95, 0.9, 0.001, 0.5, 2)) == pytest.approx(0.95)  # MuJoCo allows dmin > dmax


# ---------------------------------------------------------------------------------------- the document
DOC = ROOT / "docs" / "bad_inputs.md"
KINDS = ("named", "raw", "silent", "hang")


def sanitized(text: str) -> str:
    """A message without what changes from run to run or machine to machine (addresses, paths)."""
    text = text.replace(str(ROOT), ".")
    text = re.sub(r"0x[0-9a-fA-F]+", "0x...", text)
    return re.sub(r"/tmp/tmp\w+", "{tmp}", text)


def cell(text: str, limit: int = 400) -> str:
    text = sanitized(text)
    text = text if len(text) <= limit else text[: limit - 100] + " [...] " + text[-93:]  # the value, and the fix
    return text.replace("|", "\\|").replace("`", "'")


def markdown(outcomes: dict[str, Outcome]) -> str:
    """``docs/bad_inputs.md``: the totals, then one row per case with the error it gives now."""
    own = [c for c in CASES if not c.owner]
    owned = [c for c in CASES if c.owner]

    def totals(cases):
        counts = {k: sum(outcomes[c.what].kind == k for c in cases) for k in KINDS}
        return (f"{len(cases)} tried: {counts['named']} named errors, {counts['raw']} raw tracebacks or unnamed "
                f"errors, {counts['silent']} silent results, {counts['hang']} hangs")

    lines = [
        "# Bad inputs, and the error each gives now",
        "",
        "Generated by `tests/bad_inputs_table.py` from the table `CASES` in `tests/test_bad_inputs.py`; do not edit",
        "by hand: run `.venv/bin/python tests/bad_inputs_table.py`. `test_the_document_is_the_tables_output` fails",
        "when a row, an outcome or a total here is stale (the messages quoted are as of generation).",
        "",
        "Each row is the case `test_bad_input_is_refused_by_name[<bad input>]`. It passes when the call raises the",
        "expected exception with a message naming the parameter (and the value, and what is allowed); a raw",
        "traceback (numpy, MuJoCo, SB3, pickle), a message that does not name the parameter, a silent result or a",
        f"hang (over {TIMEOUT} s) fails it.",
        "",
        f"**Totals** (library and CLI): {totals(CASES)} (target: 0 raw, 0 silent, 0 hangs).",
        *([f"- Waiting for a fix (`xfail` until then): {totals(owned)}."] if owned else []),
        "",
        "Decisions worth knowing:",
        "",
        "- `force_centroid` refuses negative forces (and NaN): a touch sensor never reads a negative force, and one",
        "  would put the centroid off the pad. The env's own observation uses `tactile.centroid`, the same",
        "  computation without the checks, so a blown-up physics step still ends the episode as a physics error.",
        "- `MUJOCO_GL=` (empty) counts as unset: importing `tactile_tutorial` first sets egl and rendering works",
        "  (`test_an_empty_mujoco_gl_counts_as_unset`). If mujoco was imported first, its backend is chosen already:",
        "  every renderer the package creates (`rendering.make_renderer`: `render`, `record_with_taxels`,",
        "  `check_rendering`, `TactileGraspEnv.render`) raises a `RuntimeError` naming the loaded backend, MUJOCO_GL",
        "  then and now, and the fix. After one failure it raises at once: MuJoCo aborts the process if a second",
        "  OpenGL context is attempted after a failed one. The osmesa case is a separate test",
        "  (`test_osmesa_without_libosmesa_says_how_to_fix`, skipped where libOSMesa is installed).",
        "- Rendering cases run in a subprocess (no screen, MUJOCO_GL as given), so the test process's OpenGL is",
        "  untouched; CLI cases run `tactile_tutorial.lab.cli.main` in a scratch folder with training refused.",
        "",
        "| # | bad input | error now (shortened) | outcome | test |",
        "|---|---|---|---|---|",
    ]
    for k, case in enumerate(CASES, 1):
        outcome = outcomes[case.what]
        test = "test_bad_input_is_refused_by_name" + (f" (xfail: {case.owner})" if case.owner else "")
        lines.append(f"| {k} | `{case.what.replace('`', chr(39))}` | {cell(outcome.error)} | {outcome.kind} | {test} |")
    return "\n".join(lines) + "\n"


def all_outcomes() -> dict[str, Outcome]:
    return {c.what: outcome_of(c) for c in CASES}


def rows_and_totals(text: str) -> tuple[list, list]:
    """What the document claims: (number, bad input, outcome) per row, and its totals lines."""
    rows = [tuple(c.strip() for c in (line.split(" | ")[0][1:], line.split(" | ")[1], line.split(" | ")[-2]))
            for line in text.splitlines() if re.match(r"\| \d+ \|", line)]
    totals = [line for line in text.splitlines() if "tried:" in line]
    return rows, totals


def test_the_document_is_the_tables_output():
    """``docs/bad_inputs.md`` lists every case with its outcome now, and the totals now (the messages it quotes
    are as of its generation); regenerate it with ``tests/bad_inputs_table.py`` if this fails."""
    assert DOC.exists() and rows_and_totals(DOC.read_text()) == rows_and_totals(markdown(all_outcomes())), \
        "docs/bad_inputs.md is stale: run .venv/bin/python tests/bad_inputs_table.py"
