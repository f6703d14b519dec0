"""controller_node alone (the rig: tests/node_rig.py): its steps equal FeedbackControl, its refusals, its
reference a tick ahead, its /cmd_vel types."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import Twist
from rclpy.parameter import Parameter

from tests.node_rig import (
    DT,
    PLAN,
    SIM,
    TOL,
    ControllerRig,
    _missing_joint_state,
    _nan_joint_state,
    _unknown_joint_state,
    make_node,
    stamp,
    warnings,
)
from youbot_control.controller_node import ControllerNode
from youbot_core.control import feedback_control
from youbot_core.mecanum import body_twist, h0_matrix, wheel_speeds
from youbot_core.model import N_ARM, finger_opening
from youbot_core.se3 import row_to_se3
from youbot_core.simulate import simulate
from youbot_ros import topics
from youbot_ros.convert import (
    ARM_COMMAND_NAMES,
    odometry_msg,
    robot_joint_state,
    rows_to_trajectory,
    tick_to_ns,
    time_to_ns,
)


def test_controller_steps_equal_feedback_control_with_xerr_and_cmd_vel_f_u(probe, ros_context, executor) -> None:
    # ki > 0 so the second step also checks that the node carries ∫X_err like the batch loop.
    rig = ControllerRig(probe, ros_context, executor, **{"control.ki": 0.5})
    ctl = SIM.control
    configs = [SIM.task.initial_robot_config(), SIM.task.initial_robot_config() + 0.01 * np.arange(12)]
    integral = np.zeros(6)
    for tick, config in enumerate(configs):
        rig.feed(tick, config)
        for topic in (topics.ARM_COMMAND, topics.CMD_VEL, topics.EE_ERROR):
            probe.wait_for(topic, tick + 1)
        fb = feedback_control(config, row_to_se3(PLAN.rows[tick]), row_to_se3(PLAN.rows[tick + 1]), ctl.kp, 0.5, DT,
                              integral, joint_limits=ctl.joint_limits, pinv_tol=ctl.pinv_tol,
                              wheel_weight=ctl.wheel_weight, posture_gain=ctl.posture_gain,
                              max_speed=SIM.plant.max_speed, anti_windup=ctl.anti_windup,
                              integral_window=ctl.integral_window, integral_limit=ctl.integral_limit)
        integral = fb.integral
        arm, stamped, err = rig.arm[tick], rig.twist[tick], rig.err[tick]
        for msg in (arm, stamped, err):
            assert time_to_ns(msg.header.stamp) == tick_to_ns(tick, 1)
        twist = stamped.twist
        assert stamped.header.frame_id == "base_footprint"
        assert list(arm.name) == list(ARM_COMMAND_NAMES)
        np.testing.assert_allclose(arm.velocity[:N_ARM], fb.controls[:N_ARM], rtol=0, atol=TOL)
        np.testing.assert_allclose([twist.angular.z, twist.linear.x, twist.linear.y],
                                   body_twist(fb.controls[N_ARM:]), rtol=0, atol=TOL)
        assert [twist.linear.z, twist.angular.x, twist.angular.y] == [0.0, 0.0, 0.0]
        assert err.header.frame_id == "end_effector"
        np.testing.assert_allclose([err.twist.angular.x, err.twist.angular.y, err.twist.angular.z,
                                    err.twist.linear.x, err.twist.linear.y, err.twist.linear.z],
                                   fb.xerr, rtol=0, atol=TOL)
        # The gripper rides in the arm command: the fingers' targets (m) of the next row's gripper state.
        assert list(arm.position[N_ARM:]) == [finger_opening(PLAN.rows[tick + 1, 12])] * 2
    assert np.linalg.norm(integral) > 0.0


@pytest.mark.parametrize(("make_bad", "why"), [
    (_nan_joint_state, "NaN or inf"),
    (_unknown_joint_state, "unknown joints ['arm_joint_6']"),
    (_missing_joint_state, "missing joints ['wheel_rl']"),
], ids=["nan", "unknown_name", "missing_joint"])
def test_controller_drops_a_bad_joint_state_commands_zero_and_warns(probe, ros_context, executor,
                                                                    make_bad, why) -> None:
    rig = ControllerRig(probe, ros_context, executor)
    rig.feed(0, SIM.task.initial_robot_config(), joint_state=make_bad(stamp(0)))
    rig.assert_one_zero_command(0)
    (status,) = warnings(probe.reported())
    assert status.name == "controller_node: rejected"
    assert status.message.startswith("joint state dropped:") and why in status.message
    assert {kv.key: kv.value for kv in status.values} == {"kind": "rejected", "count": "1"}


def test_controller_refuses_a_reference_with_a_non_orthonormal_rotation(probe, ros_context, executor) -> None:
    rig = ControllerRig(probe, ros_context, executor)
    rows = PLAN.rows[0:2].copy()
    rows[1, 0:3] *= 1.5  # first row of R no longer a unit vector
    rig.feed(0, SIM.task.initial_robot_config(), rows=rows)
    rig.assert_one_zero_command(0)
    (status,) = warnings(probe.reported())
    assert status.message.startswith("reference refused: reference point 1 is not in SE(3)")
    assert "not orthonormal" in status.message


def test_controller_runtime_gain_change_rejects_negative_kp_with_a_reason_and_accepts_3(ros_context, executor) -> None:
    node = make_node(ControllerNode, "controller_node", ros_context, executor)
    (bad,) = node.set_parameters([Parameter("control.kp", value=-1)])
    assert not bad.successful
    assert "control.kp" in bad.reason and ">= 0" in bad.reason
    assert node.get_parameter("control.kp").value == SIM.control.kp and node.control.kp == SIM.control.kp
    (good,) = node.set_parameters([Parameter("control.kp", value=3)])
    assert good.successful, good.reason
    assert node.get_parameter("control.kp").value == 3 and node.control.kp == 3.0
    (fixed,) = node.set_parameters([Parameter("control.k", value=2)])
    assert not fixed.successful and "read-only" in fixed.reason


def test_the_controller_keeps_a_reference_sent_ahead_and_steps_on_it_when_its_state_comes(probe, ros_context,
                                                                                         executor) -> None:
    """References of t_0..t_3 first, then the states and odometry of t_0..t_3: one step per tick, each
    on its own tick's reference (X_err equals the law's on that reference)."""
    rig = ControllerRig(probe, ros_context, executor)
    q = SIM.task.initial_robot_config()
    for tick in range(4):
        probe.publish(topics.REFERENCE, rows_to_trajectory(stamp(tick), PLAN.rows[tick:tick + 2], DT))
    probe.quiet()
    assert not rig.err  # no state yet: no step
    for tick in range(4):
        probe.publish(topics.JOINT_STATES, robot_joint_state(stamp(tick), q, np.zeros(9), 0.0))
        probe.publish(topics.ODOM, odometry_msg(stamp(tick), q[:3], np.zeros(3)))
    probe.wait_for(topics.EE_ERROR, 4)
    probe.quiet()
    assert [time_to_ns(m.header.stamp) for m in rig.err] == [tick_to_ns(t, 1) for t in range(4)]
    ctl, integral = SIM.control, np.zeros(6)
    for tick, err in enumerate(rig.err):
        fb = feedback_control(q, row_to_se3(PLAN.rows[tick]), row_to_se3(PLAN.rows[tick + 1]), ctl.kp, ctl.ki, DT,
                              integral, joint_limits=ctl.joint_limits, pinv_tol=ctl.pinv_tol,
                              wheel_weight=ctl.wheel_weight, posture_gain=ctl.posture_gain,
                              max_speed=SIM.plant.max_speed, anti_windup=ctl.anti_windup,
                              integral_window=ctl.integral_window, integral_limit=ctl.integral_limit)
        integral = fb.integral
        got = [err.twist.angular.x, err.twist.angular.y, err.twist.angular.z,
               err.twist.linear.x, err.twist.linear.y, err.twist.linear.z]
        np.testing.assert_allclose(got, fb.xerr, rtol=0, atol=TOL)
    assert len(rig.node.refs) <= 1  # used references are let go


def test_a_reference_refused_a_tick_ahead_holds_at_its_own_tick_not_before(probe, ros_context, executor) -> None:
    """The reference of t_1 is bad and comes before the state of t_0: t_0 is still controlled, and the
    zero command goes out stamped t_1, when t_1's state is there (a lockstep plant at t_0 would drop a
    command stamped t_1 and then wait for one forever)."""
    rig = ControllerRig(probe, ros_context, executor)
    q = SIM.task.initial_robot_config()
    bad = PLAN.rows[1:3].copy()
    bad[1, 0:3] *= 1.5  # not a rotation
    probe.publish(topics.REFERENCE, rows_to_trajectory(stamp(0), PLAN.rows[0:2], DT))
    probe.publish(topics.REFERENCE, rows_to_trajectory(stamp(1), bad, DT))
    assert warnings(probe.reported())[0].message.startswith("reference refused")
    probe.quiet()
    assert not rig.arm  # no hold sent ahead of its tick
    for tick in range(2):
        probe.publish(topics.JOINT_STATES, robot_joint_state(stamp(tick), q, np.zeros(9), 0.0))
        probe.publish(topics.ODOM, odometry_msg(stamp(tick), q[:3], np.zeros(3)))
    probe.wait_for(topics.ARM_COMMAND, 2)
    probe.quiet()
    assert [time_to_ns(m.header.stamp) for m in rig.arm] == [tick_to_ns(0, 1), tick_to_ns(1, 1)]
    assert any(rig.arm[0].velocity[:N_ARM]) and not any(rig.arm[1].velocity[:N_ARM])  # t_0 controlled, t_1 held
    assert [time_to_ns(m.header.stamp) for m in rig.err] == [tick_to_ns(0, 1)]


def test_with_plain_twist_cmd_vel_the_controller_publishes_a_twist(probe, ros_context, executor) -> None:
    """``link.cmd_vel_stamped: false``, for old consumers: the controller's /cmd_vel is a plain Twist, the same F·u."""
    rig = ControllerRig(probe, ros_context, executor, **{"link.cmd_vel_stamped": False})
    rig.feed(0, SIM.task.initial_robot_config())
    (twist,) = probe.wait_for(topics.CMD_VEL)
    assert type(twist) is Twist
    (arm,) = probe.wait_for(topics.ARM_COMMAND)
    assert any(arm.velocity[:N_ARM]) and (twist.linear.x, twist.linear.y, twist.angular.z) != (0.0, 0.0, 0.0)


