"""A recorded workcell run (``cell.enabled``): its supervisor statuses and the lift's truth per tick, and the report.

The statuses come from ``/cell/status`` and the lift's physical truth from
``/lift/ground_truth``, both stamped per tick; the report is
:func:`youbot_cell.cell_report.cell_report`, the function the batch cell's summary uses, on the
recorded arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_bag.errors import BagError
from youbot_cell.config import CellSimConfig
from youbot_ros import topics
from youbot_cell.cell_plan import CellPlan, cell_plan
from youbot_cell.cell_step import CellStatus

from youbot_analysis.bag import Bag

CELL_STATUS, LIFT_GROUND_TRUTH = (topics.spec(n).path for n in (topics.CELL_STATUS, topics.LIFT_GROUND_TRUTH))


@dataclass(frozen=True)
class CellBag:
    """Per recorded tick: the supervisor's status and the lift's ground truth (N, 8); the cell's plan."""

    plan: CellPlan
    statuses: list[CellStatus]
    truth: NDArray[np.float64]

    def rows(self) -> NDArray[np.int64]:
        from youbot_cell.cell_report import followed_rows

        return followed_rows(self.plan, self.statuses)


def plan_of(cfg: CellSimConfig) -> CellPlan:
    return cell_plan(cfg.task, cfg.cell, cfg.control.k, cfg.trajectory)


def read_cell(bag: Bag, cfg: CellSimConfig, ticks: list[int], by_tick) -> CellBag:
    """The cell's per-tick signals at the run's ``ticks``; BagError if a tick lacks one."""
    bag.require(CELL_STATUS, LIFT_GROUND_TRUTH)
    dt = cfg.dt
    status, truth = by_tick(bag.messages(CELL_STATUS), dt), by_tick(bag.messages(LIFT_GROUND_TRUTH), dt)
    missing = [t for t in ticks if t not in status or t not in truth]
    if missing:
        raise BagError(f"{bag.path}: {CELL_STATUS} or {LIFT_GROUND_TRUTH} has no message at tick {missing[0]} "
                       f"({len(missing)} ticks without)")
    statuses = [CellStatus.from_values(list(status[t].position)) for t in ticks]
    return CellBag(plan_of(cfg), statuses, np.array([list(truth[t].position) for t in ticks], dtype=float))
