"""The capstone deliverables, written the same way by youbot-sim, the batch cell and bag analysis.

The capstone's files hold one row per 0.01 s animation frame (:data:`youbot_core.trajectory.FRAME_S`),
whatever the servo rate: at ``k`` servo ticks per frame it keeps every k-th configuration and every
k-th X_err, so CoppeliaSim plays the run in real time and a grader's ``numpy.loadtxt`` or ``csvread``
reads each file as it is:

- ``youbot_scene6.csv``: F×13 φ, x, y, J1..J5, W1..W4, gripper (CoppeliaSim scene 6), no header;
- ``reference_scene8.csv``: F×13 r11..r33, px, py, pz, gripper (scene 8), no header;
- ``xerr.csv``: (F−1)×6 X_err = (ωx, ωy, ωz, vx, vy, vz) at t = 0, 0.01, … s, no header;
- ``xerr_ticks.csv``: every servo tick's X_err with its time, header ``t,wx,wy,wz,vx,vy,vz``;
- ``xerr.png``: the six error components over time, segment boundaries marked;
- ``summary.json``.

F = T/0.01 + 1 for a run of T seconds (:func:`frame_rows`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from youbot_core.metrics import settling_phrase
from youbot_core.trajectory import FRAME_S, SEGMENT_NAMES

XERR_HEADER = "t,wx,wy,wz,vx,vy,vz"
XERR_LABELS = ("ωx (rad)", "ωy (rad)", "ωz (rad)", "vx (m)", "vy (m)", "vz (m)")
#: The files :func:`write_deliverables` writes, in order.
SCENE6, SCENE8, XERR, XERR_TICKS, XERR_PNG, SUMMARY = (
    "youbot_scene6.csv",
    "reference_scene8.csv",
    "xerr.csv",
    "xerr_ticks.csv",
    "xerr.png",
    "summary.json",
)
DELIVERABLES = (SCENE6, SCENE8, XERR, XERR_TICKS, XERR_PNG, SUMMARY)
#: Characters a number takes in the CSVs, its comma included: ``%.17g`` of a value between 0.01 and 10
#: in magnitude is 18 to 21 characters, and most of the numbers in these files are such values.
CSV_CHARS_PER_NUMBER = 20


def verdict_line(prog: str, outcome: dict, *, note: str = "", cell: str = "") -> str:
    """The one line every tool prints for a run's outcome: youbot-sim, youbot-launch and youbot-analyze, of a
    robot run or a workcell's. ``outcome``: a ``summary.json`` or a ``/plant/result`` (the plant's
    verdict, :func:`youbot_core.plant_session.verdict`, is in both); what it has of the settling time and
    the run's length is said too. ``note``: said after the verdict (a truncated bag); ``cell``: the
    workcell's clause (youbot_cell.cell_report.cell_clause).

    >>> print(verdict_line("youbot-sim", {"success": True, "grasped": True, "placed": True, "steps": 2119,
    ...     "duration_s": 21.19, "cube_goal_position_error_m": 2e-6, "cube_goal_yaw_error_rad": 1e-7,
    ...     "settling_time_s": 2.18}))
    youbot-sim: SUCCESS: cube PLACED, grasped=True, error 0.00 mm / 0.0000 rad, settling time 2.18 s, 2119 steps (21.19
    s)
    >>> print(verdict_line("youbot-launch", {"success": False, "grasped": False, "placed": False, "ticks": 512,
    ...     "sim_time_s": 5.11, "cube_goal_position_error_m": 0.6, "cube_goal_yaw_error_rad": 0.0}))
    youbot-launch: FAILED: cube NOT placed, grasped=False, error 600.00 mm / 0.0000 rad, 511 steps (5.11 s)
    >>> verdict_line("x", {"success": False, "grasped": True, "placed": True, "cube_goal_position_error_m": 0.0,
    ...     "cube_goal_yaw_error_rad": 0.0, "settling_time_s": None}, cell="lift UNCLAMPED").split(": ", 2)[1:]
    ['FAILED (cell)', 'cube placed (not a success), grasped=True, error 0.00 mm / 0.0000 rad, never settled; lift
    UNCLAMPED']
    """
    ok = bool(outcome["success"])
    if ok:
        cube = "cube PLACED"
    elif outcome.get("placed"):
        cube = "cube placed (not a success)"
    else:
        cube = "cube NOT placed"
    parts = [
        f"{cube}, grasped={outcome['grasped']}, error {outcome['cube_goal_position_error_m'] * 1000:.2f} mm / "
        f"{outcome['cube_goal_yaw_error_rad']:.4f} rad"
    ]
    if "settling_time_s" in outcome:
        parts.append(settling_phrase(outcome["settling_time_s"]))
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


def ticks_per_frame(dt: float) -> int:
    """k, the servo ticks per 0.01 s frame, of a servo period ``dt`` (s).

    >>> ticks_per_frame(0.01), ticks_per_frame(0.005), ticks_per_frame(0.001)
    (1, 2, 10)
    """
    k = round(FRAME_S / dt)
    if k < 1 or abs(k * dt - FRAME_S) > 1e-9 * FRAME_S:
        raise ValueError(f"a servo period of {dt!r} s is not 0.01 s / k for an integer k")
    return k


def frame_rows(per_tick: NDArray[np.float64], k: int) -> NDArray[np.float64]:
    """Every k-th row from the first: one row per 0.01 s frame of rows recorded at every servo tick.

    >>> frame_rows(np.arange(9.0).reshape(9, 1), 2).ravel().tolist()  # ticks 0..8 at k = 2: frames 0..4
    [0.0, 2.0, 4.0, 6.0, 8.0]
    """
    return per_tick[::k]


def write_csv_rows(path: Path, rows: NDArray[np.float64]) -> None:
    """No header, comma separated, full double precision (so runs compare to 1e-9)."""
    np.savetxt(path, rows, delimiter=",", fmt="%.17g")


def write_xerr_ticks(path: Path, times: NDArray[np.float64], xerr: NDArray[np.float64]) -> None:
    """``t,wx,wy,wz,vx,vy,vz`` per servo tick."""
    np.savetxt(path, np.column_stack([times, xerr]), delimiter=",", fmt="%.17g", header=XERR_HEADER, comments="")


def read_xerr_ticks(path: Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(times (n,), X_err (n, 6)) of an ``xerr_ticks.csv``."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 0], data[:, 1:]


def estimated_bytes(ticks: int, k: int) -> dict[str, int]:
    """About how large the CSVs of a run of ``ticks`` servo steps at ``k`` ticks per frame will be, bytes.

    >>> {name: round(b / 1e6, 1) for name, b in estimated_bytes(188_719, 1).items()}
    {'youbot_scene6.csv': 49.1, 'reference_scene8.csv': 49.1, 'xerr.csv': 22.6, 'xerr_ticks.csv': 26.4}
    """
    frames = ticks // k + 1
    return {
        SCENE6: frames * 13 * CSV_CHARS_PER_NUMBER,
        SCENE8: frames * 13 * CSV_CHARS_PER_NUMBER,
        XERR: (frames - 1) * 6 * CSV_CHARS_PER_NUMBER,
        XERR_TICKS: ticks * 7 * CSV_CHARS_PER_NUMBER,
    }


def gains_text(control) -> str:
    """The controller settings a plot's title names (``control`` a :class:`youbot_core.control.ControlConfig`).

    >>> from youbot_core.control import ControlConfig
    >>> gains_text(ControlConfig(kp=2.0, ki=6.0, anti_windup="none", k=2))
    'Kp = 2 1/s, Ki = 6 1/s², anti-windup none, k = 2 (200 Hz servo)'
    """
    return (
        f"Kp = {control.kp:g} 1/s, Ki = {control.ki:g} 1/s², anti-windup {control.anti_windup}, "
        f"k = {control.k} ({100 * control.k} Hz servo)"
    )


def run_title(label: str, control, task=None) -> str:
    """xerr.png's title: which run (``label``, a name without the machine's paths), its gains, its cube.

    >>> from youbot_core.control import ControlConfig
    >>> from youbot_core.task import Task
    >>> print(run_title("youbot-sim default.yaml", ControlConfig(), Task()))
    End-effector error X_err: youbot-sim default.yaml, cube (1, 0, 0) → (0, -1, -1.571)
    Kp = 2 1/s, Ki = 0 1/s², anti-windup clamp, k = 1 (100 Hz servo)
    """
    cube = ""
    if task is not None:
        start, goal = (", ".join(f"{float(v):.4g}" for v in p) for p in (task.cube_initial, task.cube_goal))
        cube = f", cube ({start}) → ({goal})"
    return f"End-effector error X_err: {label}{cube}\n{gains_text(control)}"


def xerr_figure(
    times: NDArray[np.float64],
    xerr: NDArray[np.float64],
    segment_starts: Sequence[float],
    title: str = "End-effector error X_err",
    segment_names: Sequence[str] = SEGMENT_NAMES,
):
    """xerr.png's figure: ω components (rad) on top, v components (m) below, the segments named above,
    legends beside the axes (never over a trace)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from youbot_core.plot_labels import legend_outside, time_labels

    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for ax, cols, unit in ((axes[0], range(3), "rad"), (axes[1], range(3, 6), "m")):
        for j in cols:
            ax.plot(times, xerr[:, j], label=XERR_LABELS[j], linewidth=1.2)
        for start in segment_starts:
            ax.axvline(start, color="0.6", linestyle="--", linewidth=0.8)
        ax.set_ylabel(f"error ({unit})")
        ax.grid(True, alpha=0.3)
        legend_outside(ax, fontsize=8)
    fig.suptitle(title, fontsize=10)
    axes[1].set_xlabel("time (s)")
    fig.tight_layout()
    time_labels(axes[0], segment_starts, [f"{i + 1} {segment_names[i]}" for i in range(len(segment_starts))])
    fig.tight_layout()
    return fig


