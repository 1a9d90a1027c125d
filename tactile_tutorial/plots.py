"""Matplotlib helpers for tactile images: heatmaps, frame + heatmap figures, video frames, time series.

A tactile image ``image[i, j]`` (newtons) has row ``i`` along the pad's local ``y`` and column ``j`` along
local ``x`` (see ``pads.py``). Every heatmap here is drawn with ``origin="lower"``, ``x`` to the right and
``y`` up, so it looks like the pad seen from outside, from above its ``+z`` axis: the same view as the
``"top"`` camera of ``pads.pad_spec``.
"""
from __future__ import annotations

import matplotlib.colors as mcolors
import matplotlib.pyplot as plt
import numpy as np

DEFAULT_CMAP = "inferno"


def pad_extent(shape: tuple[int, int], pitch: float, stride: int = 1) -> list[float]:
    """``imshow`` extent (mm) that centres each taxel's pixel on its position on the pad.

    ``stride`` is the spacing of the kept taxels in a downsampled image (``tt.downsample``), so a
    downsampled image covers the same square millimetres as the full one.
    """
    rows, cols = shape
    step = pitch * stride * 1e3
    half_x, half_y = cols * step / 2, rows * step / 2
    return [-half_x, half_x, -half_y, half_y]


def tactile_heatmap(ax, image, pitch: float | None = None, stride: int = 1, vmax: float | None = None,
                    title: str | None = None, cmap: str = DEFAULT_CMAP, annotate: bool = False,
                    colorbar: bool = True, label: str = "taxel force (N)", vmin: float = 0.0,
                    gamma: float = 1.0):
    """Draw one tactile image on ``ax`` as a heatmap, the pad seen from above; returns the image artist.

    With ``pitch`` (m) the axes are in millimetres on the pad, otherwise in taxel indices. ``annotate``
    writes each taxel's value in its cell (for small pads). ``vmax`` fixes the colour scale, so several
    heatmaps can share one. ``gamma < 1`` stretches the low end of the colour scale (a power norm; the
    colour bar still reads in newtons), so light, spread loads stay visible beside concentrated ones.
    """
    image = np.asarray(image, dtype=float)
    vmax = float(image.max()) if vmax is None else vmax
    vmax = vmax if vmax > vmin else vmin + 1e-9
    kwargs = dict(origin="lower", cmap=cmap, interpolation="nearest")
    if gamma == 1.0:
        kwargs.update(vmin=vmin, vmax=vmax)
    else:
        kwargs["norm"] = mcolors.PowerNorm(gamma=gamma, vmin=vmin, vmax=vmax)
    if pitch is not None:
        extent = pad_extent(image.shape, pitch, stride)
        artist = ax.imshow(image, extent=extent, **kwargs)
        ax.set_xlabel("pad x (mm)")
        ax.set_ylabel("pad y (mm)")
    else:
        artist = ax.imshow(image, **kwargs)
        ax.set_xlabel("column j (pad x)")
        ax.set_ylabel("row i (pad y)")
    if annotate:
        rows, cols = image.shape
        for i, j in np.ndindex(rows, cols):
            if pitch is not None:
                step = pitch * stride * 1e3
                x, y = (j - (cols - 1) / 2) * step, (i - (rows - 1) / 2) * step
            else:
                x, y = j, i
            bright = (image[i, j] - vmin) / (vmax - vmin) > 0.6
            ax.text(x, y, f"{image[i, j]:.2f}", ha="center", va="center", fontsize=7,
                    color="black" if bright else "white")
    if title:
        ax.set_title(title)
    if colorbar:
        ax.figure.colorbar(artist, ax=ax, fraction=0.046, pad=0.04, label=label)
    return artist


def heatmap_grid(grid: dict, pitch: float | None = None, vmax: float | None = None, suptitle: str | None = None,
                 strides: dict | None = None, annotate: bool = False, cmap: str = DEFAULT_CMAP,
                 panel_size: float = 3.0, label: str = "taxel force (N)", gamma: float = 1.0):
    """A grid of heatmaps on one shared colour scale: ``grid[row_title][column_title] = image``.

    Every row must have the same column titles. ``vmax=None`` takes the largest force over all images.
    ``strides`` (column title -> stride) draws downsampled images at their true spacing on the pad;
    ``gamma`` as in ``tactile_heatmap``. Returns ``(fig, axes)``, ``axes`` of shape ``(n_rows, n_columns)``.
    """
    row_names = list(grid)
    col_names = list(grid[row_names[0]])
    vmax = max(float(np.max(im)) for row in grid.values() for im in row.values()) if vmax is None else vmax
    fig, axes = plt.subplots(len(row_names), len(col_names), squeeze=False, constrained_layout=True,
                             figsize=(panel_size * len(col_names) + 0.8, panel_size * len(row_names)))
    artist = None
    for r, row_name in enumerate(row_names):
        for c, col_name in enumerate(col_names):
            stride = (strides or {}).get(col_name, 1)
            title = col_name if len(row_names) == 1 else f"{row_name}: {col_name}"
            artist = tactile_heatmap(axes[r, c], grid[row_name][col_name], pitch=pitch, stride=stride,
                                     vmax=vmax, title=title, cmap=cmap, annotate=annotate, colorbar=False,
                                     gamma=gamma)
    fig.colorbar(artist, ax=axes.ravel().tolist(), fraction=0.02, pad=0.02, label=label)
    if suptitle:
        fig.suptitle(suptitle)
    return fig, axes


