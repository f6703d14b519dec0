"""trajectory_node: publishes the pick-and-place reference.

The whole plan once on ``reference/plan`` (latched, so a late subscriber still gets it)
and ``reference/path`` (for visualisation); then, for every ``/clock`` tick t_k, the
current reference ``reference/current`` with two points, rows k and k+1 (X_d and
X_d,next), stamped t_k. Ticks count from the first clock value (0 in lockstep, the
plant's start in realtime). It reacts only to the clock, so in lockstep mode it is as
deterministic as the plant that drives the clock.
"""

from __future__ import annotations

import sys

from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import JointTrajectory
from nav_msgs.msg import Path

from youbot_core.sim_config import SimConfig
from youbot_core.control import ControlConfig
from youbot_core.task import Task
from youbot_core.trajectory import TrajectoryOptions
from youbot_ros import qos, topics
from youbot_ros.convert import ns_to_tick, ns_to_time, path_msg, rows_to_trajectory, tick_to_ns, time_to_ns
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups

GROUPS = {"task": Task, "trajectory": TrajectoryOptions, "control": ControlConfig}


class TrajectoryNode(Node):
    """Plans with SimConfig.plan (youbot_core.plan_trajectory) and publishes the plan and the per-tick reference."""

    def __init__(self, **node_kwargs) -> None:
        super().__init__("trajectory_node", **node_kwargs)
        cfg = declare_groups(self, GROUPS)
        task: Task = cfg["task"]
        self.k = cfg["control"].k
        self.plan = SimConfig(task=task, trajectory=cfg["trajectory"], control=cfg["control"]).plan()
        self.last_tick = len(self.plan.rows) - 2  # the last tick that has a "next" row
        self.published_tick = -1
        self.t0_ns: int | None = None  # first clock value: 0 in lockstep, wall time in realtime
        self.plan_pub = self.create_publisher(JointTrajectory, topics.PLAN, qos.LATCHED)
        self.path_pub = self.create_publisher(Path, topics.PATH, qos.LATCHED)
        self.ref_pub = self.create_publisher(JointTrajectory, topics.REFERENCE, qos.STREAM)
        self.create_subscription(Clock, topics.CLOCK, self.on_clock, qos.STREAM)
        now = self.get_clock().now().to_msg()  # 0 in lockstep (no clock yet), wall time in realtime
        self.plan_pub.publish(rows_to_trajectory(now, self.plan.rows, self.plan.dt))
        self.path_pub.publish(path_msg(now, self.plan.rows, self.plan.dt, every=max(1, 10 * self.k)))
        self.get_logger().info(
            f"plan: {len(self.plan.rows)} rows, {self.plan.duration_s:.2f} s at {100 * self.k} Hz"
        )

    def on_clock(self, msg: Clock) -> None:
        now = time_to_ns(msg.clock)
        if self.t0_ns is None:
            self.t0_ns = now  # the plant's tick 0 (transient-local history delivers it first)
        tick = ns_to_tick(now - self.t0_ns, self.k)
        if tick <= self.published_tick or tick > self.last_tick:
            return
        self.published_tick = tick
        stamp = ns_to_time(self.t0_ns + tick_to_ns(tick, self.k))
        self.ref_pub.publish(rows_to_trajectory(stamp, self.plan.rows[tick : tick + 2], self.plan.dt))


def main(args: list[str] | None = None) -> int:
    return run_node(TrajectoryNode, args)


if __name__ == "__main__":
    sys.exit(main())
