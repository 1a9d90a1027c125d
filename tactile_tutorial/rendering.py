"""Headless pictures and videos, and a check that says how to fix rendering when it fails.

The package sets ``MUJOCO_GL=egl`` before mujoco is imported (see ``_gl.py``). Renderers are always used as
context managers: a renderer left open can corrupt the frames of the next one.
"""
from __future__ import annotations

import os
import shutil

import mediapy
import mujoco
import numpy as np

from tactile_tutorial.tactile import TactileReader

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
    "Rendering failed. MuJoCo reads MUJOCO_GL when mujoco is first imported, so set it before any import: "
    "`import tactile_tutorial` first, or `export MUJOCO_GL=egl` in the shell. On a machine without EGL try "
    "MUJOCO_GL=osmesa (needs libosmesa) or, with a screen, MUJOCO_GL=glfw."
)


def check_rendering(verbose: bool = True) -> bool:
    """Render one small frame; print the backend and, on failure, a fix hint. Returns True on success."""
    backend = os.environ.get("MUJOCO_GL", "(unset)")
    try:
        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='.1'/></worldbody></mujoco>")
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        with mujoco.Renderer(model, 32, 32) as renderer:
            renderer.update_scene(data)
            frame = renderer.render()
        ok = frame.shape == (32, 32, 3) and frame.any()
    except Exception as exc:  # any backend failure is reported, not raised: this is a diagnostic
        if verbose:
            print(f"MUJOCO_GL={backend}: {type(exc).__name__}: {exc}\n{FIX_HINT}")
        return False
    if verbose:
        print(f"MUJOCO_GL={backend}: rendering works" if ok else f"MUJOCO_GL={backend}: blank frame\n{FIX_HINT}")
    return bool(ok)


def force_colors(forces: np.ndarray, full_scale: float) -> np.ndarray:
    """RGBA per taxel: pale grey at zero force to saturated red at ``full_scale`` newtons."""
    level = np.clip(np.asarray(forces, dtype=float) / full_scale, 0.0, 1.0)[..., None]
    rest = np.array([0.85, 0.85, 0.9, 1.0])
    hot = np.array([0.9, 0.1, 0.05, 1.0])
    return rest + level * (hot - rest)


def color_taxels(model: mujoco.MjModel, data: mujoco.MjData, reader: TactileReader,
                 full_scale: float = 1.0) -> np.ndarray:
    """Recolour a pad's taxel geoms by their current force (as Gymnasium-Robotics' touch hands do).

    Returns the force image it used. Only ``model.geom_rgba`` changes; the physics does not.
    """
    from tactile_tutorial.pads import taxel_name

    image = reader.read(data)
    colors = force_colors(image, full_scale)
    for i, j in np.ndindex(reader.shape):
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{taxel_name(reader.pad, i, j)}_geom")
        model.geom_rgba[gid] = colors[i, j]
    return image


def render(model, data, camera: str | int = -1, width: int = 480, height: int = 360) -> np.ndarray:
    """One RGB frame of the current state."""
    with mujoco.Renderer(model, height, width) as renderer:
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
    from tactile_tutorial.pads import taxel_name

    gids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{taxel_name(reader.pad, i, j)}_geom")
            for i, j in np.ndindex(reader.shape)]
    saved = model.geom_rgba[gids].copy()
    frames, images = [], []
    try:
        with mujoco.Renderer(model, height, width) as renderer:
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
