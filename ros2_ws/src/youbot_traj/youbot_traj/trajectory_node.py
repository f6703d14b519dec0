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

Two hooks let a layer on top change what goes out without this module knowing of it:
:meth:`TrajectoryNode.make_plan` (the plan) and :meth:`TrajectoryNode.on_tick` (what each clock
tick publishes). The workcell's trajectory node (``youbot_cell``) plans through a waiting pose and
gates the reference on the cell's status.
"""

from __future__ import annotations

import sys

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Path
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import JointTrajectory

from youbot_core.sim_config import SimConfig
from youbot_core.control import ControlConfig
from youbot_core.task import Task
from youbot_core.trajectory import TrajectoryOptions, TrajectoryPlan, reach_warning
from youbot_ros import qos, topics
from youbot_ros.convert import ns_to_tick, ns_to_time, path_msg, rows_to_trajectory, tick_to_ns, time_to_ns
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups

GROUPS = {"task": Task, "trajectory": TrajectoryOptions, "control": ControlConfig}


class TrajectoryNode(Node):
    """Plans with SimConfig.plan (youbot_core.plan_trajectory) and publishes the plan and the per-tick reference."""

    #: The parameter groups it declares (a layer's node adds its own).
    GROUPS: dict[str, type] = GROUPS

    def __init__(self, **node_kwargs) -> None:
        super().__init__("trajectory_node", **node_kwargs)
        cfg = self.cfg = declare_groups(self, self.GROUPS)
        self.k = cfg["control"].k
        self.plan = self.make_plan()
        self.last_tick = len(self.plan.rows) - 2  # the last tick that has a "next" row
        self.published_tick = -1
        self.t0_ns: int | None = None  # first clock value: 0 in lockstep, wall time in realtime
        self.plan_pub = self.create_publisher(JointTrajectory, topics.PLAN, qos.LATCHED)
        self.path_pub = self.create_publisher(Path, topics.PATH, qos.LATCHED)
        self.ref_pub = self.create_publisher(JointTrajectory, topics.REFERENCE, qos.STREAM)
        self.ref_msg: JointTrajectory | None = None  # made on the first tick, filled again on every later one
        self.diag = NodeDiagnostics(self)  # its health at 1 Hz of the clock, as every node's
        self.create_subscription(Clock, topics.CLOCK, self.on_clock, qos.STREAM)
        now = self.get_clock().now().to_msg()  # 0 in lockstep (no clock yet), wall time in realtime
        self.plan_pub.publish(rows_to_trajectory(now, self.plan.rows, self.plan.dt))
        self.path_pub.publish(path_msg(now, self.plan.rows, self.plan.dt, every=max(1, 10 * self.k)))
        self.get_logger().info(
            f"plan: {len(self.plan.rows)} rows, {self.plan.duration_s:.2f} s at {100 * self.k} Hz"
        )
        if (warning := reach_warning(self.plan)) is not None:
            self.get_logger().warning(warning.removeprefix("warning: "))

    def make_plan(self) -> TrajectoryPlan:
        """The hook for the plan (from :attr:`cfg`, the declared groups): here the task's eight segments."""
        cfg = self.cfg
        return SimConfig(task=cfg["task"], trajectory=cfg["trajectory"], control=cfg["control"]).plan()

    def on_clock(self, msg: Clock) -> None:
        now_ns = time_to_ns(msg.clock)
        self.on_tick(now_ns)
        self.diag.tick(now_ns)

    def on_tick(self, now_ns: int) -> None:
        """The hook for what a clock tick publishes: here the reference of t_{k+1}, a tick ahead (and at
        the first clock t_0's too), since the plan is fixed."""
        if self.t0_ns is None:
            self.t0_ns = now_ns  # the plant's tick 0 (transient-local history delivers it first)
        tick = ns_to_tick(now_ns - self.t0_ns, self.k)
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
