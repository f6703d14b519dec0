"""Each graph node alone on an in-process executor: a probe node feeds it messages built
with youbot_ros.convert and the test checks what it publishes against youbot_core.

Real rclpy nodes on the test's own Context (tests/conftest.py); no mocks of ROS. Every
node gets its parameters from the shipped default.yaml, exactly as ``--params-file``
would give them, plus the named per-test overrides.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pytest

import rclpy  # noqa: E402

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

from youbot_control.controller_node import ControllerNode  # noqa: E402
from youbot_core.sim_config import SimConfig, shipped_config  # noqa: E402
from youbot_core.control import feedback_control  # noqa: E402
from youbot_core.mecanum import body_twist, h0_matrix, wheel_speeds  # noqa: E402
from youbot_core.model import FINGER_TRAVEL, N_ARM, WHEEL_RADIUS_R, finger_opening  # noqa: E402
from youbot_core.next_state import next_state  # noqa: E402
from youbot_core.odometry import OdometryUncertainty  # noqa: E402
from youbot_core.se3 import row_to_se3  # noqa: E402
from youbot_core.simulate import simulate  # noqa: E402
from youbot_core.trajectory import plan_trajectory  # noqa: E402
from youbot_odom.odometry_node import OdometryNode  # noqa: E402
from youbot_ros import qos, topics  # noqa: E402
from youbot_ros.convert import (  # noqa: E402
    ARM_COMMAND_NAMES,
    ROBOT_JOINT_NAMES,
    arm_command,
    cmd_vel_msg,
    ns_to_time,
    odometry_msg,
    parse_odometry,
    robot_joint_state,
    rows_to_trajectory,
    tick_to_ns,
    time_to_ns,
    trajectory_to_rows,
)
from youbot_ros.overrides import overrides_for  # noqa: E402
from youbot_sim.plant_node import PlantNode  # noqa: E402
from youbot_traj.trajectory_node import TrajectoryNode  # noqa: E402

CONFIG = shipped_config("default")
SIM = SimConfig.from_file(CONFIG)
TOL = 1e-9
#: Spin this long to show that something does NOT happen (never a timing assertion).
QUIET_S = 0.3


def default_plan(sim: SimConfig = SIM):
    return plan_trajectory(*sim.task.poses(), k=sim.control.k, options=sim.trajectory)


PLAN = default_plan()
DT = PLAN.dt


def stamp(tick: int, k: int = 1):
    return ns_to_time(tick_to_ns(tick, k))


class Probe:
    """The test's own node: publishes inputs and records every message on the topics it listens to."""

    def __init__(self, ros_context, executor, spin_until) -> None:
        self.node = rclpy.create_node("graph_test_probe", context=ros_context)
        executor.add_node(self.node)
        self.spin_until = spin_until
        self.got: dict[str, list] = defaultdict(list)
        self.pubs: dict[str, object] = {}

    def listen(self, msg_type: type, topic: str, profile=qos.STREAM) -> list:
        self.node.create_subscription(msg_type, topic, self.got[topic].append, profile)
        return self.got[topic]

    def publish(self, topic: str, msg: object, profile=qos.STREAM) -> None:
        if topic not in self.pubs:
            self.pubs[topic] = self.node.create_publisher(type(msg), topic, profile)
        self.pubs[topic].publish(msg)

    def wait_for(self, topic: str, n: int = 1) -> list:
        assert self.spin_until(lambda: len(self.got[topic]) >= n), f"{topic}: {len(self.got[topic])} < {n} messages"
        return self.got[topic]

    def reported(self) -> list:
        """/diagnostics until a status other than the node's health (OK from its first tick) has come."""
        got = self.got[topics.DIAGNOSTICS]
        assert self.spin_until(lambda: any(not st.name.endswith(": health") for d in got for st in d.status)), \
            f"{topics.DIAGNOSTICS}: only the health in {len(got)} messages"
        return got

    def quiet(self) -> None:
        self.spin_until(lambda: False, timeout_s=QUIET_S)


