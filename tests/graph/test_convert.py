"""youbot_ros.convert: reused per-tick messages arrive like fresh ones; joint states in any order."""

from __future__ import annotations

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from youbot_core.errors import InputError
from youbot_core.model import ARM_JOINT_NAMES, GRIPPER_JOINT_NAME
from youbot_core.se3 import planar_pose
from youbot_ros.convert import (
    ROBOT_JOINT_NAMES,
    command_joint_state,
    odometry_msg,
    parse_robot_joint_state,
    planar_twist_msg,
    pose_stamped,
    robot_joint_state,
    robot_wheel_speeds,
    rows_to_trajectory,
    trajectory_to_rows,
    twist_stamped,
)

RNG = np.random.default_rng(3)


def _builders():
    """(name, build(values, out)) for every per-tick message; ``values`` is one random draw."""
    return {
        "joint_states": lambda v, out: robot_joint_state(Time(sec=1, nanosec=v[0].size), v[0], v[1], 1.0, out=out),
        "arm_command": lambda v, out: command_joint_state(Time(sec=2), ARM_JOINT_NAMES, velocities=v[1][:5], out=out),
        "gripper": lambda v, out: command_joint_state(Time(sec=3), [GRIPPER_JOINT_NAME], positions=v[1][:1], out=out),
        "odometry": lambda v, out: odometry_msg(Time(sec=4), v[0][:3], v[1][:3], out=out),
        "cube": lambda v, out: pose_stamped(Time(sec=5), planar_pose(*v[0][:3]), out=out),
        "cmd_vel": lambda v, out: planar_twist_msg(v[1][:3], out=out),
        "ee_error": lambda v, out: twist_stamped(Time(sec=6), v[1][:6], out=out),
        "reference": lambda v, out: rows_to_trajectory(Time(sec=7), v[0][:26].reshape(2, 13), 0.01, out=out),
    }


def _as_received(msg):
    """What a subscriber gets: ``msg`` serialised and deserialised (CDR's alignment padding is not
    part of the value, and Fast CDR leaves it unset, so the bytes are not compared)."""
    return deserialize_message(serialize_message(msg), type(msg))


@pytest.mark.parametrize("name", sorted(_builders()))
def test_a_reused_message_is_received_exactly_like_a_fresh_one_with_the_latest_values(name: str) -> None:
    build = _builders()[name]
    first = (RNG.normal(size=26), RNG.normal(size=9))
    second = (RNG.normal(size=26), RNG.normal(size=9))
    reused = build(first, None)
    assert build(second, reused) is reused
    assert _as_received(reused) == _as_received(build(second, None))
    assert _as_received(reused) != _as_received(build(first, None))


def test_a_joint_state_in_another_order_parses_like_ours_and_a_missing_gripper_reads_open() -> None:
    config, speeds = RNG.normal(size=12), RNG.normal(size=9)
    ours = robot_joint_state(Time(), config, speeds, 1.0)
    order = RNG.permutation(len(ROBOT_JOINT_NAMES))
    shuffled = JointState(name=[ours.name[i] for i in order], position=[ours.position[i] for i in order],
                          velocity=[ours.velocity[i] for i in order])
    for a, b in zip(parse_robot_joint_state(ours), parse_robot_joint_state(shuffled)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(parse_robot_joint_state(ours)[0], config[3:8])
    np.testing.assert_array_equal(robot_wheel_speeds(shuffled), speeds[5:9])
    np.testing.assert_array_equal(robot_wheel_speeds(ours), speeds[5:9])
    no_gripper = JointState(name=list(ROBOT_JOINT_NAMES[:-1]), position=list(ours.position)[:-1])
    assert parse_robot_joint_state(no_gripper)[2] == 0.0
    assert np.all(np.isnan(robot_wheel_speeds(no_gripper)))  # no velocities: NaN, never a guess


@pytest.mark.parametrize("names, positions, says", [
    (list(ROBOT_JOINT_NAMES), [0.0] * 9, "10 names but 9 positions"),
    (list(ROBOT_JOINT_NAMES[1:]), [0.0] * 9, "missing joints ['arm_joint_1']"),
    ([*ROBOT_JOINT_NAMES, "extra"], [0.0] * 11, "unknown joints ['extra']"),
    (list(ROBOT_JOINT_NAMES), [0.0] * 3 + [float("nan")] + [0.0] * 6, "NaN or inf"),
])
def test_a_malformed_joint_state_is_refused_with_the_reason(names, positions, says) -> None:
    with pytest.raises(InputError) as err:
        parse_robot_joint_state(JointState(name=names, position=positions))
    assert says in str(err.value)


def test_reference_rows_round_trip_exactly_and_a_short_point_is_refused() -> None:
    rows = RNG.normal(size=(5, 13))
    np.testing.assert_array_equal(trajectory_to_rows(rows_to_trajectory(Time(), rows, 0.01)), rows)
    msg = rows_to_trajectory(Time(), rows[:2], 0.01)
    assert [p.time_from_start.nanosec for p in msg.points] == [0, 10_000_000]
    msg.points[1].positions = msg.points[1].positions[:12]
    with pytest.raises(InputError, match="13 positions each"):
        trajectory_to_rows(msg)
    msg.points = []
    with pytest.raises(InputError, match="13 positions each"):
        trajectory_to_rows(msg)
