"""Headless pictures and videos, and a check that says how to fix rendering when it fails.

The package sets ``MUJOCO_GL=egl`` before mujoco is imported (see ``_gl.py``). Renderers are always used as
context managers: a renderer left open can corrupt the frames of the next one. Every renderer the package
creates comes from ``make_renderer``: a bad size is a ``ValueError`` naming it, and an OpenGL failure (MuJoCo's
``FatalError`` when mujoco was imported before the package, a missing libOSMesa, no screen for glfw) a
``RuntimeError`` that says which backend MuJoCo loaded and how to fix it (``rendering_help``).
"""
from __future__ import annotations

import os
import shutil

import mediapy
import mujoco
import numpy as np

from tactile_tutorial import _gl
from tactile_tutorial.checks import check_instance, check_model_data, check_number
from tactile_tutorial.checks import shown as shown_value
from tactile_tutorial.touch.tactile import TactileReader


def use_bundled_ffmpeg() -> None:
    """Point mediapy at the ffmpeg binary that ``imageio-ffmpeg`` ships, unless the system has one.

    mediapy encodes videos with an ``ffmpeg`` program; a fresh laptop often has none, and the pip package
    ``imageio-ffmpeg`` carries one, so videos work with nothing installed outside the virtual environment.
    """
    if shutil.which("ffmpeg") is None:
        import imageio_ffmpeg

        mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())


use_bundled_ffmpeg()

FIX_HINT = (
    "Fix: set MUJOCO_GL=egl before mujoco is imported: `export MUJOCO_GL=egl` in the shell, or `import "
    "tactile_tutorial` before `import mujoco` (the package sets it), then restart Python (in Jupyter: restart the "
    "kernel; MuJoCo reads MUJOCO_GL once, at its first import). osmesa and glfw do not work headless here "
    "(no libOSMesa, no screen)."
)

_failures: list[str] = []
"""the first renderer failure of this process: MuJoCo can abort the whole process if a renderer is created
again after its OpenGL context failed, so every later attempt raises at once instead."""


def loaded_backend() -> str:
    """The OpenGL backend mujoco loaded at its first import: "egl", "glfw", "osmesa", ... or "none"."""
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:
        return "unknown"
    context = getattr(gl_context, "GLContext", None)
    name = getattr(context, "__module__", "").rsplit(".", 1)[-1]
    return name if name in ("egl", "glfw", "osmesa", "cgl", "wgl") else "none"


def rendering_help(error: BaseException | None = None) -> str:
    """What went wrong with rendering and how to fix it: the backend MuJoCo loaded, MUJOCO_GL, the fix."""
    def value(v):
        return "unset" if v is None else repr(v)

    now = value(os.environ.get("MUJOCO_GL"))
    if _gl.MUJOCO_IMPORTED_FIRST:
        where = (f"when mujoco was first imported, before tactile_tutorial, with MUJOCO_GL "
                 f"{value(_gl.MUJOCO_GL_AT_IMPORT)}; the package's egl came too late for this process (MUJOCO_GL "
                 f"is {now} now)")
    else:
        where = f"from MUJOCO_GL={now}"
    cause = f" ({type(error).__name__}: {error})" if error is not None else ""
    return f"Rendering failed{cause}. MuJoCo loaded the OpenGL backend {loaded_backend()!r} {where}. {FIX_HINT}"


def make_renderer(model: mujoco.MjModel, height: int = 360, width: int = 480) -> mujoco.Renderer:
    """``mujoco.Renderer(model, height, width)``, checked: a bad size is a ``ValueError`` naming it, and an
    OpenGL failure a ``RuntimeError`` that says how to fix it (``rendering_help``), not MuJoCo's FatalError."""
    check_instance("renderer: model", model, mujoco.MjModel, "a compiled mujoco.MjModel")
    for name, value, limit, field in (("width", width, model.vis.global_.offwidth, "offwidth"),
                                      ("height", height, model.vis.global_.offheight, "offheight")):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or not 1 <= value <= limit:
            raise ValueError(f"{name}={shown_value(value)} is invalid: allowed: an integer in [1, {limit}] (the "
                             f"model's offscreen framebuffer: <visual><global {field}=.../></visual>)")
    if _failures:
        raise RuntimeError(_failures[0])
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as exc:  # MuJoCo's FatalError, a missing OpenGL library, ...: say how to fix it
        _failures.append(rendering_help(exc))
        raise RuntimeError(_failures[0]) from None


def check_camera(model: mujoco.MjModel, camera) -> None:
    """``camera``: a camera name of ``model`` or an index in [-1, ncam) (-1: the free camera)."""
    names = [model.camera(i).name for i in range(model.ncam)]
    if isinstance(camera, str):
        ok = camera in names
    else:
        ok = isinstance(camera, (int, np.integer)) and not isinstance(camera, bool) and -1 <= camera < model.ncam
    if not ok:
        raise ValueError(f"camera={shown_value(camera)} is invalid: allowed: a camera of the model {names} or an "
                         f"index in [-1, {model.ncam}) (-1: the free camera)")


