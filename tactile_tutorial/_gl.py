"""Choose MuJoCo's OpenGL backend before anything imports mujoco.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, so this module must run first: the
package ``__init__`` imports it before any module that imports mujoco. ``egl`` renders headless on a laptop
or a server without a screen; a value the user has already set wins (an empty value counts as unset: MuJoCo
would take it for glfw, which needs a screen). If mujoco was imported before the package, its backend is
already chosen; ``rendering`` then says so when a renderer fails (``MUJOCO_IMPORTED_FIRST``).
"""
import os
import sys

DEFAULT_BACKEND = "egl"
MUJOCO_IMPORTED_FIRST = "mujoco" in sys.modules
"""mujoco was imported before tactile_tutorial: MUJOCO_GL was read before the package could set it."""
MUJOCO_GL_AT_IMPORT = os.environ.get("MUJOCO_GL")
"""the user's MUJOCO_GL when the package was imported (None: unset)."""
if not os.environ.get("MUJOCO_GL", "").strip():
    os.environ["MUJOCO_GL"] = DEFAULT_BACKEND

try:
    import mujoco  # reads MUJOCO_GL now, so a bad value fails here, with the fix
except RuntimeError as exc:
    if "MUJOCO_GL" not in str(exc):
        raise
    raise RuntimeError(
        f"MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} is invalid (mujoco: {exc}): allowed: egl (headless, the "
        "package's default: unset MUJOCO_GL or `export MUJOCO_GL=egl`), glfw (needs a screen) or osmesa (needs "
        "libOSMesa); osmesa and glfw do not work headless here") from None

# MuJoCo prints each warning (e.g. "the simulation is unstable") AND appends it to MUJOCO_LOG.TXT in the current
# directory, which for a notebook is the reader's notebooks/ folder. Keep the printout, drop the file
# (process-wide, like MUJOCO_GL; set mujoco.MjLogConfig yourself afterwards to log to a file of your choice).
if hasattr(mujoco, "MjLogConfig"):
    _log = mujoco.MjLogConfig.get()
    _log.logto_file = False
    _log.set()
    del _log
else:  # a MuJoCo without the log configuration: a warning handler replaces the default (print + file)
    mujoco.set_mju_user_warning(lambda message: print(f"WARNING: {message}", file=sys.stderr))