def test_pinv_je_wheel_speeds_lie_in_the_range_of_h0_so_the_twist_round_trip_is_lossless() -> None:
    # J_e's wheel block is Ad·F6, so null(F) (wheels fighting: u ∝ (1, 1, -1, -1), front pair
    # against rear pair) lies in null(J_e). pinv(J_e) returns the minimum-norm solution,
    # orthogonal to null(J_e), hence u ⊥ null(F): u ∈ range(Fᵀ) = range(H(0)), and H(0)·F·u = u.
    run = simulate(SIM)
    ctl = SIM.control
    checked = 0
    for i in range(0, len(run.configs) - 1, 50):
        fb = feedback_control(run.configs[i], row_to_se3(run.plan.rows[i]), row_to_se3(run.plan.rows[i + 1]),
                              ctl.kp, ctl.ki, DT, joint_limits=ctl.joint_limits, pinv_tol=ctl.pinv_tol)
        u = fb.controls[N_ARM:]
        np.testing.assert_allclose(wheel_speeds(body_twist(u)), u, rtol=1e-12, atol=1e-12)
        checked += 1
    assert checked >= 40
    # The check can fail: wheel speeds with a component along null(F) do not survive the trip.
    fighting = np.array([1.0, 0.0, 0.0, 0.0])
    assert not np.allclose(wheel_speeds(body_twist(fighting)), fighting)
    assert np.allclose(body_twist(np.array([1.0, 1.0, -1.0, -1.0])), 0.0)
    assert np.linalg.matrix_rank(h0_matrix()) == 3
