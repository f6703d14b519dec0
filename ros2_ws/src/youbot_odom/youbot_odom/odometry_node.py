"""odometry_node: mecanum wheel odometry, /joint_states -> /odom.

A message shell around :class:`youbot_core.odometry.WheelOdometry`, the stepper the batch cell runs too:
each joint state's wheel angles update it (the exact arc of MR eq. 13.35); the body twist comes
from the wheel velocities (V_b = F u). The first message sets the wheel reference; the pose starts
at ``task.initial_config``. The covariance grows with the distance travelled, the angle turned and the
wheels' slip model (``odometry.*``, :class:`youbot_core.odometry.OdometryUncertainty`). /odom is
odom -> base_footprint, the transform REP-105 gives the odometry (the scene's /tf carries it).
"""

from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node

from youbot_core.errors import InputError
from youbot_core.mecanum import body_twist
from youbot_core.odometry import OdometryUncertainty, WheelOdometry
from youbot_core.task import Task
from youbot_ros import qos, topics
from youbot_ros.convert import odometry_fields, parse_robot_joint_state, robot_wheel_speeds, tick_example
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups
from youbot_ros.raw_cdr import RawPublisher, RawReader, Sample


class OdometryNode(Node):
    """Integrates wheel increments into the chassis pose (φ, x, y) in the odom frame."""

    def __init__(self, **node_kwargs) -> None:
        super().__init__("odometry_node", **node_kwargs)
        # No layer changes the odometry: it runs as it is in every graph, a workcell's too.
        cfg = declare_groups(self, {"task": Task, "link": qos.LinkConfig, "odometry": OdometryUncertainty},
                             layer_neutral=True)
        task: Task = cfg["task"]
        self.odometry = WheelOdometry(task.initial_config[:3])
        self.uncertainty: OdometryUncertainty = cfg["odometry"]
        self.diag = NodeDiagnostics(self)
        # Raw CDR on the tick's path (youbot_ros.raw_cdr): templates of the messages as the builders make them.
        self.pub = RawPublisher(self, topics.ODOM, tick_example(topics.ODOM))
        self.js_in = RawReader(self, topics.JOINT_STATES, tick_example(topics.JOINT_STATES), self.on_joint_states,
                               qos.joint_states_qos(cfg["link"]), self.diag)

    def on_joint_states(self, msg: Sample) -> None:
        stamp = msg.stamp_ns
        try:
            _, wheels, _ = parse_robot_joint_state(msg)
        except InputError as exc:
            self.diag.reject(stamp, f"joint state dropped: {exc}")
            return
        pose = self.odometry.update(wheels)
        speeds = robot_wheel_speeds(msg)
        twist = body_twist(speeds) if np.all(np.isfinite(speeds)) else np.zeros(3)
        u, odom = self.uncertainty, self.odometry
        self.pub.publish(stamp, **odometry_fields(pose, twist,
                                                  pose_variance=u.pose_variance(odom.travelled_m, odom.turned_rad),
                                                  twist_variance=u.twist_variance_of(twist)))
        self.diag.tick(stamp)


def main(args: list[str] | None = None) -> int:
    return run_node(OdometryNode, args)


if __name__ == "__main__":
    sys.exit(main())
