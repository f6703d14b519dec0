"""A recorded run, read from what the product writes: a run directory or a bag. Bad input raises InputError, one line.

- **A run directory of youbot-sim or a youbot-capstone folder**: ``youbot_scene6.csv`` (13 columns, one row
  per 0.01 s frame, as CoppeliaSim plays it: every k-th servo tick) and ``params.yaml`` (the parameters it ran
  with); a workcell run also ``lift_ground_truth.csv`` (the lift's truth per servo tick: its platform's stroke,
  of which the frames' rows are taken).
- **A bag** (a rosbag2 directory, an ``.mcap`` file, or a youbot-launch run directory holding ``bag/``): read
  and turned into the same rows by youbot-analyze's own code (``youbot_analysis``: ``read_bag``,
  ``extract``), the task from the bag's ``/task/config``, a cell's lift from ``/lift/ground_truth``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from youbot_cell.config import CellSimConfig
from youbot_core.errors import InputError, YoubotError
from youbot_core.trajectory import FRAME_S

from youbot_physics.check import RunInput
from youbot_mujoco.mjcf import lift_geometry

SCENE6, PARAMS, LIFT_TRUTH = "youbot_scene6.csv", "params.yaml", "lift_ground_truth.csv"
SCENE6_COLUMNS = 13


def read_csv_table(path: Path, columns: int | None, *, header: bool = False) -> np.ndarray:
    """A comma-separated table of finite numbers, ``columns`` wide (None: as the first row); InputError naming
    the first bad line, column or value.

    >>> import tempfile, os
    >>> f = Path(tempfile.mkdtemp()) / "t.csv"; _ = f.write_text("1,2\\n3,nan\\n")
    >>> read_csv_table(f, 2)
    Traceback (most recent call last):
    ...
    youbot_core.errors.InputError: t.csv: line 2, column 2 is nan, not a finite number
    """
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError:
        raise InputError(f"{path.name}: not a text file") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror}") from None
    rows = []
    for number, line in enumerate(lines[1:] if header else lines, start=2 if header else 1):
        if not line.strip():
            continue
        cells = line.split(",")
        want = columns if columns is not None else (len(rows[0]) if rows else len(cells))
        if len(cells) != want:
            raise InputError(f"{path.name}: line {number} has {len(cells)} columns, expected {want}")
        values = []
        for col, cell in enumerate(cells, start=1):
            try:
                value = float(cell)
            except ValueError:
                raise InputError(f"{path.name}: line {number}, column {col} is {cell.strip()!r}, not a number") from None
            if not math.isfinite(value):
                raise InputError(f"{path.name}: line {number}, column {col} is {cell.strip()}, not a finite number")
            values.append(value)
        rows.append(values)
    if len(rows) < 2:
        raise InputError(f"{path.name}: {'empty' if not rows else 'one row'}: a run needs at least two rows")
    return np.array(rows, dtype=float)


def check_rows(rows: np.ndarray, name: str) -> None:
    """The gripper column holds 0 (open) or 1 (closed), as the capstone's CSV does."""
    bad = np.flatnonzero((rows[:, 12] != 0.0) & (rows[:, 12] != 1.0))
    if len(bad):
        raise InputError(f"{name}: row {int(bad[0]) + 1}: the gripper column (13) is {rows[bad[0], 12]:g}, "
                         "it must be 0 (open) or 1 (closed)")


def run_input(rows: np.ndarray, cfg: CellSimConfig, source: str, lift_stroke_m: np.ndarray | None = None,
              dt: float | None = None) -> RunInput:
    """The check's input from the rows (every ``dt`` s; default the servo period), the run's config and, in a
    cell, its lift's stroke per row (m)."""
    task = cfg.task
    lift, platform = None, None
    if cfg.cell.enabled:
        from youbot_cell.cell_plan import cell_task

        task = cell_task(task, cfg.cell)
        if lift_stroke_m is None:
            raise InputError(f"{source}: a workcell run (cell.enabled) needs its lift's recorded stroke: no "
                             f"{LIFT_TRUTH} (youbot-sim writes it) and no /lift/ground_truth")
        lift = lift_geometry(cfg.cell)
        platform = np.array([cfg.cell.platform_height_m(float(x)) for x in lift_stroke_m])
    return RunInput(rows, cfg.dt if dt is None else dt, task, cfg.trajectory.gripper_time, lift, platform, source)


def from_directory(path: Path) -> RunInput:
    """A youbot-sim run directory or a youbot-capstone folder."""
    csv, params = path / SCENE6, path / PARAMS
    if not csv.is_file():
        raise InputError(f"{path}: no {SCENE6} and no bag: give a run directory of youbot-sim, youbot-launch or "
                         "youbot-capstone, or a bag")
    if not params.is_file():
        raise InputError(f"{path}: no {PARAMS} beside {SCENE6}: the parameters the run ran with are needed (its "
                         "task: where the cube starts and goes)")
    cfg = CellSimConfig.from_file(params)
    rows = read_csv_table(csv, SCENE6_COLUMNS)
    check_rows(rows, SCENE6)
    stroke = None
    if cfg.cell.enabled and (path / LIFT_TRUTH).is_file():
        truth = read_csv_table(path / LIFT_TRUTH, None, header=True)[::cfg.control.k]  # the frames' ticks
        if len(truth) != len(rows):
            raise InputError(f"{LIFT_TRUTH} has {len(truth)} rows at the frames and {SCENE6} {len(rows)}: one per "
                             f"tick in {LIFT_TRUTH}, one per 0.01 s in {SCENE6}")
        stroke = truth[:, 1]
    return run_input(rows, cfg, str(path), stroke, dt=FRAME_S)


def from_signals(sig: Any, source: str) -> RunInput:
    """From youbot-analyze's extracted signals (``youbot_analysis.signals.RunSignals``)."""
    if not sig.config_source.startswith("/"):
        raise InputError(f"{source}: {sig.config_source}: which task the run had is unknown (its cube's start)")
    stroke = np.asarray(sig.cell.truth)[:, 0] if sig.cell is not None else None
    rows = np.asarray(sig.scene6, dtype=float)
    if not np.all(np.isfinite(rows)):
        raise InputError(f"{source}: the recorded states hold a value that is not finite")
    return run_input(rows, sig.cfg, source, stroke)


def is_bag(path: Path) -> bool:
    return path.is_file() or (path / "metadata.yaml").is_file() or any(path.glob("*.mcap"))


def from_bag(path: Path) -> RunInput:
    """A bag: youbot-analyze's reader and extraction, then :func:`from_signals`."""
    from youbot_analysis.bag import read_bag
    from youbot_analysis.signals import extract

    return from_signals(extract(read_bag(path)), str(path))


def read_run(path: Path) -> RunInput:
    """The run at ``path`` (see the module docstring); InputError when it is none."""
    if not path.exists():
        raise InputError(f"{path}: no such file or directory")
    try:
        if path.is_dir() and (path / SCENE6).is_file():
            return from_directory(path)
        if path.is_dir() and (path / "bag").is_dir():
            return from_bag(path / "bag")
        if is_bag(path):
            return from_bag(path)
        return from_directory(path)
    except InputError:
        raise
    except YoubotError as exc:
        raise InputError(str(exc)) from None