def make_node(cls: type, name: str, ros_context, executor, **extra):
    node = cls(context=ros_context, parameter_overrides=overrides_for(CONFIG, name, extra or None))
    executor.add_node(node)
    return node


@pytest.fixture
def probe(ros_context, executor, spin_until) -> Probe:
    return Probe(ros_context, executor, spin_until)


def warnings(diags: list[DiagnosticArray]) -> list[DiagnosticStatus]:
    return [s for d in diags for s in d.status if s.level == DiagnosticStatus.WARN]


# --- controller --------------------------------------------------------------------------

class ControllerRig:
    """The controller plus a probe that publishes its three inputs and records its four outputs."""

    def __init__(self, probe: Probe, ros_context, executor, **extra) -> None:
        self.node = make_node(ControllerNode, "controller_node", ros_context, executor, **extra)
        self.probe = probe
        self.arm = probe.listen(JointState, topics.ARM_COMMAND)
        self.twist = probe.listen(TwistStamped if extra.get("link.cmd_vel_stamped", True) else Twist, topics.CMD_VEL)
        self.err = probe.listen(TwistStamped, topics.EE_ERROR)
        self.diag = probe.listen(DiagnosticArray, topics.DIAGNOSTICS)

    def feed(self, tick: int, config: np.ndarray, *, joint_state: JointState | None = None,
             rows: np.ndarray | None = None) -> None:
        t = stamp(tick)
        self.probe.publish(topics.JOINT_STATES, joint_state or robot_joint_state(t, config, np.zeros(9), 0.0))
        self.probe.publish(topics.ODOM, odometry_msg(t, config[:3], np.zeros(3)))
        ref = PLAN.rows[tick : tick + 2] if rows is None else rows
        self.probe.publish(topics.REFERENCE, rows_to_trajectory(t, ref, DT))

    def assert_one_zero_command(self, tick: int) -> None:
        self.probe.wait_for(topics.ARM_COMMAND)
        self.probe.wait_for(topics.CMD_VEL)
        self.probe.quiet()  # nothing but the hold may follow
        assert len(self.arm) == len(self.twist) == 1
        assert time_to_ns(self.arm[0].header.stamp) == tick_to_ns(tick, 1)
        assert list(self.arm[0].velocity[:N_ARM]) == [0.0] * N_ARM
        t = self.twist[0].twist
        assert [t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z] == [0.0] * 6
        assert self.err == []  # no control step ran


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


def _nan_joint_state(t):
    config = SIM.task.initial_robot_config().copy()
    config[4] = math.nan
    return robot_joint_state(t, config, np.zeros(9), 0.0)


def _unknown_joint_state(t):
    msg = robot_joint_state(t, SIM.task.initial_robot_config(), np.zeros(9), 0.0)
    msg.name = [*msg.name, "arm_joint_6"]
    msg.position = [*msg.position, 0.0]
    msg.velocity = [*msg.velocity, 0.0]
    return msg


def _missing_joint_state(t):
    msg = robot_joint_state(t, SIM.task.initial_robot_config(), np.zeros(9), 0.0)
    keep = [i for i, n in enumerate(msg.name) if n != "wheel_rl"]
    msg.name = [msg.name[i] for i in keep]
    msg.position = [msg.position[i] for i in keep]
    msg.velocity = [msg.velocity[i] for i in keep]
    return msg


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


# --- odometry ----------------------------------------------------------------------------

ZERO_POSE = {"task.initial_config": [0.0, 0.0, 0.0, 0.0, -0.2, -0.6, -1.4, 0.0]}


def _wheels_state(tick: int, wheel_angles: float, wheel_speed: float) -> JointState:
    config = np.concatenate([np.zeros(8), np.full(4, wheel_angles)])
    speeds = np.concatenate([np.zeros(N_ARM), np.full(4, wheel_speed)])
    return robot_joint_state(stamp(tick), config, speeds, 0.0)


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


