"""Matplotlib helpers for tactile images: heatmaps, frame + heatmap figures, video frames, time series.

A tactile image ``image[i, j]`` (newtons) has row ``i`` along the pad's local ``y`` and column ``j`` along
local ``x`` (see ``pads.py``). Every heatmap here is drawn with ``origin="lower"``, ``x`` to the right and
``y`` up, so it looks like the pad seen from outside, from above its ``+z`` axis: the same view as the
``"top"`` camera of ``pads.pad_spec``.
"""
from __future__ import annotations

from collections.abc import Mapping

import matplotlib.colors as mcolors
import matplotlib.pyplot as plt
import numpy as np

from tactile_tutorial.checks import check_number, shown

DEFAULT_CMAP = "inferno"


ARM_COLORS = {"touch": "C0", "no_touch": "C1"}
"""one colour per arm in every notebook's figures: with touch blue, without touch orange."""


def check_entries(name: str, value, allowed: str, mapping: bool = False, keys=()):
    """``value`` if it holds at least one entry, else ``ValueError`` naming ``name`` and saying ``allowed``.

    With ``mapping`` it must be a dict (holding every one of ``keys``), returned as it is; otherwise a sequence
    or any other iterable but a dict or a string (a list, a tuple, an array along its first axis), returned as a
    list. The figure helpers check their inputs with it before numpy or matplotlib fail on an empty one."""
    if mapping:
        entries = value if isinstance(value, Mapping) and len(value) else None
    else:
        try:
            entries = None if isinstance(value, (Mapping, str, bytes)) else list(value)
        except TypeError:       # not iterable (a number, a 0-d array, None)
            entries = None
    if not entries:
        raise ValueError(f"{name}={shown(value)} is invalid: allowed: {allowed}")
    missing = [k for k in keys if k not in entries]
    if missing:
        raise ValueError(f"{name}={shown(value)} is invalid: missing keys {missing}; allowed: {allowed}")
    return entries


