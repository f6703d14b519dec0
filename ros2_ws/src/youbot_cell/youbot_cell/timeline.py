"""The cell's timeline: robot segments, zone entries, the permit, the lift's phases and valves on one time axis.

:func:`plot_timeline` draws it from per-tick arrays (:class:`Timeline`), so the batch cell
(``youbot-sim --config cell.yaml``) and a recorded run draw the same figure. matplotlib is
imported only here, when a figure is drawn.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from youbot_cell.cell_invariants import CellSignals


@dataclass(frozen=True)
class Timeline:
    """Per tick (N): time (s), the run's physical truth (:class:`~youbot_cell.cell_invariants.CellSignals`:
    the robot's clearance from the zone, the lift's platform and coils), the supervisor's permit, robot
    clear and robot hold, the lift's sequence phase; the segments' names and start times (s)."""

    t: NDArray[np.float64]
    truth: CellSignals
    permit: NDArray[np.bool_]
    robot_clear: NDArray[np.bool_]
    robot_hold: NDArray[np.bool_]
    phase: Sequence[str]
    segment_names: Sequence[str]
    segment_starts_s: Sequence[float]


def spans(values: Sequence[str]) -> list[tuple[int, int, str]]:
    """Runs of equal values as (first, last + 1, value).

    >>> spans(["a", "a", "b", "a"])
    [(0, 2, 'a'), (2, 3, 'b'), (3, 4, 'a')]
    """
    out: list[tuple[int, int, str]] = []
    for i, v in enumerate(values):
        if out and out[-1][2] == v:
            out[-1] = (out[-1][0], i + 1, v)
        else:
            out.append((i, i + 1, v))
    return out


def plot_timeline(path: Path, tl: Timeline, title: str = "Workcell timeline") -> None:
    """cell_timeline.png (:func:`timeline_figure`)."""
    import matplotlib.pyplot as plt

    fig, _ = timeline_figure(tl, title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def timeline_figure(tl: Timeline, title: str = "Workcell timeline"):
    """Four panels sharing the time axis; the segments named above the top one, the lift's phases inside the
    platform's panel (lanes keep every label apart and inside its axes). Returns (figure, the phase labels)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from youbot_core.plot_labels import legend_outside, time_labels

    t, truth = tl.t, tl.truth
    fig, axes = plt.subplots(4, 1, figsize=(11, 8), sharex=True, gridspec_kw={"height_ratios": [1.2, 1, 1.2, 1]})
    ax = axes[0]
    ax.plot(t, truth.clearance_m, color="tab:blue", linewidth=1.2, label="clearance from the zone")
    ax.axhline(0.0, color="k", linewidth=0.8)
    ax.fill_between(t, 0, 1, where=truth.clearance_m <= 0, transform=ax.get_xaxis_transform(), color="tab:red",
                    alpha=0.15, label="robot in the zone")
    for start in tl.segment_starts_s:
        ax.axvline(start, color="0.6", linestyle="--", linewidth=0.7)
    ax.set_ylabel("clearance (m)")
    legend_outside(ax, fontsize=7)
    ax = axes[1]
    for offset, (name, values, color) in enumerate((("permit", tl.permit, "tab:green"),
                                                    ("robot clear", tl.robot_clear, "tab:orange"),
                                                    ("robot hold", tl.robot_hold, "tab:red"))):
        ax.step(t, 2 * offset + np.asarray(values, dtype=float), where="post", color=color, label=name)
    ax.set_yticks([0.5, 2.5, 4.5], ["permit", "robot clear", "robot hold"], fontsize=7)
    ax.set_ylabel("supervisor")
    ax = axes[2]
    ax.plot(t, truth.position_m, color="tab:purple", linewidth=1.2)
    phases = spans(tl.phase)
    for first, end, _ in phases:
        ax.axvspan(t[first], t[min(end, len(t) - 1)], alpha=0.08, color="tab:purple")
    ax.set_ylabel("platform (m)")
    # Room above the platform's travel for the phase labels, which start at the top edge.
    low, high = ax.get_ylim()
    ax.set_ylim(low, high + 0.6 * (high - low))
    ax = axes[3]
    coils = (("Y1 up", truth.coils.y1), ("YN1 down", truth.coils.yn1), ("Y2 clamp", truth.coils.y2),
             ("YN2 release", truth.coils.yn2))
    for offset, (name, values) in enumerate(coils):
        ax.step(t, 2 * offset + np.asarray(values, dtype=float), where="post", label=name)
    ax.set_yticks([0.5 + 2 * i for i in range(len(coils))], [name for name, _ in coils], fontsize=7)
    ax.set_ylabel("valves")
    ax.set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    time_labels(axes[0], tl.segment_starts_s, tl.segment_names)
    labels = time_labels(axes[2], [t[first] for first, _, _ in phases], [phase for _, _, phase in phases],
                         inside=True)
    fig.tight_layout()
    return fig, labels