# --- trajectory ----------------------------------------------------------------------------

@pytest.mark.parametrize("k", [1, 2])
def test_trajectory_plan_is_latched_for_a_late_subscriber_and_equals_plan_trajectory(probe, ros_context, executor,
                                                                                    k) -> None:
    make_node(TrajectoryNode, "trajectory_node", ros_context, executor, **{"control.k": k})
    # The node published the plan in its constructor; this subscription comes later.
    plans = probe.listen(JointTrajectory, topics.PLAN, qos.LATCHED)
    (plan_msg,) = probe.wait_for(topics.PLAN)
    expected = default_plan(SIM.override("control", k=k))
    n = round(expected.duration_s * k / 0.01) + 1
    assert len(plan_msg.points) == n == len(expected.rows)
    np.testing.assert_array_equal(trajectory_to_rows(plan_msg), expected.rows)
    last = plan_msg.points[-1].time_from_start
    assert time_to_ns(last) == round((n - 1) * expected.dt * 1e9)  # a Duration's fields, as a Time's
    assert len(plans) == 1


def test_trajectory_publishes_rows_k_and_k_plus_1_stamped_t_k_and_on_clock_k_the_next_ticks_ahead(
        probe, ros_context, executor) -> None:
    """Clock t_k brings the reference of t_{k+1} (the first clock: t_0 and t_1), each tick's once;
    a repeated clock brings nothing, and nothing goes past the last tick that has a next row."""
    make_node(TrajectoryNode, "trajectory_node", ros_context, executor)
    refs = probe.listen(JointTrajectory, topics.REFERENCE)
    last = len(PLAN.rows) - 2  # the last tick that has a next row
    for tick in (0, 7, 7, 8, last, last + 1):
        probe.publish(topics.CLOCK, Clock(clock=stamp(tick)))
    want = (0, 1, 7, 8, 9, last)
    probe.wait_for(topics.REFERENCE, len(want))
    probe.quiet()
    assert [time_to_ns(r.header.stamp) for r in refs] == [tick_to_ns(t, 1) for t in want]
    for tick, ref in zip(want, refs):
        np.testing.assert_array_equal(trajectory_to_rows(ref), PLAN.rows[tick : tick + 2])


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


# --- plant ----------------------------------------------------------------------------------

class PlantRig:
    """The plant, given the default plan, plus a probe that plays the controller."""

    def __init__(self, probe: Probe, ros_context, executor, **overrides) -> None:
        self.node = make_node(PlantNode, "plant_node", ros_context, executor, **overrides)
        self.probe = probe
        self.js = probe.listen(JointState, topics.JOINT_STATES)
        self.clock = probe.listen(Clock, topics.CLOCK)
        self.truth = probe.listen(Odometry, topics.GROUND_TRUTH)
        self.cube = probe.listen(PoseStamped, topics.CUBE_POSE)
        self.diag = probe.listen(DiagnosticArray, topics.DIAGNOSTICS)
        probe.publish(topics.PLAN, rows_to_trajectory(stamp(0), PLAN.rows, DT), qos.LATCHED)
        probe.wait_for(topics.JOINT_STATES)  # tick 0: the plant started

    def command(self, tick: int, arm: np.ndarray, twist: np.ndarray, gripper: float = 0.0) -> None:
        """The controller's command of ``tick``: the arm speeds and fingers, the planar twist (ω, vx, vy)."""
        t = stamp(tick)
        self.probe.publish(topics.CMD_VEL, cmd_vel_msg(t, twist))
        self.probe.publish(topics.ARM_COMMAND, arm_command(t, arm, gripper))


def positions(js: JointState) -> np.ndarray:
    return np.array([js.position[list(js.name).index(n)] for n in ROBOT_JOINT_NAMES])


