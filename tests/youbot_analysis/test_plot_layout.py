"""Every plot of the pack legible at its size (issue 32 item 6): titles that name the run and its gains,
no two labels overlapping, no label past its axes, no legend over a trace or a marker.

The figures are the ones the tools save (xerr.png, joints.png, lift.png, heatmap.png,
cell_timeline.png, animation.gif's still parts), built from real runs; youbot_core.plot_labels'
``layout_problems`` measures them with matplotlib's own renderer.
"""

from __future__ import annotations

import numpy as np
import pytest

from youbot_analysis import signals
from youbot_analysis.animation import render_animation
from youbot_analysis.bag import read_bag
from youbot_analysis.plots import joints_figure, lift_figure
from youbot_batch.cli_tune import heatmap_figure
from youbot_cell.cell_sim import CellSetup, simulate_cell
from youbot_cell.timeline import timeline_figure
from youbot_core.outputs import run_title, xerr_figure
from youbot_core.plot_labels import layout_problems, time_labels
from youbot_cell.config import CellSimConfig
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.trajectory import SEGMENT_NAMES


def close(fig) -> None:
    import matplotlib.pyplot as plt

    plt.close(fig)


@pytest.fixture(scope="module")
def default_sig(default_bag):
    return signals.extract(read_bag(default_bag))


def test_xerr_png_names_the_run_and_its_gains_and_nothing_overlaps(default_cfg, default_run):
    title = run_title("youbot-sim odd.yaml", default_cfg.override("control", ki=0.3, k=2).control, default_cfg.task)
    assert "youbot-sim odd.yaml" in title and "Kp = 2 1/s, Ki = 0.3 1/s²" in title and "k = 2" in title
    times = np.arange(len(default_run.xerr)) * default_cfg.dt
    fig = xerr_figure(times, default_run.xerr, default_run.plan.segment_starts_s, title)
    try:
        assert fig._suptitle.get_text() == title
        assert layout_problems(fig) == []  # the lower panel's legend no longer hides the trace after 19 s
        assert [ax.get_legend() is not None for ax in fig.axes] == [True, True]
    finally:
        close(fig)


def test_joints_png_segment_labels_do_not_overlap(default_sig):
    fig = joints_figure(default_sig)
    try:
        assert layout_problems(fig) == []  # "6 place7 open8 retreat" was three labels on top of each other
        labels = [t.get_text() for t in fig.axes[0].texts]
        assert len(labels) == len(SEGMENT_NAMES) and labels[-1].endswith(SEGMENT_NAMES[-1])
        assert len(fig.legends) == 1
    finally:
        close(fig)


def test_lift_png_labels_and_legends_stay_clear(lift_bag):
    from youbot_analysis.report import lift_events

    sig = signals.extract(read_bag(lift_bag))
    fig = lift_figure(sig.lift, lift_events(sig.lift))
    try:
        assert layout_problems(fig) == []
    finally:
        close(fig)


@pytest.mark.parametrize("corner", ["upper left", "upper right", "lower left", "lower right", "all"])
def test_the_heatmap_legend_covers_no_failure_cross(corner):
    kps, kis = np.linspace(0.5, 8.0, 6), np.linspace(0.0, 10.0, 5)
    fail = {"upper left": (0, -1), "upper right": (-1, -1), "lower left": (0, 0), "lower right": (-1, 0)}
    rows = []
    for i, ki in enumerate(kis):
        for j, kp in enumerate(kps):
            failed = corner == "all" or (j, i) == tuple(x % n for x, n in zip(fail[corner], (len(kps), len(kis))))
            rows.append({"kp": float(kp), "ki": float(ki), "settling_time_s": None if failed else 2.0 + 0.1 * j,
                         "overshoot_max": 0.01 * i, "success": not failed})
    fig = heatmap_figure(kps, kis, rows, "youbot-tune default.yaml: anti-windup clamp, k = 1")
    try:
        assert layout_problems(fig) == []
        assert fig._suptitle.get_text().startswith("youbot-tune default.yaml")
    finally:
        close(fig)


@pytest.fixture(scope="module")
def cell_run():
    config = shipped_config("cell")
    return simulate_cell(CellSetup.from_file(config, CellSimConfig.from_file(config)))


def test_the_cell_timelines_mode_labels_stay_inside_their_axes(cell_run):
    fig, labels = timeline_figure(cell_run.timeline(), "Workcell timeline: youbot-sim cell.yaml")
    try:
        assert labels and layout_problems(fig, inside=labels) == []
    finally:
        close(fig)


def test_time_labels_on_crowded_times_take_lanes_and_end_at_the_right_edge():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3))
    ax.plot([0, 20], [0, 1])
    ax.set_xlim(0, 20)
    fig.tight_layout()
    texts = time_labels(ax, [17.0, 17.3, 17.6, 19.9], ["6 place", "7 open", "8 retreat", "9 a long last label"],
                        inside=True)
    try:
        assert layout_problems(fig, inside=texts) == []
        assert len({round(t.get_position()[1], 6) for t in texts}) > 1  # more than one lane
    finally:
        close(fig)


def test_the_animation_has_a_legend_clear_of_its_views(tmp_path, default_sig):
    seen = {}

    def look(fig):
        seen["problems"] = layout_problems(fig)
        seen["legend"] = [t.get_text() for leg in fig.legends for t in leg.get_texts()]

    path = render_animation(tmp_path / "animation.gif", default_sig, fps=0.5, on_figure=look)
    assert path.stat().st_size > 0
    assert seen["problems"] == []
    assert {"cube", "cube's goal", "reference path of {e}", "now (timeline)"} <= set(seen["legend"])
