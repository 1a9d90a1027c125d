"""The figures of a sweep (``lab.sweeps``): success against the evaluation noise level per arm and group, the
touch advantage, the sensing conditions as bars. They read a sweep's ``results.json``; the library's own figures
are ``show.plots``."""
from __future__ import annotations

from tactile_tutorial.show.plots import ARM_COLORS, check_entries

_GROUP_WORDS = {"noise_scale": "trained at {}x", "tactile_stride": "stride {}",
                "tactile_noise": "trained with noisy sensors ({})"}
_NOISE_WORDS = {"force_sigma": "force {:.0%}", "dead_fraction": "dead {:.0%}", "gain_sigma": "gain {:.0%}",
                "delay": "delay {:g}"}
"""a ``TactileNoise`` field and value as a legend says it (sigmas and fractions in percent)."""


def _noise_words(value: str) -> str:
    """``"{dead_fraction:0.1,force_sigma:0.25}"`` (a group's tactile_noise) as "force 25 %, dead 10 %"."""
    fields = dict(item.split(":", 1) for item in value.strip("{}").split(",") if ":" in item)
    order = [k for k in _NOISE_WORDS if k in fields] + [k for k in fields if k not in _NOISE_WORDS]
    return ", ".join(_NOISE_WORDS[k].format(float(fields[k])).replace("%", " %") if k in _NOISE_WORDS
                     else f"{k} {fields[k]}" for k in order)


def group_label(group: str) -> str:
    """A sweep group (``sweeps.group_of``: ``"key=value, key=value"``) for a legend: ``"noise_scale=2.0"`` is
    "trained at 2.0x", ``"tactile_stride=2"`` "stride 2", a ``tactile_noise`` "trained with noisy sensors
    (force 25 %, dead 10 %, gain 25 %)", ``normalize_observation=True`` "normalised observation"; other keys as
    they are."""
    if group == "all":
        return "all runs"
    parts = []
    for part in group.split(", "):
        key, _, value = part.partition("=")
        if key == "tactile_noise" and value.startswith("{"):
            value = _noise_words(value)
        elif key == "normalize_observation":
            parts.append("normalised observation" if value == "True" else "raw observation")
            continue
        parts.append(_GROUP_WORDS[key].format(value) if key in _GROUP_WORDS and value else part)
    return ", ".join(parts)


def check_results(where: str, results, *keys) -> dict:
    """``results`` if it is a sweep's results (a ``results.json``) holding ``keys``, and at least one evaluation
    level when ``"noise_scales"`` is one of them; else ``ValueError`` naming ``where``."""
    check_entries(f"{where}: results", results, f"a sweep's results (its results.json, from sweeps.score) with the "
                  f"keys {list(keys)}", mapping=True, keys=keys)
    if "noise_scales" in keys:
        check_entries(f"{where}: results['noise_scales']", results["noise_scales"], "a non-empty list of evaluation "
                      "noise levels")
    return results


def sweep_curves(ax, results: dict, condition: str = "clean", groups=None, band: bool = True):
    """Success against the evaluation noise level from a sweep's ``results.json`` (``sweeps.score``): one curve
    per arm and training group, with its Wilson band; groups as line styles and markers, arms as colours, each curve
    shifted a little along x so that equal curves stay visible. Returns ``ax``."""
    check_results("sweep_curves", results, "noise_scales", "curves")
    styles, markers = ["-", "--", ":", "-."], ["o", "s", "^", "D"]
    levels = [float(level) for level in results["noise_scales"]]
    # (arm, group, the group's place among the arm's chosen groups: its style, the row) of every curve to draw
    curves = [(arm, group, k, by_group[group][condition]) for arm, by_group in results["curves"].items()
              for k, group in enumerate(g for g in by_group if groups is None or g in groups)
              if by_group[group].get(condition)]
    dodge = 0.012 * (max(levels) - min(levels) or 1)     # curves side by side, so equal ones do not hide each other
    for i, (arm, group, k, row) in enumerate(curves):
        x = [level for level in levels if str(level) in row]
        cells = [row[str(level)] for level in x]
        shift = (i - (len(curves) - 1) / 2) * dodge
        label = f"{'with' if arm == 'touch' else 'without'} touch" + ("" if group == "all" else f", {group_label(group)}")
        ax.plot([v + shift for v in x], [c["success"] for c in cells], styles[k % len(styles)],
                marker=markers[k % len(markers)], ms=3.5, color=ARM_COLORS.get(arm), label=label)
        if band:
            ax.fill_between(x, [c["low"] for c in cells], [c["high"] for c in cells], color=ARM_COLORS.get(arm),
                            alpha=0.12)
    ax.set(xlabel="evaluation pose-noise scale (x the env's noise)", ylabel="success rate", ylim=(0, 1.02))
    ax.legend(fontsize=7)
    return ax