def velocities(js: JointState) -> np.ndarray:
    return np.array([js.velocity[list(js.name).index(n)] for n in ROBOT_JOINT_NAMES])


def first_controls() -> np.ndarray:
    ctl = SIM.control
    return feedback_control(SIM.task.initial_robot_config(), row_to_se3(PLAN.rows[0]), row_to_se3(PLAN.rows[1]),
                            ctl.kp, ctl.ki, DT, joint_limits=ctl.joint_limits, pinv_tol=ctl.pinv_tol).controls


def test_plant_does_not_advance_without_the_command_stamped_t_k(probe, ros_context, executor) -> None:
    rig = PlantRig(probe, ros_context, executor)
    probe.quiet()
    assert len(rig.js) == len(rig.clock) == 1 and rig.node.tick == 0
    assert time_to_ns(rig.clock[0].clock) == 0
    # A command for another tick is not the one the plant waits for.
    controls = first_controls()
    rig.command(3, controls[:N_ARM], body_twist(controls[N_ARM:]))
    probe.quiet()
    assert len(rig.js) == 1 and rig.node.tick == 0


def test_a_stalled_lockstep_tick_is_logged_once_naming_the_commands_it_lacks(probe, ros_context, executor,
                                                                           spin_until, capfd, monkeypatch) -> None:
    import youbot_sim.plant_node as plant_node

    monkeypatch.setattr(plant_node, "LOCKSTEP_WAIT_REPORT_S", 1.0)  # instead of 5 s, to keep the test short
    rig = PlantRig(probe, ros_context, executor)
    probe.publish(topics.CMD_VEL, cmd_vel_msg(stamp(0), np.zeros(3)))  # only the twist of tick 0 arrives
    spin_until(lambda: False, timeout_s=3.5)
    log = capfd.readouterr().err
    lines = [line for line in log.splitlines() if "lockstep: tick 0" in line]
    assert len(lines) == 1, log  # once per stalled tick, not every second
    assert lines[0].endswith(f"for {topics.ARM_COMMAND} of t_k"), lines[0]
    assert rig.node.tick == 0 and len(rig.js) == 1


def test_plant_step_on_the_command_stamped_t_k_equals_next_state(probe, ros_context, executor) -> None:
    rig = PlantRig(probe, ros_context, executor)
    controls = first_controls()
    rig.command(0, controls[:N_ARM], body_twist(controls[N_ARM:]), gripper=PLAN.rows[1, 12])
    probe.wait_for(topics.JOINT_STATES, 2)
    probe.wait_for(topics.GROUND_TRUTH, 2)
    # The reference NextState (the plant runs the compiled kernel, held to it in tests/core).
    config1 = next_state(SIM.task.initial_robot_config(), controls, DT, SIM.plant.max_speed)
    js1 = rig.js[1]
    assert time_to_ns(js1.header.stamp) == tick_to_ns(1, 1)
    assert time_to_ns(rig.clock[1].clock) == tick_to_ns(1, 1)
    np.testing.assert_allclose(positions(js1)[:-2], config1[3:], rtol=0, atol=1e-12)
    assert list(positions(js1)[-2:]) == [finger_opening(PLAN.rows[1, 12])] * 2  # the fingers, m
    np.testing.assert_allclose(parse_odometry(rig.truth[1]), config1[:3], rtol=0, atol=1e-12)
    # REP-105: the truth has its own frames (odom -> base_footprint is the odometry's), and no uncertainty.
    assert (rig.truth[1].header.frame_id, rig.truth[1].child_frame_id) == ("world", "base_footprint_truth")
    assert not any(rig.truth[1].pose.covariance)
    # The Twist round trip: the wheel speeds the plant applied (H(0)·F·u) are u itself.
    clipped = np.clip(controls, -SIM.plant.max_speed, SIM.plant.max_speed)
    np.testing.assert_allclose(velocities(js1)[:-2], clipped, rtol=0, atol=1e-12)


