"""trajectory_node: publishes the pick-and-place reference.

The whole plan once on ``reference/plan`` (latched, so a late subscriber still gets it)
and ``reference/path`` (for visualisation); then the reference of each tick t_k,
``reference/current`` with two points, rows k and k+1 (X_d and X_d,next), stamped t_k. The
reference of t_{k+1} goes out with the ``/clock`` of t_k, one tick ahead (and at the first clock the
references of t_0 and t_1): the plan is fixed, so the controller has each tick's reference before
the state of that tick exists, and the tick's chain (plant, odometry, controller) never waits on
this node. Ticks count from the first clock value (0 in lockstep, the plant's start in realtime).
It reacts only to the clock, so in lockstep mode it is as deterministic as the plant that drives
the clock.

In a workcell (``cell.enabled``) the plan is the cell's (:func:`youbot_cell.cell_plan.cell_plan`:
through the waiting pose, with "approach" and "leave"), and the reference is gated: at tick k the
node publishes rows r_k and r_{k+1}, where r_{k+1} = :func:`youbot_cell.cell_plan.next_row` of the
``cell/status`` stamped t_{k−1} (on the gate without the permit, or on robot hold, the row stays).
In lockstep it waits for that status (so a cell's reference is not published ahead: its next row
depends on the previous tick's status); past the last row it keeps publishing the last one.
"""

from __future__ import annotations

import sys
from collections import deque

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Path
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from youbot_core.cell_config import CellConfig
from youbot_core.sim_config import SimConfig
from youbot_core.control import ControlConfig
from youbot_core.task import Task
from youbot_core.trajectory import TrajectoryOptions, reach_warning
from youbot_ros import qos, topics
from youbot_ros.convert import ns_to_tick, ns_to_time, path_msg, rows_to_trajectory, tick_to_ns, time_to_ns
from youbot_ros.previous_tick import PreviousTick
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups
from youbot_cell.cell_plan import CellPlan, cell_plan
from youbot_cell.cell_step import NOTHING_GIVEN, CellStatus

GROUPS = {"task": Task, "trajectory": TrajectoryOptions, "control": ControlConfig, "cell": CellConfig}


class TrajectoryNode(Node):
    """Plans with SimConfig.plan (youbot_core.plan_trajectory) and publishes the plan and the per-tick reference."""

    def __init__(self, **node_kwargs) -> None:
        super().__init__("trajectory_node", **node_kwargs)
        cfg = declare_groups(self, GROUPS)
        task: Task = cfg["task"]
        self.k = cfg["control"].k
        self.cell: CellConfig = cfg["cell"]
        self.gated: CellPlan | None = None
        if self.cell.enabled:
            self.gated = cell_plan(task, self.cell, self.k, cfg["trajectory"])
            self.plan = self.gated.plan
            self.statuses: PreviousTick[CellStatus] = PreviousTick(
                wait=bool(self.get_parameter("use_sim_time").value), first=NOTHING_GIVEN)  # lockstep waits
            self.clocks: deque[int] = deque()
            self.row = 0
            self.prev_ns: int | None = None
            self.create_subscription(JointState, topics.CELL_STATUS, self.on_cell_status, qos.STREAM)
        else:
            self.plan = SimConfig(task=task, trajectory=cfg["trajectory"], control=cfg["control"]).plan()
        self.last_tick = len(self.plan.rows) - 2  # the last tick that has a "next" row
        self.published_tick = -1
        self.t0_ns: int | None = None  # first clock value: 0 in lockstep, wall time in realtime
        self.plan_pub = self.create_publisher(JointTrajectory, topics.PLAN, qos.LATCHED)
        self.path_pub = self.create_publisher(Path, topics.PATH, qos.LATCHED)
        self.ref_pub = self.create_publisher(JointTrajectory, topics.REFERENCE, qos.STREAM)
        self.ref_msg: JointTrajectory | None = None  # made on the first tick, filled again on every later one
        self.create_subscription(Clock, topics.CLOCK, self.on_clock, qos.STREAM)
        now = self.get_clock().now().to_msg()  # 0 in lockstep (no clock yet), wall time in realtime
        self.plan_pub.publish(rows_to_trajectory(now, self.plan.rows, self.plan.dt))
        self.path_pub.publish(path_msg(now, self.plan.rows, self.plan.dt, every=max(1, 10 * self.k)))
        self.get_logger().info(
            f"plan: {len(self.plan.rows)} rows, {self.plan.duration_s:.2f} s at {100 * self.k} Hz"
        )
        if (warning := reach_warning(self.plan)) is not None:
            self.get_logger().warning(warning.removeprefix("warning: "))

    def on_cell_status(self, msg: JointState) -> None:
        if (why := self.statuses.take(msg, topics.CELL_STATUS_FIELDS, CellStatus.from_values)) is not None:
            self.get_logger().warning(f"cell/status dropped: {why}")
            return
        self.publish_gated()

    def publish_gated(self) -> None:
        """Publish the reference of every clock tick whose previous tick's cell status is there."""
        gated = self.gated
        while self.clocks:
            status = self.statuses.get(self.prev_ns)
            if status is None:
                return
            now = self.clocks.popleft()
            following = gated.following(self.row, status.outputs)
            rows = self.plan.rows[[self.row, following]]
            self.publish_reference(ns_to_time(now), rows)
            self.row, self.prev_ns = following, now

    def on_clock(self, msg: Clock) -> None:
        now = time_to_ns(msg.clock)
        if self.gated is not None:
            if (self.clocks and now <= self.clocks[-1]) or (self.prev_ns is not None and now <= self.prev_ns):
                return
            self.clocks.append(now)
            return self.publish_gated()
        if self.t0_ns is None:
            self.t0_ns = now  # the plant's tick 0 (transient-local history delivers it first)
        tick = ns_to_tick(now - self.t0_ns, self.k)
        for ahead in (tick, tick + 1):  # t_k if not yet out (the first clock), and t_{k+1} ahead
            if self.published_tick < ahead <= self.last_tick:
                self.published_tick = ahead
                stamp = ns_to_time(self.t0_ns + tick_to_ns(ahead, self.k))
                self.publish_reference(stamp, self.plan.rows[ahead : ahead + 2])

    def publish_reference(self, stamp: Time, rows: np.ndarray) -> None:
        """/reference/current: rows k and k+1 (X_d, X_d,next and the gripper), stamped t_k."""
        self.ref_msg = rows_to_trajectory(stamp, rows, self.plan.dt, out=self.ref_msg)
        self.ref_pub.publish(self.ref_msg)


def main(args: list[str] | None = None) -> int:
    return run_node(TrajectoryNode, args)


if __name__ == "__main__":
    sys.exit(main())