def plot_xerr(
    path: Path,
    times: NDArray[np.float64],
    xerr: NDArray[np.float64],
    segment_starts: Sequence[float],
    title: str = "End-effector error X_err",
    segment_names: Sequence[str] = SEGMENT_NAMES,
) -> None:
    """xerr.png (:func:`xerr_figure`)."""
    import matplotlib.pyplot as plt

    fig = xerr_figure(times, xerr, segment_starts, title, segment_names)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_deliverables(
    out: Path,
    scene6: NDArray[np.float64],
    reference: NDArray[np.float64],
    dt: float,
    xerr: NDArray[np.float64],
    segment_starts: Sequence[float],
    summary: Mapping,
    segment_names: Sequence[str] = SEGMENT_NAMES,
    title: str = "End-effector error X_err",
) -> dict[str, Path]:
    """Write the files of :data:`DELIVERABLES` into ``out`` (created); returns name -> path.

    ``scene6`` (N, 13), ``reference`` (N, 13) and ``xerr`` (N−1, 6) hold every servo tick of period ``dt``;
    the capstone files keep one row per 0.01 s frame of them (:func:`frame_rows`), ``xerr_ticks.csv`` all.
    """
    k = ticks_per_frame(dt)
    out.mkdir(parents=True, exist_ok=True)
    paths = {name: out / name for name in DELIVERABLES}
    times = np.arange(len(xerr), dtype=np.float64) * dt
    write_csv_rows(paths[SCENE6], frame_rows(scene6, k))
    write_csv_rows(paths[SCENE8], frame_rows(reference, k))
    write_csv_rows(paths[XERR], frame_rows(xerr, k))
    write_xerr_ticks(paths[XERR_TICKS], times, xerr)
    plot_xerr(paths[XERR_PNG], times, xerr, segment_starts, title=title, segment_names=segment_names)
    paths[SUMMARY].write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return paths
