"""The workcell's trajectory_node: the cell's plan, and the reference gated on the cell's status.

It is :class:`youbot_traj.trajectory_node.TrajectoryNode` (same name, topics and parameters, plus
``cell.*``) with its two hooks filled. The plan is the cell's
(:func:`youbot_cell.cell_plan.cell_plan`: through the waiting pose, with "approach" and "leave"),
and at tick k the node publishes rows r_k and r_{k+1} of :class:`youbot_cell.cell_plan.ReferenceGate`
stepped on the ``cell/status`` stamped t_{k−1} (on the gate without the permit, or on robot hold,
the row stays). In lockstep it waits for that status (so a cell's reference is not published
ahead: its next row depends on the previous tick's status); past the last row it keeps publishing
the last one.
"""

from __future__ import annotations

import sys
from collections import deque

from sensor_msgs.msg import JointState

from youbot_cell.config import CellConfig
from youbot_core.trajectory import TrajectoryPlan
from youbot_ros import qos, topics
from youbot_ros.main import run_node
from youbot_ros.previous_tick import PreviousTick
from youbot_traj.trajectory_node import TrajectoryNode
from youbot_cell.cell_plan import ReferenceGate, cell_plan
from youbot_cell.cell_step import NOTHING_GIVEN, CellStatus


class CellTrajectoryNode(TrajectoryNode):
    """The cell's plan; each clock tick's reference once the previous tick's cell status is in."""

    GROUPS = {**TrajectoryNode.GROUPS, "cell": CellConfig}

    def __init__(self, **node_kwargs) -> None:
        super().__init__(**node_kwargs)
        self.statuses: PreviousTick[CellStatus] = PreviousTick(
            wait=bool(self.get_parameter("use_sim_time").value), first=NOTHING_GIVEN)  # lockstep waits
        self.clocks: deque[int] = deque()
        self.prev_ns: int | None = None
        self.create_subscription(JointState, topics.CELL_STATUS, self.on_cell_status, qos.STREAM)

    def make_plan(self) -> TrajectoryPlan:
        cfg = self.cfg
        self.gate = ReferenceGate(cell_plan(cfg["task"], cfg["cell"], self.k, cfg["trajectory"]))
        return self.gate.plan.plan

    def on_cell_status(self, msg: JointState) -> None:
        if (why := self.statuses.take(msg, topics.CELL_STATUS_FIELDS, CellStatus.from_values)) is not None:
            self.get_logger().warning(f"cell/status dropped: {why}")
            return
        self.publish_gated()

    def on_tick(self, now_ns: int) -> None:
        if (self.clocks and now_ns <= self.clocks[-1]) or (self.prev_ns is not None and now_ns <= self.prev_ns):
            return
        self.clocks.append(now_ns)
        self.publish_gated()

    def publish_gated(self) -> None:
        """Publish the reference of every clock tick whose previous tick's cell status is there."""
        while self.clocks:
            status = self.statuses.get(self.prev_ns)
            if status is None:
                return
            now = self.clocks.popleft()
            rows = self.plan.rows[list(self.gate.step(status.outputs))]
            self.publish_reference(now, rows)
            self.prev_ns = now


def main(args: list[str] | None = None) -> int:
    return run_node(CellTrajectoryNode, args)


if __name__ == "__main__":
    sys.exit(main())
