"""odometry_node alone (the rig: tests/node_rig.py): the pose from the wheels, its frames and covariance."""

from __future__ import annotations

import numpy as np
from nav_msgs.msg import Odometry

from tests.node_rig import (
    SIM,
    ZERO_POSE,
    _wheels_state,
    make_node,
)
from youbot_core.model import WHEEL_RADIUS_R
from youbot_core.odometry import OdometryUncertainty
from youbot_odom.odometry_node import OdometryNode
from youbot_ros import topics
from youbot_ros.convert import (
    parse_odometry,
    tick_to_ns,
    time_to_ns,
)


def test_odometry_straight_drive_gives_x_equal_r_delta_with_frames_and_covariance(probe, ros_context, executor) -> None:
    make_node(OdometryNode, "odometry_node", ros_context, executor, **ZERO_POSE)
    odom = probe.listen(Odometry, topics.ODOM)
    delta, speed = 2.0, 5.0  # rad turned by every wheel, rad/s reported
    probe.publish(topics.JOINT_STATES, _wheels_state(0, 0.7, 0.0))
    probe.publish(topics.JOINT_STATES, _wheels_state(1, 0.7 + delta, speed))
    probe.wait_for(topics.ODOM, 2)
    # All four wheels alike: F·Δ = (0, r·Δ, 0), a straight line (ω = 0 branch): x = r·Δ.
    np.testing.assert_allclose(parse_odometry(odom[1]), [0.0, WHEEL_RADIUS_R * delta, 0.0], rtol=0, atol=1e-12)
    # The body twist is V_b = F·u = (0, r·u, 0).
    tw = odom[1].twist.twist
    np.testing.assert_allclose([tw.angular.z, tw.linear.x, tw.linear.y], [0.0, WHEEL_RADIUS_R * speed, 0.0],
                               rtol=0, atol=1e-12)
    # The covariance: Var(x) = σ0² + k·d + (s·d)² of the path d travelled (the defaults of odometry.*),
    # the twist's σv² + (s·v)²; derived here from the parameters, not read back from the node.
    u = OdometryUncertainty()
    for tick, (msg, d, v) in enumerate(zip(odom, (0.0, WHEEL_RADIUS_R * delta), (0.0, WHEEL_RADIUS_R * speed))):
        assert time_to_ns(msg.header.stamp) == tick_to_ns(tick, 1)
        assert (msg.header.frame_id, msg.child_frame_id) == ("odom", "base_footprint")
        var_xy = u.initial_xy_variance + u.xy_variance_per_m * d + (u.slip * d) ** 2
        pose_cov = np.reshape(msg.pose.covariance, (6, 6))
        np.testing.assert_allclose(np.diag(pose_cov)[[0, 1, 5]], [var_xy, var_xy, u.initial_yaw_variance],
                                   rtol=1e-12, atol=0)
        assert np.count_nonzero(pose_cov - np.diag(np.diag(pose_cov))) == 0 and np.all(np.diag(pose_cov) > 0)
        twist_cov = np.diag(np.reshape(msg.twist.covariance, (6, 6)))
        np.testing.assert_allclose(twist_cov[[0, 1]], [u.twist_variance + (u.slip * v) ** 2, u.twist_variance],
                                   rtol=1e-12, atol=0)
    assert odom[1].pose.covariance[0] > odom[0].pose.covariance[0]  # grows with the distance


def test_odometry_first_message_sets_the_pose_to_task_initial_config(probe, ros_context, executor) -> None:
    make_node(OdometryNode, "odometry_node", ros_context, executor)
    odom = probe.listen(Odometry, topics.ODOM)
    # Wheels already far from zero: the first message only sets the wheel reference.
    probe.publish(topics.JOINT_STATES, _wheels_state(0, 12.3, 0.0))
    (first,) = probe.wait_for(topics.ODOM)
    np.testing.assert_allclose(parse_odometry(first), SIM.task.initial_config[:3], rtol=0, atol=1e-12)
    assert first.pose.pose.position.z == 0.0
