"""pytest runs the notebooks in fast mode, however it is called (``pytest``, ``pytest notebooks/07_*.ipynb``):
this file sits at the root, so it loads for every path under it; nbmake's kernels inherit the environment.
Set ``TACTILE_TUTORIAL_FAST=0`` to run them in full mode.

MuJoCo appends every warning it prints (a test or a notebook that deliberately blows up a simulation) to
``MUJOCO_LOG.TXT`` in the current directory. In the pytest process this file turns that off as soon as mujoco
is loaded, without importing mujoco itself (the package must import it first, to choose the OpenGL backend);
the notebooks' kernels are covered by the package's own import (``tactile_tutorial._gl``)."""
import os
import sys

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")
os.environ.setdefault("MUJOCO_GL", "egl")


def _no_mujoco_log_file() -> None:
    """Keep MuJoCo's console warnings, drop its MUJOCO_LOG.TXT copy, once mujoco is imported."""
    mujoco = sys.modules.get("mujoco")
    if mujoco is None or not hasattr(mujoco, "MjLogConfig"):
        return
    config = mujoco.MjLogConfig.get()
    if config.logto_file:
        config.logto_file = False
        config.set()


def pytest_collection_finish(session):
    _no_mujoco_log_file()


def pytest_runtest_setup(item):
    _no_mujoco_log_file()
