"""pytest runs the notebooks in fast mode, however it is called (``pytest``, ``pytest notebooks/07_*.ipynb``):
this file sits at the root, so it loads for every path under it; nbmake's kernels inherit the environment.
Set ``TACTILE_TUTORIAL_FAST=0`` to run them in full mode.

The suite runs on every core (``-n auto`` in pyproject.toml, pytest-xdist), notebooks first: they are the longest
items, and started last they would leave one core idle at the end.

MuJoCo appends every warning it prints (a test or a notebook that deliberately blows up a simulation) to
``MUJOCO_LOG.TXT`` in the current directory. In the pytest process this file turns that off as soon as mujoco
is loaded, without importing mujoco itself (the package must import it first, to choose the OpenGL backend);
the notebooks' kernels are covered by the package's own import (``tactile_tutorial._gl``)."""
import os
import sys

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")
os.environ.setdefault("MUJOCO_GL", "egl")
# pytest-xdist runs two test processes on two cores (pyproject.toml's addopts): a BLAS or torch pool of two threads
# in each would spin against the other process, so every process the suite starts (workers, notebook kernels,
# training subprocesses, Ray workers) computes on one thread, as training and evaluation do anyway
# (torch.set_num_threads(1)). Set before numpy or torch load, in the process that starts the workers.
for _threads in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_threads, "1")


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
