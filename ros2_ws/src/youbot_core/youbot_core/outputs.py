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


def verdict_line(prog: str, outcome: dict, *, note: str = "", cell: str = "") -> str:
    """The one line every tool prints for a run's outcome: youbot-sim, youbot-launch and youbot-analyze, of a
    robot run or a workcell's. ``outcome``: a ``summary.json`` or a ``/plant/result`` (the plant's
    verdict, :func:`youbot_core.plant_session.verdict`, is in both); what it has of the settling time and
    the run's length is said too. ``note``: said after the verdict (a truncated bag); ``cell``: the
    workcell's clause (youbot_cell.cell_report.cell_clause).

    >>> print(verdict_line("youbot-sim", {"success": True, "grasped": True, "placed": True, "steps": 2119,
    ...     "duration_s": 21.19, "cube_goal_position_error_m": 2e-6, "cube_goal_yaw_error_rad": 1e-7,
    ...     "settling_time_s": 2.18}))
    youbot-sim: SUCCESS: cube PLACED, grasped=True, error 0.00 mm / 0.0000 rad, settling time 2.18 s, 2119 steps (21.19 s)
    >>> print(verdict_line("youbot-launch", {"success": False, "grasped": False, "placed": False, "ticks": 512,
    ...     "sim_time_s": 5.11, "cube_goal_position_error_m": 0.6, "cube_goal_yaw_error_rad": 0.0}))
    youbot-launch: FAILED: cube NOT placed, grasped=False, error 600.00 mm / 0.0000 rad, 511 steps (5.11 s)
    >>> verdict_line("x", {"success": False, "grasped": True, "placed": True, "cube_goal_position_error_m": 0.0,
    ...     "cube_goal_yaw_error_rad": 0.0, "settling_time_s": None}, cell="lift UNCLAMPED").split(": ", 2)[1:]
    ['FAILED (cell)', 'cube placed (not a success), grasped=True, error 0.00 mm / 0.0000 rad, never settled; lift UNCLAMPED']
    """
    ok = bool(outcome["success"])
    if ok:
        cube = "cube PLACED"
    elif outcome.get("placed"):
        cube = "cube placed (not a success)"
    else:
        cube = "cube NOT placed"
    parts = [f"{cube}, grasped={outcome['grasped']}, error {outcome['cube_goal_position_error_m'] * 1000:.2f} mm / "
             f"{outcome['cube_goal_yaw_error_rad']:.4f} rad"]
    if "settling_time_s" in outcome:
        settle = outcome["settling_time_s"]
        parts.append("never settled" if settle is None else f"settling time {settle} s")
    if "steps" in outcome:
        parts.append(f"{outcome['steps']} steps ({outcome['duration_s']:.2f} s)")
    elif "ticks" in outcome:
        parts.append(f"{outcome['ticks'] - 1} steps ({outcome['sim_time_s']:.2f} s)")
    line = f"{prog}: {'SUCCESS' if ok else 'FAILED'}{' (cell)' if cell else ''}{note}: {', '.join(parts)}"
    return f"{line}; {cell}" if cell else line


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
