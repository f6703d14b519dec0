"""The rig of the per-node tests (tests/youbot_*/test_*_node.py): each graph node alone on an in-process
executor, and a probe node that feeds it messages built with youbot_ros.convert and records what it publishes.

Real rclpy nodes on the test's own Context (tests/conftest.py); no mocks of ROS. Every node gets its parameters
from the shipped default.yaml, exactly as ``--params-file`` would give them, plus the named per-test overrides.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from youbot_control.controller_node import ControllerNode
from youbot_core.control import feedback_control
from youbot_core.model import N_ARM
from youbot_core.se3 import row_to_se3
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.trajectory import plan_trajectory
from youbot_ros import qos, topics
from youbot_ros.convert import (
    ROBOT_JOINT_NAMES,
    arm_command,
    cmd_vel_msg,
    ns_to_time,
    odometry_msg,
    robot_joint_state,
    rows_to_trajectory,
    tick_to_ns,
    time_to_ns,
)
from youbot_ros.overrides import overrides_for
from youbot_sim.plant_node import PlantNode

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


ZERO_POSE = {"task.initial_config": [0.0, 0.0, 0.0, 0.0, -0.2, -0.6, -1.4, 0.0]}


def _wheels_state(tick: int, wheel_angles: float, wheel_speed: float) -> JointState:
    config = np.concatenate([np.zeros(8), np.full(4, wheel_angles)])
    speeds = np.concatenate([np.zeros(N_ARM), np.full(4, wheel_speed)])
    return robot_joint_state(stamp(tick), config, speeds, 0.0)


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


def _arm_nan():
    arm = first_controls()[:N_ARM].copy()
    arm[2] = math.nan
    return arm, np.zeros(3)


def _twist_nan():
    return np.zeros(N_ARM), np.array([0.0, math.nan, 0.0])
