"""Choose MuJoCo's OpenGL backend before anything imports mujoco.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, so this module must run first: the
package ``__init__`` imports it before any module that imports mujoco. ``egl`` renders headless on a laptop
or a server without a screen; a value the user has already set wins.
"""
import os

DEFAULT_BACKEND = "egl"
os.environ.setdefault("MUJOCO_GL", DEFAULT_BACKEND)