def check_rendering(verbose: bool = True) -> bool:
    """Render one small frame; print the backend and, on failure, how to fix it. Returns True on success."""
    backend = os.environ.get("MUJOCO_GL", "(unset)")
    try:
        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='.1'/></worldbody></mujoco>")
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        with make_renderer(model, 32, 32) as renderer:
            renderer.update_scene(data)
            frame = renderer.render()
        ok = frame.shape == (32, 32, 3) and frame.any()
    except Exception as exc:  # any backend failure is reported, not raised: this is a diagnostic
        if verbose:
            print(str(exc) if isinstance(exc, RuntimeError) else rendering_help(exc))
        return False
    if verbose:
        print(f"MUJOCO_GL={backend}: rendering works" if ok else f"MUJOCO_GL={backend}: blank frame\n{FIX_HINT}")
    return bool(ok)


def force_colors(forces: np.ndarray, full_scale: float) -> np.ndarray:
    """RGBA per taxel: pale grey at zero force to saturated red at ``full_scale`` newtons."""
    check_number("full_scale", full_scale, low=0, low_open=True)
    level = np.clip(np.asarray(forces, dtype=float) / full_scale, 0.0, 1.0)[..., None]
    rest = np.array([0.85, 0.85, 0.9, 1.0])
    hot = np.array([0.9, 0.1, 0.05, 1.0])
    return rest + level * (hot - rest)


def color_taxels(model: mujoco.MjModel, data: mujoco.MjData, reader: TactileReader,
                 full_scale: float = 1.0) -> np.ndarray:
    """Recolour a pad's taxel geoms by their current force (as Gymnasium-Robotics' touch hands do).

    Returns the force image it used. Only ``model.geom_rgba`` changes; the physics does not.
    """
    from tactile_tutorial.touch.pads import taxel_name

    check_model_data("color_taxels", model, data)
    check_instance("color_taxels: reader", reader, TactileReader, "a tactile_tutorial.TactileReader of this model")
    image = reader.read(data)
    colors = force_colors(image, full_scale)
    for i, j in np.ndindex(reader.shape):
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{taxel_name(reader.pad, i, j)}_geom")
        model.geom_rgba[gid] = colors[i, j]
    return image


def render(model, data, camera: str | int = -1, width: int = 480, height: int = 360) -> np.ndarray:
    """One RGB frame of the current state."""
    check_model_data("render", model, data)
    check_camera(model, camera)
    with make_renderer(model, height, width) as renderer:
        renderer.update_scene(data, camera=camera)
        return renderer.render()


def record_with_taxels(model: mujoco.MjModel, data: mujoco.MjData, reader: TactileReader, n_frames: int,
                       steps_per_frame: int, camera: str | int = -1, width: int = 480, height: int = 360,
                       full_scale: float = 1.0, control=None) -> tuple[list[np.ndarray], np.ndarray]:
    """Step the simulation and render a frame every ``steps_per_frame`` steps, taxels coloured by force.

    ``control(model, data)``, if given, is called before every step (to set ``data.ctrl``). One renderer is
    kept open for the whole clip. Returns ``(frames, images)``: the RGB frames and the ``(n_frames, rows,
    cols)`` force images shown in them. The taxels' original colours are restored afterwards.
    """
    from tactile_tutorial.touch.pads import taxel_name

    check_model_data("record_with_taxels", model, data)
    check_instance("record_with_taxels: reader", reader, TactileReader, "a tactile_tutorial.TactileReader")
    check_number("record_with_taxels: n_frames", n_frames, low=1, integer=True)
    check_number("record_with_taxels: steps_per_frame", steps_per_frame, low=1, integer=True)
    check_number("full_scale", full_scale, low=0, low_open=True)
    check_camera(model, camera)
    if control is not None and not callable(control):
        raise TypeError(f"record_with_taxels: control={shown_value(control)} is invalid: allowed: None or a "
                        "callable control(model, data)")
    gids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{taxel_name(reader.pad, i, j)}_geom")
            for i, j in np.ndindex(reader.shape)]
    saved = model.geom_rgba[gids].copy()
    frames, images = [], []
    try:
        with make_renderer(model, height, width) as renderer:
            for _ in range(n_frames):
                for _ in range(steps_per_frame):
                    if control is not None:
                        control(model, data)
                    mujoco.mj_step(model, data)
                images.append(color_taxels(model, data, reader, full_scale=full_scale))
                renderer.update_scene(data, camera=camera)
                frames.append(renderer.render())
    finally:
        model.geom_rgba[gids] = saved
    return frames, np.asarray(images)