def check_image(name: str, image, stacked: bool = False) -> np.ndarray:
    """``image`` as a float array: a 2-D tactile image ``(rows, cols)`` of at least one taxel (``stacked``: a
    ``(steps, rows, cols)`` series of them, at least one step), else ``ValueError`` naming ``name``."""
    try:
        array = None if isinstance(image, str) else np.asarray(image, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.ndim != (3 if stacked else 2) or not array.size:
        what = "non-numbers" if array is None else f"shape {array.shape}"
        allowed = ("a (steps, rows, cols) array of tactile images (N), at least one step" if stacked else
                   "a 2-D tactile image (rows, cols) of forces (N), at least one taxel")
        raise ValueError(f"{name} of {what} is invalid: allowed: {allowed}")
    return array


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
    image = check_image("tactile_heatmap: image", image)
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
    check_entries("heatmap_grid: grid", grid, "a non-empty dict of row title -> {column title -> 2-D tactile "
                  "image}", mapping=True)
    row_names, col_names = list(grid), None
    for row_name in row_names:
        row = check_entries(f"heatmap_grid: grid[{row_name!r}]", grid[row_name], "a non-empty dict of column "
                            "title -> 2-D tactile image, the same columns in every row", mapping=True)
        col_names = list(row) if col_names is None else col_names
        if set(row) != set(col_names):
            raise ValueError(f"heatmap_grid: grid[{row_name!r}] has the columns {list(row)}: allowed: the same "
                             f"column titles in every row, {col_names}")
        for col_name in col_names:
            check_image(f"heatmap_grid: grid[{row_name!r}][{col_name!r}]", row[col_name])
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
    for title in check_entries("heatmap_row: images", images, "a non-empty dict of title -> 2-D tactile image",
                               mapping=True):
        check_image(f"heatmap_row: images[{title!r}]", images[title])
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
    names = list(check_entries("frames_and_heatmaps: images", images, "a non-empty dict of title -> 2-D tactile "
                               "image", mapping=True))
    for name in names:
        check_image(f"frames_and_heatmaps: images[{name!r}]", images[name])
    check_entries("frames_and_heatmaps: frames", frames, f"a dict of the titles of images {names} -> RGB frame",
                  mapping=True, keys=names)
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
    image = check_image("heatmap_rgb: image", image)
    rows, cols = image.shape
    check_number("heatmap_rgb: height", height, low=rows, integer=True)   # a pixel row per taxel row at least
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
    pictures = check_entries("side_by_side: pictures", pictures, "one or more RGB pictures (height, width, 3)")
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
    frames = check_entries("video_with_heatmap: frames", frames, "a non-empty list of RGB frames (height, width, 3)")
    images = check_entries("video_with_heatmap: images", images, "a non-empty list of 2-D tactile images, one per "
                           "frame")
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
    images = check_image("plot_taxel_traces: images", images, stacked=True)
    if np.shape(times) != images.shape[:1]:
        raise ValueError(f"plot_taxel_traces: times of shape {np.shape(times)} and images of shape {images.shape} "
                         f"are invalid: allowed: one time per image, times of shape ({len(images)},)")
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



def frame_with_heatmap_row(frame, images, vmax: float, cell: int = 24, gap: int = 4,
                           cmap: str = DEFAULT_CMAP) -> np.ndarray:
    """One RGB frame with a row of tactile images under it (e.g. one per fingertip pad), as a picture.

    Each taxel is ``cell`` pixels square; all images share the colour scale ``0..vmax`` newtons. The row is
    centred under the frame; the result is cropped to even width and height, which video encoders need.
    """
    frame = np.asarray(frame, dtype=np.uint8)[..., :3]
    images = check_entries("frame_with_heatmap_row: images", images, "a non-empty list of 2-D tactile images (one "
                           "per pad)")
    pads = side_by_side(*[heatmap_rgb(im, vmax, height=cell * np.shape(im)[0], cmap=cmap) for im in images],
                        gap=gap)
    width = max(frame.shape[1], pads.shape[1])
    out = np.zeros((frame.shape[0] + gap + pads.shape[0], width, 3), dtype=np.uint8)
    left = (width - frame.shape[1]) // 2
    out[:frame.shape[0], left:left + frame.shape[1]] = frame
    left = (width - pads.shape[1]) // 2
    out[frame.shape[0] + gap:, left:left + pads.shape[1]] = pads
    return out[: out.shape[0] // 2 * 2, : out.shape[1] // 2 * 2]


def shade_phases(ax, phases, alpha: float = 0.12, label: bool = True):
    """Shade each phase of an episode on ``ax`` (x = step index; step ``k`` spans ``k - 0.5 .. k + 0.5``),
    alternating grey, and write the phase names at the top. ``phases``: each step's phase name (e.g.
    ``env.schedule.phase_of_steps()`` or a recorded episode's ``phases``)."""
    phase_of_step = list(phases)
    if len(phase_of_step) == 0:
        return ax
    starts = [0] + [k for k in range(1, len(phase_of_step)) if phase_of_step[k] != phase_of_step[k - 1]]
    ends = starts[1:] + [len(phase_of_step)]
    for n, (a, b) in enumerate(zip(starts, ends)):
        if n % 2 == 0:
            ax.axvspan(a - 0.5, b - 0.5, color="0.5", alpha=alpha, lw=0)
        if label:
            ax.text((a + b - 1) / 2, 1.0, phase_of_step[a], transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=7, color="0.3")
    return ax


def plot_reward_terms(ax, terms, names, phases=None, title: str | None = None,
                      colors=None, legend: bool = True, sum_style: str = "k.-", ymax: float | None = None):
    """Per-step reward terms as stacked bars (positive terms up, negative down) and their sum (``sum_style``).

    ``terms``: (steps, n) array, column ``k`` named ``names[k]``; with ``phases`` (each step's phase name) the
    phases are shaded (``shade_phases``). ``ymax`` clips the y axis and writes the positive total above
    each bar it cuts (e.g. a large one-off bonus). The legend goes outside the axes, on the right.
    Returns ``ax``.
    """
    try:
        array = None if isinstance(terms, (str, Mapping)) else np.asarray(terms, dtype=float)
    except (TypeError, ValueError):
        array = None
    if array is None or array.ndim != 2 or not array.shape[1]:
        given = f"terms={shown(terms)}" if array is None else f"terms of shape {array.shape}"
        raise ValueError(f"plot_reward_terms: {given} is invalid: allowed: a (steps, n) array of numbers, n >= 1 "
                         "terms (one column per name of names)")
    names = check_entries("plot_reward_terms: names", names, f"{array.shape[1]} term names, one per column of terms")
    if len(names) != array.shape[1]:
        raise ValueError(f"plot_reward_terms: names={shown(names)} is invalid: allowed: {array.shape[1]} term names, "
                         f"one per column of terms (of shape {array.shape})")
    terms = array
    steps = np.arange(len(terms))
    colors = colors or [plt.cm.tab10(k) for k in range(len(names))]
    up, down = np.zeros(len(terms)), np.zeros(len(terms))
    for k, name in enumerate(names):
        value = terms[:, k]
        pos, neg = np.clip(value, 0, None), np.clip(value, None, 0)
        ax.bar(steps, pos, bottom=up, color=colors[k], width=0.85, label=name)
        ax.bar(steps, neg, bottom=down, color=colors[k], width=0.85)
        up, down = up + pos, down + neg
    ax.plot(steps, terms.sum(axis=1), sum_style, lw=1.2, ms=4, label="reward (sum)")
    ax.axhline(0, color="k", lw=0.5)
    low, high = min(down.min(initial=0.0), 0.0), max(up.max(initial=0.0), 0.0)
    top = high if ymax is None else min(high, ymax)
    pad = 0.08 * max(top - low, 1e-9)
    ax.set_ylim(low - pad, top + pad)
    for k in np.nonzero(up > top + pad)[0]:
        ax.annotate(f"{up[k]:.3g} \u2191", (k, top + pad), ha="center", va="top", fontsize=7)
    if phases is not None:
        shade_phases(ax, phases)
    ax.set_xlim(-0.5, max(len(terms), 1) - 0.5)
    ax.set_xlabel("env step")
    ax.set_ylabel("reward term")
    if title:
        ax.set_title(title, fontsize=10, pad=12)
    if legend:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax


def plot_seed_band(ax, steps, curves, label: str, color=None, smooth: int = 1, show_seeds: bool = True,
                   spread: str = "range"):
    """Training curves of several seeds on one axis: their mean (thick), the spread (band: ``"range"`` =
    min..max over seeds, ``"sd"`` = mean +/- one standard deviation) and, with ``show_seeds``, each seed
    (thin). ``curves``: (n_seeds, n_points) on the common x ``steps``; ``smooth`` > 1 applies a centred moving
    average over that many points to each seed first. Returns ``ax``."""
    curves = np.atleast_2d(np.asarray(curves, dtype=float))
    if smooth > 1:
        kernel = np.ones(smooth)
        ok = np.isfinite(curves)
        num = np.array([np.convolve(np.where(o, c, 0.0), kernel, mode="same") for c, o in zip(curves, ok)])
        den = np.array([np.convolve(o.astype(float), kernel, mode="same") for o in ok])
        curves = np.where(den > 0, num / np.maximum(den, 1), np.nan)
    mean = np.nanmean(curves, axis=0)
    if spread == "sd":
        low, high = mean - np.nanstd(curves, axis=0), mean + np.nanstd(curves, axis=0)
    else:
        low, high = np.nanmin(curves, axis=0), np.nanmax(curves, axis=0)
    line, = ax.plot(steps, mean, color=color, lw=2, label=f"{label} (mean of {len(curves)})")
    if len(curves) > 1:
        ax.fill_between(steps, low, high, color=line.get_color(), alpha=0.2, lw=0)
    if show_seeds and len(curves) > 1:
        for c in curves:
            ax.plot(steps, c, color=line.get_color(), lw=0.6, alpha=0.6)
    return ax


def mark_training_phases(ax, exploration_end: float, plateau_start: float, converged: float | None = None,
                         color="0.5", label: bool = True):
    """Shade the paper's three training phases on a curve against env steps: exploration up to
    ``exploration_end``, optimisation up to ``plateau_start``, plateau after it; a dashed line at the
    convergence step ``converged`` (the paper's criterion) when given. Returns ``ax``."""
    left, right = ax.get_xlim()
    ax.axvspan(left, exploration_end, color=color, alpha=0.10, lw=0)
    ax.axvspan(plateau_start, right, color=color, alpha=0.22, lw=0)
    if label:
        for a, b, name in ((left, exploration_end, "exploration"), (exploration_end, plateau_start, "optimisation"),
                           (plateau_start, right, "plateau")):
            if b > a:
                ax.text((a + b) / 2, 1.0, name, transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=7, color="0.3")
    if converged is not None:
        ax.axvline(converged, color="k", ls="--", lw=1)
    ax.set_xlim(left, right)
    return ax


def success_bars(ax, groups, bars, ticks=None, ylabel: str = "success rate", title: str | None = None,
                 width: float = 0.8, legend: bool = True):
    """Grouped bars of success rates (one group per object) with error bars, dots and reference ticks.

    ``bars``: a list of dicts, one per bar in each group, with ``label``, ``values`` ({group: rate}; a
    missing group leaves a gap), optional ``low``/``high`` ({group: bound}: drawn as an error bar, e.g. a
    Wilson interval), ``points`` ({group: [rates]}: drawn as dots, e.g. one per training seed), ``color``,
    ``hatch`` and ``fill`` (False: outline only, e.g. a paper's number). ``ticks``: a list of dicts with
    ``label``, ``values`` ({group: rate}), ``color``, ``ls``: each drawn as a short horizontal line across
    its group (e.g. a scripted floor or a decoder baseline). Returns ``ax``.
    """
    groups = list(groups)
    n = len(bars)
    step = width / max(n, 1)
    x = np.arange(len(groups), dtype=float)
    for k, bar in enumerate(bars):
        offset = (k - (n - 1) / 2) * step
        color = bar.get("color", plt.cm.tab10(k))
        fill, labelled = bar.get("fill", True), False
        for g, name in enumerate(groups):
            if name not in bar["values"] or bar["values"][name] is None:
                continue
            value = bar["values"][name]
            ax.bar(x[g] + offset, value, step * 0.92, color=color if fill else "none", edgecolor=color,
                   hatch=bar.get("hatch"), lw=1.2, label=None if labelled else bar["label"])
            labelled = True
            if "low" in bar and name in bar["low"]:
                ax.errorbar(x[g] + offset, value, yerr=[[max(value - bar["low"][name], 0.0)],   # >= 0 despite
                                                        [max(bar["high"][name] - value, 0.0)]],  # rounding
                            fmt="none", ecolor="k", elinewidth=1, capsize=3)
            if "points" in bar and name in bar["points"]:
                pts = np.asarray(bar["points"][name], dtype=float)
                ax.plot(np.full(len(pts), x[g] + offset), pts, "o", ms=3.5, mfc="white", mec="k", mew=0.8,
                        label="one training seed" if g == 0 and k == 0 else None)
    for tick in ticks or []:
        first = True
        for g, name in enumerate(groups):
            if name in tick["values"] and tick["values"][name] is not None:
                ax.hlines(tick["values"][name], x[g] - width / 2, x[g] + width / 2, colors=tick.get("color", "k"),
                          linestyles=tick.get("ls", "--"), lw=1.6, label=tick["label"] if first else None)
                first = False
    ax.set_xticks(x)
    ax.set_xticklabels(groups)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if legend:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax


def format_steps(ax, axis: str = "x"):
    """Label a training-steps axis in thousands (``50k``, ``100k``) so long step counts stay legible."""
    from matplotlib.ticker import FuncFormatter

    which = ax.xaxis if axis == "x" else ax.yaxis
    which.set_major_formatter(FuncFormatter(lambda v, _: f"{v / 1000:g}k" if v else "0"))
    return ax
