"""pytest runs the notebooks in fast mode, however it is called (``pytest``, ``pytest notebooks/07_*.ipynb``):
this file sits at the root, so it loads for every path under it; nbmake's kernels inherit the environment.
Set ``TACTILE_TUTORIAL_FAST=0`` to run them in full mode."""
import os

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")
os.environ.setdefault("MUJOCO_GL", "egl")