def test_the_plant_pairs_the_arm_command_and_the_twist_by_stamp_never_by_arrival_order(probe, ros_context,
                                                                                      executor) -> None:
    """Tick 0's arm command, then a twist stamped t_5 (another step's), then tick 0's own twist: the plant
    steps on the pair stamped t_0. Paired in arrival order (before), it drove with t_5's twist."""
    rig = PlantRig(probe, ros_context, executor)
    controls = first_controls()
    probe.publish(topics.ARM_COMMAND, arm_command(stamp(0), controls[:N_ARM], 0.0))
    probe.publish(topics.CMD_VEL, cmd_vel_msg(stamp(5), np.array([1.0, 0.5, -0.5])))  # not tick 0's
    probe.quiet()
    assert rig.node.tick == 0  # half a command of t_0: no step
    probe.publish(topics.CMD_VEL, cmd_vel_msg(stamp(0), body_twist(controls[N_ARM:])))
    probe.wait_for(topics.GROUND_TRUTH, 2)
    config1 = next_state(SIM.task.initial_robot_config(), controls, DT, SIM.plant.max_speed)
    np.testing.assert_allclose(parse_odometry(rig.truth[1]), config1[:3], rtol=0, atol=1e-12)


def test_an_arm_command_without_fingers_moves_the_arm_and_leaves_the_gripper_as_it_is(probe, ros_context,
                                                                                     executor) -> None:
    rig = PlantRig(probe, ros_context, executor)
    arm = np.array([0.1, 0.0, 0.0, 0.0, 0.0])
    probe.publish(topics.CMD_VEL, cmd_vel_msg(stamp(0), np.zeros(3)))
    probe.publish(topics.ARM_COMMAND, JointState(header=arm_command(stamp(0), arm, 0.0).header,
                                                 name=list(ARM_COMMAND_NAMES[:N_ARM]), velocity=list(arm)))
    probe.wait_for(topics.JOINT_STATES, 2)
    assert list(positions(rig.js[1])[-2:]) == [FINGER_TRAVEL, FINGER_TRAVEL]  # open, as it was
    assert positions(rig.js[1])[0] == pytest.approx(positions(rig.js[0])[0] + 0.1 * DT, abs=1e-15)
    assert not rig.node.diag.counts


def test_with_plain_twist_cmd_vel_the_controller_publishes_a_twist(probe, ros_context, executor) -> None:
    """``link.cmd_vel_stamped: false``, for old consumers: the controller's /cmd_vel is a plain Twist, the same F·u."""
    rig = ControllerRig(probe, ros_context, executor, **{"link.cmd_vel_stamped": False})
    rig.feed(0, SIM.task.initial_robot_config())
    (twist,) = probe.wait_for(topics.CMD_VEL)
    assert type(twist) is Twist
    (arm,) = probe.wait_for(topics.ARM_COMMAND)
    assert any(arm.velocity[:N_ARM]) and (twist.linear.x, twist.linear.y, twist.angular.z) != (0.0, 0.0, 0.0)