BASELINE_STYLES = {"floor": ("trust the estimate (floor)", ":"), "oracle": ("oracle (ceiling)", "-"),
                   "decoder_touch": ("decoder baseline, touch", "--"),
                   "decoder_no_touch": ("decoder baseline, no touch", "-.")}


def sweep_baselines(ax, results: dict, kinds=None, color: str = "0.45"):
    """The baselines a sweep's ``evaluate`` scored at every level (``results["baselines"]``), grey lines."""
    check_results("sweep_baselines", results, "noise_scales")
    levels = [float(level) for level in results["noise_scales"]]
    for kind, row in results.get("baselines", {}).items():
        if kinds is not None and kind not in kinds:
            continue
        label, style = BASELINE_STYLES.get(kind, (kind, ":"))
        x = [level for level in levels if str(level) in row]
        ax.plot(x, [row[str(level)]["success"] for level in x], style, color=color, lw=1.1, label=label)
    return ax


def sweep_advantage(ax, results: dict, groups=None, paper: float | None = None):
    """Touch minus no touch against the evaluation level, per training group, with its two-level bootstrap
    interval (``results["advantage"]``); ``paper`` draws the paper's gap as a reference line. Returns ``ax``."""
    check_results("sweep_advantage", results, "noise_scales", "advantage")
    levels = [float(level) for level in results["noise_scales"]]
    names = [g for g in results["advantage"] if groups is None or g in groups]
    width = 0.025 * (max(levels) - min(levels) or 1)
    for k, group in enumerate(names):
        row = results["advantage"][group]
        x = [level for level in levels if str(level) in row]
        shift = (k - (len(names) - 1) / 2) * width
        y = [100 * row[str(level)]["difference"] for level in x]
        low = [100 * row[str(level)]["low"] for level in x]
        high = [100 * row[str(level)]["high"] for level in x]
        ax.errorbar([v + shift for v in x], y, yerr=[[a - b for a, b in zip(y, low)], [b - a for a, b in zip(y, high)]],
                    fmt="o-", ms=4, capsize=3, lw=1.2, label=group_label(group))
    ax.axhline(0, color="0.3", lw=0.8)
    if paper is not None:
        ax.axhline(100 * paper, color="C3", ls="--", lw=1, label=f"the paper's gap ({100 * paper:.1f} points)")
    ax.set(xlabel="evaluation pose-noise scale (x the env's noise)", ylabel="touch - no touch (points)")
    ax.legend(fontsize=7)
    return ax


def where_touch_pays(results: dict, paper: float | None = None, title: str | None = None):
    """The noise sweep's figure: success against the evaluation noise per arm and training group, with Wilson
    bands and the baselines (left), and the touch advantage with its interval per level (right). Returns the
    figure."""
    import matplotlib.pyplot as plt

    check_results("where_touch_pays", results, "noise_scales", "curves", "advantage")
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    sweep_curves(axes[0], results, band=True)
    sweep_baselines(axes[0], results, kinds=("floor", "oracle"))
    axes[0].legend(fontsize=6.5, loc="lower left")
    axes[0].set_title("Success: both arms, each trained at three noise levels")
    sweep_advantage(axes[1], results, paper=paper)
    axes[1].set_title("Where touch pays: the advantage, with 95 % intervals")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def condition_bars(ax, results: dict, level: str = "1.0", groups=None, reference: tuple[str, float] | None = None):
    """Success under each tactile sensing condition (``results["conditions"]``) per touch-arm group at one
    evaluation level, with Wilson intervals; ``reference`` = (label, rate) draws a dashed line to compare with
    (e.g. the no-touch arm, which no sensing condition changes). The legend sits under the axes. Returns ``ax``."""
    import numpy as np

    check_results("condition_bars", results, "curves", "conditions")
    by_group = check_entries("condition_bars: results['curves']", results["curves"], "the curves of a sweep with a "
                             "touch arm", mapping=True, keys=("touch",))["touch"]
    names = [g for g in by_group if groups is None or g in groups]
    labels = list(results["conditions"])
    x = np.arange(len(labels))
    width = 0.8 / max(len(names), 1)
    for k, group in enumerate(names):
        cells = [by_group[group].get(label, {}).get(level) for label in labels]
        y = [c["success"] if c else np.nan for c in cells]
        err = [[c["success"] - c["low"] if c else 0 for c in cells], [c["high"] - c["success"] if c else 0 for c in cells]]
        ax.bar(x + (k - (len(names) - 1) / 2) * width, y, width, yerr=err, capsize=2, label=group_label(group))
    if reference is not None:
        ax.axhline(reference[1], color="k", ls="--", lw=1, label=reference[0])
    ax.set_xticks(x, labels)
    ax.set(ylabel="success rate", ylim=(0, 1.05), xlabel="tactile sensing condition at evaluation")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    return ax
