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
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState

from youbot_core.errors import InputError
from youbot_core.mecanum import body_twist
from youbot_core.odometry import OdometryUncertainty, WheelOdometry
from youbot_core.task import Task
from youbot_ros import qos, topics
from youbot_ros.convert import odometry_msg, parse_robot_joint_state, robot_wheel_speeds
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups


class OdometryNode(Node):
    """Integrates wheel increments into the chassis pose (φ, x, y) in the odom frame."""

    def __init__(self, **node_kwargs) -> None:
        super().__init__("odometry_node", **node_kwargs)
        # No layer changes the odometry: it runs as it is in every graph, a workcell's too.
        cfg = declare_groups(self, {"task": Task, "link": qos.LinkConfig, "odometry": OdometryUncertainty},
                             layer_neutral=True)
        task: Task = cfg["task"]
        self.odometry = WheelOdometry(task.initial_config[:3])
        self.pub = self.create_publisher(Odometry, topics.ODOM, qos.STREAM)
        self.uncertainty: OdometryUncertainty = cfg["odometry"]
        self.msg = odometry_msg(Time(), self.odometry.pose, np.zeros(3))  # filled again for every state
        self.diag = NodeDiagnostics(self)
        self.create_subscription(JointState, topics.JOINT_STATES, self.on_joint_states, qos.joint_states_qos(cfg["link"]))

    def on_joint_states(self, msg: JointState) -> None:
        try:
            _, wheels, _ = parse_robot_joint_state(msg)
        except InputError as exc:
            self.diag.reject(msg.header.stamp, f"joint state dropped: {exc}")
            return
        pose = self.odometry.update(wheels)
        speeds = robot_wheel_speeds(msg)
        twist = body_twist(speeds) if np.all(np.isfinite(speeds)) else np.zeros(3)
        u, odom = self.uncertainty, self.odometry
        self.pub.publish(odometry_msg(msg.header.stamp, pose, twist, out=self.msg,
                                      pose_variance=u.pose_variance(odom.travelled_m, odom.turned_rad),
                                      twist_variance=u.twist_variance_of(twist)))
        self.diag.tick(msg.header.stamp)


def main(args: list[str] | None = None) -> int:
    return run_node(OdometryNode, args)


if __name__ == "__main__":
    sys.exit(main())
