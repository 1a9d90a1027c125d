"""Every figure helper draws under the Agg backend without error and puts what it says on the axes."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tactile_tutorial.lab import sweep_plots  # noqa: E402
from tactile_tutorial.show import plots  # noqa: E402
from tactile_tutorial.grasp.reward import TERMS  # noqa: E402
from tactile_tutorial.grasp.schedule import PhaseSchedule  # noqa: E402

IMAGE = np.arange(15, dtype=float).reshape(3, 5) / 10


def test_heatmaps_and_pictures():
    fig, ax = plt.subplots()
    artist = plots.tactile_heatmap(ax, IMAGE, pitch=0.0045, annotate=True, gamma=0.5)
    assert artist.get_extent() == plots.pad_extent((3, 5), 0.0045) and ax.get_xlabel() == "pad x (mm)"
    plt.close(fig)
    for figure in (plots.heatmap_row({"a": IMAGE, "b": 2 * IMAGE}, pitch=0.0045),
                   plots.heatmap_grid({"row": {"a": IMAGE}}, pitch=0.0045),
                   plots.frames_and_heatmaps({"a": np.zeros((36, 48, 3), np.uint8)}, {"a": IMAGE})):
        assert figure is not None
        plt.close("all")
    picture = plots.heatmap_rgb(IMAGE, vmax=1.5, height=30)
    assert picture.dtype == np.uint8 and picture.shape[0] == 30 and picture.shape[2] == 3
    frame = np.zeros((40, 60, 3), np.uint8)
    assert plots.side_by_side(frame, picture).shape[0] == 40
    video = plots.video_with_heatmap([frame, frame], [IMAGE, IMAGE], vmax=1.5)
    assert len(video) == 2 and video[0].shape[0] == 40
    assert plots.frame_with_heatmap_row(frame, [IMAGE] * 3, vmax=1.5).shape[1] >= 60


def test_episode_and_training_plots():
    schedule = PhaseSchedule()
    fig, (a, b, c, d) = plt.subplots(4)
    plots.plot_reward_terms(a, np.random.default_rng(0).normal(size=(schedule.total, len(TERMS))), TERMS,
                            phases=schedule.phase_of_steps(), ymax=3.0, title="terms")
    assert {t.get_text() for t in a.texts} >= {"probe", "lift"}
    plots.plot_taxel_traces(b, np.arange(4), np.stack([IMAGE] * 4), title="traces")
    steps = np.arange(10) * 1000
    plots.plot_seed_band(c, steps, np.random.default_rng(1).random((3, 10)), "touch", smooth=3, spread="sd")
    plots.mark_training_phases(c, 2000, 6000, converged=8000)
    plots.format_steps(c)
    plots.success_bars(d, ["column", "sphere"], [
        {"label": "touch", "values": {"column": 0.9, "sphere": 0.8}, "low": {"column": 0.8, "sphere": 0.7},
         "high": {"column": 0.95, "sphere": 0.9}, "points": {"column": [0.85, 0.95]}},
        {"label": "no touch", "values": {"column": 0.5}}],
        ticks=[{"label": "oracle", "values": {"column": 1.0, "sphere": 1.0}, "color": "k", "ls": "--"}], title="success")
    fig.canvas.draw()
    assert c.get_legend_handles_labels()[1] and d.get_title() == "success"
    plt.close(fig)


def test_sweep_group_labels_name_what_varies():
    assert sweep_plots.group_label("noise_scale=2.0") == "trained at 2.0x"
    assert sweep_plots.group_label("tactile_stride=2") == "stride 2"
    assert sweep_plots.group_label("tactile_stride=1, tactile_noise={dead_fraction:0.1,force_sigma:0.25}") == \
        "stride 1, trained with noisy sensors (force 25 %, dead 10 %)"
    assert sweep_plots.group_label("tactile_noise={delay:1}, normalize_observation=True") == \
        "trained with noisy sensors (delay 1), normalised observation"
    assert sweep_plots.group_label("n_epochs=4") == "n_epochs=4" and sweep_plots.group_label("all") == "all runs"


def test_condition_bars_draw_each_group_and_the_reference_line():
    cell = {"success": 0.9, "low": 0.85, "high": 0.95}
    results = {"conditions": {"clean": None, "dead_30": {"dead_fraction": 0.3}},
               "curves": {"touch": {"tactile_stride=1": {"clean": {"1.0": cell}, "dead_30": {"1.0": cell}},
                                    "tactile_stride=2": {"clean": {"1.0": cell}}}}}
    fig, ax = plt.subplots()
    sweep_plots.condition_bars(ax, results, reference=("no touch", 0.8))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sorted(labels) == ["no touch", "stride 1", "stride 2"]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["clean", "dead_30"]
    assert any(line.get_ydata()[0] == 0.8 for line in ax.get_lines())
    plt.close(fig)