def test_with_plain_twist_cmd_vel_the_plant_takes_a_twist_with_the_next_arm_command(probe, ros_context,
                                                                                   executor) -> None:
    rig = PlantRig(probe, ros_context, executor, **{"link.cmd_vel_stamped": False})
    controls = first_controls()
    probe.publish(topics.CMD_VEL, cmd_vel_msg(stamp(0), body_twist(controls[N_ARM:]), stamped=False))
    probe.publish(topics.ARM_COMMAND, arm_command(stamp(0), controls[:N_ARM], 0.0))
    probe.wait_for(topics.JOINT_STATES, 2)
    probe.wait_for(topics.GROUND_TRUTH, 2)
    config1 = next_state(SIM.task.initial_robot_config(), controls, DT, SIM.plant.max_speed)
    np.testing.assert_allclose(positions(rig.js[1])[:-2], config1[3:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(parse_odometry(rig.truth[1]), config1[:3], rtol=0, atol=1e-12)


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


def _arm_nan():
    arm = first_controls()[:N_ARM].copy()
    arm[2] = math.nan
    return arm, np.zeros(3)


def _twist_nan():
    return np.zeros(N_ARM), np.array([0.0, math.nan, 0.0])


@pytest.mark.parametrize(("make_cmd", "why"), [(_arm_nan, "NaN or inf"), (_twist_nan, "NaN or inf")],
                         ids=["arm_nan", "twist_nan"])
def test_plant_ignores_nan_commands_holds_and_counts_a_diagnostic(probe, ros_context, executor, make_cmd, why) -> None:
    rig = PlantRig(probe, ros_context, executor)
    arm, twist = make_cmd()
    rig.command(0, arm, twist)
    probe.wait_for(topics.JOINT_STATES, 2)
    (status,) = warnings(probe.reported())
    assert status.message.startswith("command ignored, holding:") and why in status.message
    assert {kv.key: kv.value for kv in status.values} == {"kind": "bad_command", "count": "1"}
    assert rig.node.diag.counts == {"bad_command": 1}
    # The tick still passes (lockstep goes on), but the robot holds still.
    np.testing.assert_array_equal(positions(rig.js[1]), positions(rig.js[0]))
    assert np.all(velocities(rig.js[1]) == 0.0)


@pytest.mark.parametrize(("arm", "twist"), [
    (np.array([0.0, 100.0, 0.0, -60.0, 0.0]), np.zeros(3)),  # 25x and 15x the 4 rad/s arm limit
    (np.zeros(N_ARM), np.array([0.4, 50.0, -3.0])),  # 50 m/s sideways: wheels far beyond 10x 20 rad/s
], ids=["arm", "twist"])
def test_plant_clips_a_finite_command_beyond_the_limits_as_next_state_does_and_refuses_nothing(
        probe, ros_context, executor, arm, twist) -> None:
    """However far beyond its limits (an aggressive law on a large error asks for that), a finite speed
    is clipped, exactly as youbot-sim's NextState clips it: the graph must equal the batch."""
    rig = PlantRig(probe, ros_context, executor)
    rig.command(0, arm, twist)
    probe.wait_for(topics.JOINT_STATES, 2)
    controls = np.concatenate([arm, wheel_speeds(twist)])
    limit = SIM.plant.max_speed
    assert np.max(np.abs(controls) / limit) > 10  # what the plant refused before
    config1 = next_state(SIM.task.initial_robot_config(), controls, DT, limit)
    np.testing.assert_allclose(positions(rig.js[1])[:-2], config1[3:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(velocities(rig.js[1])[:-2], np.clip(controls, -limit, limit), rtol=0, atol=1e-12)
    assert "bad_command" not in rig.node.diag.counts and not rig.node.session.holding
    saturation = [s for d in probe.reported() for s in d.status if s.name.endswith("speed_saturation")]
    assert saturation and {kv.key: kv.value for kv in saturation[-1].values}["saturated"] == "True"


@pytest.mark.parametrize(("arm", "twist"), [
    (np.array([0.0, 100.0, 0.0, 0.0, 0.0]), np.zeros(3)),  # 25x the 4 rad/s arm limit
    (np.zeros(N_ARM), np.array([0.0, 50.0, 0.0])),  # 50 m/s: wheels beyond 10x 20 rad/s
], ids=["arm", "twist"])
def test_an_opt_in_absurd_factor_ignores_a_command_beyond_it_holds_and_counts(probe, ros_context, executor,
                                                                              arm, twist) -> None:
    """``plant_node.absurd_factor: 10`` (off by default): a command beyond 10x the limits is taken for a
    broken controller, ignored like a NaN one, and counted towards the safe stop."""
    rig = PlantRig(probe, ros_context, executor, **{"plant_node.absurd_factor": 10.0})
    rig.command(0, arm, twist)
    probe.wait_for(topics.JOINT_STATES, 2)
    (status,) = warnings(probe.reported())
    assert status.message.startswith("command ignored, holding: command beyond plant_node.absurd_factor = 10x")
    assert rig.node.diag.counts == {"bad_command": 1}
    np.testing.assert_array_equal(positions(rig.js[1]), positions(rig.js[0]))


def test_an_absurd_factor_at_or_below_1_is_refused_naming_the_parameter(ros_context) -> None:
    from youbot_core.errors import ConfigError

    with pytest.raises(ConfigError, match=r"'plant_node.absurd_factor' = 0.5 must be 0 \(off\) or > 1"):
        PlantNode(context=ros_context, parameter_overrides=overrides_for(CONFIG, "plant_node",
                                                                         {"plant_node.absurd_factor": 0.5}))


def test_the_plant_refuses_to_start_beside_another_graphs_joint_states(probe, ros_context, executor, spin_until,
                                                                      capfd) -> None:
    """A second publisher of /joint_states on the domain (another plant): the plant does not tick, logs
    why, and ends with exit code 2 instead of running a graph whose inputs would mix with another's."""
    from youbot_core.cli_args import ExitCode

    probe.publish(topics.JOINT_STATES, JointState())  # the other graph's plant (its publisher is what counts)
    node = make_node(PlantNode, "plant_node", ros_context, executor)
    js = probe.listen(JointState, topics.JOINT_STATES)
    probe.publish(topics.PLAN, rows_to_trajectory(stamp(0), PLAN.rows, DT), qos.LATCHED)
    assert spin_until(lambda: node.finished, timeout_s=30)
    assert node.tick == -1 and node.exit_code == ExitCode.BAD_INPUT
    assert not [m for m in js if m.name]  # the plant published no state (the probe's own empty one aside)
    log = capfd.readouterr().err
    assert "refusing to start: another publisher of /joint_states is on ROS_DOMAIN_ID" in log, log


def test_a_graph_that_joins_while_the_plant_runs_gets_an_error_diagnostic_once(probe, ros_context, executor,
                                                                              spin_until) -> None:
    rig = PlantRig(probe, ros_context, executor)  # started: tick 0 published
    probe.publish(topics.CLOCK, Clock())  # another graph's clock appears on the domain
    assert spin_until(lambda: any(s.values and dict((kv.key, kv.value) for kv in s.values).get("kind") == "another_graph"
                                  for d in rig.diag for s in d.status), timeout_s=10)
    spin_until(lambda: False, timeout_s=1.5)
    errors = [s for d in rig.diag for s in d.status if any(kv.value == "another_graph" for kv in s.values)]
    assert len(errors) == 1 and errors[0].level == DiagnosticStatus.ERROR
    assert "another publisher of /clock is on ROS_DOMAIN_ID" in errors[0].message


@pytest.mark.parametrize("node_class", [TrajectoryNode, ControllerNode, PlantNode], ids=lambda c: c.__name__)
def test_a_robot_node_given_a_workcell_config_refuses_naming_the_layer_it_does_not_run(ros_context, node_class) -> None:
    """The robot's nodes import nothing of the workcell: given ``cell.enabled: true`` they would run as if the
    cell were off, so they refuse, and the launcher starts the cell's own nodes instead."""
    from youbot_core.errors import ConfigError

    cell = shipped_config("cell")
    name = {TrajectoryNode: "trajectory_node", ControllerNode: "controller_node", PlantNode: "plant_node"}[node_class]
    with pytest.raises(ConfigError, match=rf"^parameter 'cell.enabled' = true switches on the cell layer, which "
                                          rf"{name} does not run: start the layer's own {name}"):
        node_class(context=ros_context, parameter_overrides=overrides_for(cell, name))