def heatmap_row(images: dict, pitch: float | None = None, vmax: float | None = None, suptitle: str | None = None,
                strides: dict | None = None, annotate: bool = False, cmap: str = DEFAULT_CMAP,
                panel_size: float = 3.2, label: str = "taxel force (N)", gamma: float = 1.0):
    """One figure with a heatmap per entry of ``images`` (title -> image), on one shared colour scale.

    ``vmax=None`` takes the largest force over all images. ``strides`` (title -> stride) draws
    downsampled images at their true spacing on the pad. Returns ``(fig, axes)``, ``axes`` one-dimensional.
    """
    fig, axes = heatmap_grid({"": images}, pitch=pitch, vmax=vmax, suptitle=suptitle, strides=strides,
                             annotate=annotate, cmap=cmap, panel_size=panel_size, label=label,
                             gamma=gamma)
    return fig, axes[0]


def frames_and_heatmaps(frames: dict, images: dict, pitch: float | None = None, vmax: float | None = None,
                        suptitle: str | None = None, panel_size: float = 3.0, label: str = "taxel force (N)"):
    """A gallery: one column per entry, the rendered frame on top and its tactile image below.

    ``frames`` and ``images`` map the same titles to an RGB frame and a force image; all heatmaps share
    one colour scale (``vmax=None``: the largest force shown). Returns ``(fig, axes)`` with ``axes[0]``
    the frames and ``axes[1]`` the heatmaps.
    """
    names = list(images)
    vmax = max(float(np.max(images[n])) for n in names) if vmax is None else vmax
    aspect = max(f.shape[0] / f.shape[1] for f in frames.values())
    fig, axes = plt.subplots(2, len(names), figsize=(panel_size * len(names) + 0.8, panel_size * (1 + aspect)),
                             constrained_layout=True, squeeze=False,
                             gridspec_kw=dict(height_ratios=[aspect, 1]))
    artist = None
    for k, name in enumerate(names):
        axes[0, k].imshow(frames[name])
        axes[0, k].set_axis_off()
        axes[0, k].set_title(name)
        artist = tactile_heatmap(axes[1, k], images[name], pitch=pitch, vmax=vmax, colorbar=False)
    fig.colorbar(artist, ax=list(axes[1]), fraction=0.02, pad=0.02, label=label)
    if suptitle:
        fig.suptitle(suptitle)
    return fig, axes


def heatmap_rgb(image, vmax: float, height: int, cmap: str = DEFAULT_CMAP, grid: bool = True) -> np.ndarray:
    """A tactile image as a ``(height, width, 3)`` uint8 picture (no matplotlib figure: fast, for videos).

    Each taxel becomes a square block of pixels, the pad seen from above (row 0 at the bottom), with thin
    dark lines between taxels when ``grid`` is set. ``width`` follows from the pad's aspect ratio.
    """
    image = np.asarray(image, dtype=float)
    rows, cols = image.shape
    cell = max(1, height // rows)
    level = np.clip(image / vmax, 0.0, 1.0)
    rgb = (plt.get_cmap(cmap)(level)[..., :3] * 255).astype(np.uint8)[::-1]   # row 0 at the bottom
    big = np.repeat(np.repeat(rgb, cell, axis=0), cell, axis=1)
    if grid and cell >= 6:
        big[::cell, :] = 40
        big[:, ::cell] = 40
    out = np.zeros((height, cols * cell, 3), dtype=np.uint8)
    top = (height - rows * cell) // 2
    out[top:top + rows * cell] = big
    return out


def side_by_side(*pictures: np.ndarray, gap: int = 4) -> np.ndarray:
    """Concatenate RGB pictures left to right (padded with black to the tallest), ``gap`` pixels apart."""
    height = max(p.shape[0] for p in pictures)
    parts = []
    for k, p in enumerate(pictures):
        p = np.asarray(p, dtype=np.uint8)[..., :3]
        padded = np.zeros((height, p.shape[1], 3), dtype=np.uint8)
        top = (height - p.shape[0]) // 2
        padded[top:top + p.shape[0]] = p
        parts.append(padded)
        if gap and k < len(pictures) - 1:
            parts.append(np.zeros((height, gap, 3), dtype=np.uint8))
    return np.concatenate(parts, axis=1)


def video_with_heatmap(frames, images, vmax: float, cmap: str = DEFAULT_CMAP) -> list[np.ndarray]:
    """Each rendered frame with its tactile image beside it (same height), ready for ``mediapy.show_video``.

    The width is rounded down to an even number of pixels, which video encoders need.
    """
    out = []
    for frame, image in zip(frames, images):
        both = side_by_side(frame, heatmap_rgb(image, vmax, height=frame.shape[0], cmap=cmap))
        out.append(both[: both.shape[0] // 2 * 2, : both.shape[1] // 2 * 2])
    return out


def plot_taxel_traces(ax, times, images, taxels=None, title: str | None = None, show_sum: bool = True):
    """Force of individual taxels over time (``images``: ``(T, rows, cols)``); with ``show_sum`` the
    summed force of all taxels, dashed.

    ``taxels`` is a list of ``(i, j)``; by default the three taxels that carry the largest peak force.
    """
    images = np.asarray(images, dtype=float)
    if taxels is None:
        flat = images.max(axis=0).ravel()
        taxels = [np.unravel_index(k, images.shape[1:]) for k in np.argsort(flat)[::-1][:3]]
    for i, j in taxels:
        ax.plot(times, images[:, i, j], label=f"taxel ({i}, {j})")
    if show_sum:
        ax.plot(times, images.sum(axis=(1, 2)), "k--", label="sum of all taxels")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return ax

