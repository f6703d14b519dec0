"""joints.png and lift.png (matplotlib, Agg backend). xerr.png is youbot_core.outputs.plot_xerr."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from youbot_core.model import N_ARM, WHEEL_JOINT_NAMES
from youbot_core.plot_labels import legend_outside, time_labels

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


def _segments(ax, starts: Sequence[float]) -> None:
    for start in starts:
        ax.axvline(start, color="0.6", linestyle="--", linewidth=0.8)


def plot_joints(path: Path, sig: RunSignals) -> Path:
    """joints.png."""
    return _save(joints_figure(sig), path)


def plot_lift(path: Path, lift: LiftSignals, events: Sequence[dict]) -> Path:
    """lift.png."""
    return _save(lift_figure(lift, events), path)


def _save(fig, path: Path) -> Path:
    plt = pyplot()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def joints_figure(sig: RunSignals):
    """Arm joint angles against their limits (one axes per joint) and wheel speeds against the speed limit;
    one legend for all the panels below them, the segments named above the top row."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), sharex=True)
    axes = axes.ravel()
    t = sig.times
    limits = sig.cfg.control.joint_limits
    starts = sig.plan.segment_starts_s
    handles: dict = {}
    for j in range(N_ARM):
        ax = axes[j]
        ax.plot(t, sig.scene6[:, 3 + j], color=f"C{j}")
        lo, hi = limits[j]
        handles["joint limits"] = ax.axhline(lo, color="r", linestyle=":", linewidth=1.2)
        ax.axhline(hi, color="r", linestyle=":", linewidth=1.2)
        hits = np.nonzero(sig.limited[:, j])[0]
        if len(hits):
            handles["limited (at a joint limit)"] = ax.plot(t[hits], sig.scene6[hits, 3 + j], "x", color="k",
                                                       markersize=3)[0]
        _segments(ax, starts)
        ax.set_ylabel(f"θ{j + 1} (rad)")
        ax.grid(True, alpha=0.3)
    ax = axes[N_ARM]
    for w, name in enumerate(WHEEL_JOINT_NAMES):
        handles[f"{name} (u{w + 1})"] = ax.plot(t, sig.speeds[:, N_ARM + w], linewidth=1.0, color=f"C{5 + w}")[0]
    vmax = sig.cfg.plant.max_wheel_speed
    handles[f"±{vmax:g} rad/s wheel limit"] = ax.axhline(vmax, color="m", linestyle=":", linewidth=1.2)
    ax.axhline(-vmax, color="m", linestyle=":", linewidth=1.2)
    _segments(ax, starts)
    ax.set_ylabel("wheel speed (rad/s)")
    ax.grid(True, alpha=0.3)
    for ax in axes[-2:]:
        ax.set_xlabel("time (s)")
    fig.suptitle("Arm joints against their limits, wheel speeds against the speed limit")
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=len(handles), fontsize=8,
               frameon=False)
    rect = (0, 0.04, 1, 1)  # the legend's row at the bottom
    fig.tight_layout(rect=rect)
    for ax in axes[:2]:
        time_labels(ax, starts, segment_labels(starts))
    fig.tight_layout(rect=rect)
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
    commands = [e for e in events if e["kind"] == "command"]  # the cycle's phases, labelled along the top
    for e in events:
        if e["kind"] == "command":
            for ax in axes:
                ax.axvline(e["t"], color="0.6", linestyle="--", linewidth=0.8)
        if e["kind"] in ("fault", "estop"):
            style = {"fault": ("r", "fault"), "estop": ("m", "E-stop")}[e["kind"]]
            for ax in axes:
                ax.axvline(e["t"], color=style[0], linewidth=1.5,
                           label=style[1] if ax is axes[0] and style[1] not in marked else None)
            marked.add(style[1])
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if ax is not axes[2] and ax.get_legend_handles_labels()[0]:  # the timeline is labelled by its ticks
            legend_outside(ax, fontsize=8)
    fig.suptitle("Hydraulic lift: cylinder, pressures and the Y1/YN1/Y2/B2/A1 timeline")
    fig.tight_layout()
    time_labels(axes[0], [e["t"] for e in commands], [e["detail"] for e in commands])
    fig.tight_layout()
    return fig
