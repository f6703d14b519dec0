"""joints.png and lift.png (matplotlib, Agg backend). xerr.png is youbot_core.outputs.plot_xerr."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from youbot_core.model import N_ARM, WHEEL_JOINT_NAMES

from youbot_analysis.signals import LIFT_BOOLS, LiftSignals, RunSignals, segment_labels

#: Axes in each figure (tests check these).
JOINTS_AXES = N_ARM + 1
LIFT_AXES = 3


def pyplot():
    """matplotlib.pyplot on the Agg backend, imported on first use (B9 in ``make bench`` times the import)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _segments(ax, starts: Sequence[float], label: bool) -> None:
    for start, text in zip(starts, segment_labels(starts)):
        ax.axvline(start, color="0.6", linestyle="--", linewidth=0.8)
        if label:
            ax.text(start, 1.0, f" {text}", transform=ax.get_xaxis_transform(), fontsize=7, va="bottom", rotation=30)


def plot_joints(path: Path, sig: RunSignals) -> Path:
    """joints.png."""
    return _save(joints_figure(sig), path)


def plot_lift(path: Path, lift: LiftSignals, events: Sequence[dict]) -> Path:
    """lift.png."""
    return _save(lift_figure(lift, events), path)


def _free_corner(ax, t, y) -> str:
    """"upper right" unless the curve ends in the upper half of the axes, then "lower right": a fixed
    corner that keeps the legend off the data at the right (matplotlib's "best" searches every
    candidate against every point, and twice per figure with tight_layout).

    >>> import matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots(); _ = ax.plot([0, 1, 2, 3], [0, 0, 1, 1])
    >>> _free_corner(ax, np.array([0, 1, 2, 3]), np.array([0, 0, 1, 1])); plt.close(fig)
    'lower right'
    """
    lo, hi = ax.get_ylim()
    right = t >= t[0] + (t[-1] - t[0]) * 2.0 / 3.0
    return "lower right" if len(y) and float(np.mean(y[right])) > (lo + hi) / 2.0 else "upper right"


def _save(fig, path: Path) -> Path:
    plt = pyplot()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def joints_figure(sig: RunSignals):
    """Arm joint angles against their limits (one axes per joint) and wheel speeds against the speed limit."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), sharex=True)
    axes = axes.ravel()
    t = sig.times
    limits = sig.cfg.control.joint_limits
    starts = sig.plan.segment_starts_s
    for j in range(N_ARM):
        ax = axes[j]
        ax.plot(t, sig.scene6[:, 3 + j], color=f"C{j}", label=f"θ{j + 1}")
        lo, hi = limits[j]
        ax.axhline(lo, color="r", linestyle=":", linewidth=1.2, label="limits")
        ax.axhline(hi, color="r", linestyle=":", linewidth=1.2)
        hits = np.nonzero(sig.limited[:, j])[0]
        if len(hits):
            ax.plot(t[hits], sig.scene6[hits, 3 + j], "x", color="k", markersize=3, label="held at limit")
        _segments(ax, starts, label=j < 2)
        ax.set_ylabel(f"θ{j + 1} (rad)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc=_free_corner(ax, t, sig.scene6[:, 3 + j]), fontsize=7, framealpha=0.7)
    ax = axes[N_ARM]
    for w, name in enumerate(WHEEL_JOINT_NAMES):
        ax.plot(t, sig.speeds[:, N_ARM + w], label=f"{name} (u{w + 1})", linewidth=1.0)
    vmax = sig.cfg.plant.max_wheel_speed
    ax.axhline(vmax, color="r", linestyle=":", linewidth=1.2, label=f"±{vmax:g} rad/s limit")
    ax.axhline(-vmax, color="r", linestyle=":", linewidth=1.2)
    _segments(ax, starts, label=False)
    ax.set_ylabel("wheel speed (rad/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.7)
    for ax in axes[-2:]:
        ax.set_xlabel("time (s)")
    fig.suptitle("Arm joints against their limits, wheel speeds against the speed limit")
    fig.tight_layout()
    return fig


def lift_figure(lift: LiftSignals, events: Sequence[dict]):
    """Cylinder position, clamp and lift pressure, the coil/switch timeline; faults and E-stops marked."""
    plt = pyplot()
    fig, axes = plt.subplots(LIFT_AXES, 1, figsize=(10, 8), sharex=True)
    if lift.position is not None:
        axes[0].plot(lift.position[0], lift.position[1], label="main cylinder")
    axes[0].set_ylabel("position (m)")
    if lift.pressures is not None:
        axes[1].plot(lift.pressures[0], lift.pressures[1][:, 0] * 1e-6, label="lift pressure")
        axes[1].plot(lift.pressures[0], lift.pressures[1][:, 1] * 1e-6, label="clamp pressure")
    axes[1].set_ylabel("pressure (MPa)")
    names = [n for n in LIFT_BOOLS if n in lift.bools]
    for i, name in enumerate(names):
        t, v = lift.held_to_end(*lift.bools[name])
        axes[2].step(t, 1.2 * i + 0.9 * v.astype(float), where="post", label=name.upper())
    axes[2].set_yticks([1.2 * i + 0.45 for i in range(len(names))], [n.upper() for n in names])
    axes[2].set_ylabel("coil / switch (on = high)")
    axes[2].set_xlabel("time (s)")
    marked: set[str] = set()
    for e in events:
        if e["kind"] == "command":  # the cycle's phases, labelled along the top
            for ax in axes:
                ax.axvline(e["t"], color="0.6", linestyle="--", linewidth=0.8)
            axes[0].text(e["t"], 1.0, f" {e['detail']}", transform=axes[0].get_xaxis_transform(), fontsize=7,
                         va="bottom", rotation=30)
        if e["kind"] in ("fault", "estop"):
            style = {"fault": ("r", "fault"), "estop": ("m", "E-stop")}[e["kind"]]
            for ax in axes:
                ax.axvline(e["t"], color=style[0], linewidth=1.5,
                           label=style[1] if ax is axes[0] and style[1] not in marked else None)
            marked.add(style[1])
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if ax is not axes[2] and ax.get_legend_handles_labels()[0]:  # the timeline is labelled by its ticks
            ax.legend(loc="upper right", fontsize=8)
    axes[0].set_title("Hydraulic lift: cylinder, pressures and the Y1/YN1/Y2/B2/A1 timeline", pad=22)
    fig.tight_layout()
    return fig
