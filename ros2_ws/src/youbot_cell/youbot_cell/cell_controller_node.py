"""The workcell's controller_node: the robot's controller with the lift zone's guard in its command hook.

It is :class:`youbot_control.controller_node.ControllerNode` (same name, topics and parameters,
plus ``cell.*``) that also reads ``cell/status``. Each step acts on the status of the previous tick
(in lockstep it waits for it) through :class:`youbot_cell.zone_guard.GuardedController`: on robot
hold it commands zero, and without the permit it commands zero rather than let the robot enter the
lift zone or go deeper in (a WARN ``zone_guard`` diagnostic when that starts). The batch cell steps
the same guarded controller.
"""

from __future__ import annotations

import sys

import numpy as np
from sensor_msgs.msg import JointState

from youbot_control.controller_node import ControllerNode
from youbot_core import servo
from youbot_cell.config import CellConfig
from youbot_core.control import FeedbackResult
from youbot_ros import qos, topics
from youbot_ros.convert import ns_to_time
from youbot_ros.main import run_node
from youbot_ros.previous_tick import PreviousTick
from youbot_cell.cell_step import NOTHING_GIVEN, CellStatus
from youbot_cell.zone_guard import GuardedController


class CellControllerNode(ControllerNode):
    """The controller whose command passes the zone guard, on the cell's status of the previous tick."""

    GROUPS = {**ControllerNode.GROUPS, "cell": CellConfig}

    def __init__(self, **node_kwargs) -> None:
        super().__init__(**node_kwargs)
        self.cell: CellConfig = self.cfg["cell"]
        self.guarded = GuardedController(self.controller, self.cell, servo.PlantStep(self.dt, self.plant_cfg.max_speed))
        self.statuses: PreviousTick[CellStatus] = PreviousTick(
            wait=bool(self.get_parameter("use_sim_time").value), first=NOTHING_GIVEN)  # lockstep waits for it
        self.guarding = ""
        self.create_subscription(JointState, topics.CELL_STATUS, self.on_cell_status, qos.STREAM)

    def on_cell_status(self, msg: JointState) -> None:
        if (why := self.statuses.take(msg, topics.CELL_STATUS_FIELDS, CellStatus.from_values)) is not None:
            return self._drop(msg.header.stamp, f"cell status dropped: {why}")
        self.step()

    def command(self, stamp_ns: int, config: np.ndarray, xd: np.ndarray,
                xd_next: np.ndarray) -> tuple[FeedbackResult, np.ndarray] | None:
        """The guarded command, once the cell's status of the previous tick is there (lockstep waits)."""
        given = self.statuses.get(self.done_ns if self.done_ns >= 0 else None)
        if given is None:
            return None
        step = self.guarded.step(config, xd, xd_next, permit=given.outputs.permit, hold=given.outputs.robot_hold)
        if step.reason and step.reason != self.guarding:
            self.diag.reject(ns_to_time(stamp_ns), step.reason, kind="zone_guard")
        self.guarding = step.reason
        return step.feedback, step.controls


def main(args: list[str] | None = None) -> int:
    return run_node(CellControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
