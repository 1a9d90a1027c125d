"""Tests run in fast mode; notebooks executed by nbmake inherit this environment."""
import os

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")
os.environ.setdefault("MUJOCO_GL", "egl")
