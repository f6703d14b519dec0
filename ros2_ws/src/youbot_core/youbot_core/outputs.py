"""The capstone deliverables, written the same way by youbot-sim and by bag analysis.

- ``youbot_scene6.csv``: N×13 φ, x, y, J1..J5, W1..W4, gripper (CoppeliaSim scene 6);
- ``reference_scene8.csv``: N×13 r11..r33, px, py, pz, gripper (scene 8);
- ``xerr.csv``: header ``t,wx,wy,wz,vx,vy,vz``;
- ``xerr.png``: the six error components over time, segment boundaries marked;
- ``summary.json``.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from youbot_core.trajectory import SEGMENT_NAMES

XERR_HEADER = "t,wx,wy,wz,vx,vy,vz"
XERR_LABELS = ("ωx (rad)", "ωy (rad)", "ωz (rad)", "vx (m)", "vy (m)", "vz (m)")


def safe_stop_line(prog: str, summary: dict) -> str | None:
    """The line a CLI prints under its verdict when the run latched a safe stop (``summary["safe_stop"]``).

    >>> safe_stop_line("youbot-sim", {"safe_stop": "grasp missed: the gripper closed on nothing"})
    'youbot-sim: the robot latched a safe stop: grasp missed: the gripper closed on nothing'
    >>> safe_stop_line("youbot-sim", {}) is None
    True
    """
    why = summary.get("safe_stop")
    return f"{prog}: the robot latched a safe stop: {why}" if why else None


def write_csv_rows(path: Path, rows: NDArray[np.float64]) -> None:
    """No header, comma separated, full double precision (so runs compare to 1e-9)."""
    np.savetxt(path, rows, delimiter=",", fmt="%.17g")


def write_xerr_csv(path: Path, times: NDArray[np.float64], xerr: NDArray[np.float64]) -> None:
    """``t,wx,wy,wz,vx,vy,vz`` per servo tick."""
    np.savetxt(path, np.column_stack([times, xerr]), delimiter=",", fmt="%.17g", header=XERR_HEADER, comments="")


def plot_xerr(path: Path, times: NDArray[np.float64], xerr: NDArray[np.float64], segment_starts: Sequence[float],
              title: str = "End-effector error X_err", segment_names: Sequence[str] = SEGMENT_NAMES) -> None:
    """xerr.png: ω components (rad) on top, v components (m) below, segments shaded by name."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for ax, cols, unit in ((axes[0], range(3), "rad"), (axes[1], range(3, 6), "m")):
        for j in cols:
            ax.plot(times, xerr[:, j], label=XERR_LABELS[j], linewidth=1.2)
        for i, start in enumerate(segment_starts):
            ax.axvline(start, color="0.6", linestyle="--", linewidth=0.8)
            if ax is axes[0]:
                ax.text(start, 1.0, f" {i + 1} {segment_names[i]}", transform=ax.get_xaxis_transform(),
                        fontsize=7, va="bottom", rotation=30)
        ax.set_ylabel(f"error ({unit})")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_title(title, pad=28)
    axes[1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_deliverables(
    out: Path,
    scene6: NDArray[np.float64],
    reference: NDArray[np.float64],
    dt: float,
    xerr: NDArray[np.float64],
    segment_starts: Sequence[float],
    summary: dict,
    segment_names: Sequence[str] = SEGMENT_NAMES,
) -> dict[str, Path]:
    """Write all five files into ``out`` (created); returns name -> path."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {name: out / name for name in
             ("youbot_scene6.csv", "reference_scene8.csv", "xerr.csv", "xerr.png", "summary.json")}
    times = np.arange(len(xerr)) * dt
    write_csv_rows(paths["youbot_scene6.csv"], scene6)
    write_csv_rows(paths["reference_scene8.csv"], reference)
    write_xerr_csv(paths["xerr.csv"], times, xerr)
    plot_xerr(paths["xerr.png"], times, xerr, segment_starts, segment_names=segment_names)
    paths["summary.json"].write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return paths
