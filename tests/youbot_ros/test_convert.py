"""youbot_ros.convert: reused per-tick messages arrive like fresh ones; joint states in any order."""

from __future__ import annotations

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from youbot_core.errors import InputError
from youbot_core.model import ARM_JOINT_NAMES, FINGER_JOINT_NAMES, FINGER_TRAVEL
from youbot_core.se3 import planar_pose
from youbot_ros.convert import (
    ARM_COMMAND_NAMES,
    ROBOT_JOINT_NAMES,
    arm_command,
    cmd_vel_msg,
    odometry_msg,
    parse_arm_command,
    parse_cmd_vel,
    parse_robot_joint_state,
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
        "arm_command": lambda v, out: arm_command(Time(sec=2), v[1][:5], float(v[1][5] > 0), out=out),
        "odometry": lambda v, out: odometry_msg(Time(sec=4), v[0][:3], v[1][:3], out=out),
        "cube": lambda v, out: pose_stamped(Time(sec=5), planar_pose(*v[0][:3]), out=out),
        "cmd_vel": lambda v, out: cmd_vel_msg(Time(sec=3, nanosec=v[0].size), v[1][:3], out=out),
        "cmd_vel_twist": lambda v, out: cmd_vel_msg(Time(), v[1][:3], stamped=False, out=out),
        "ee_error": lambda v, out: twist_stamped(Time(sec=6), v[1][:6], out=out),
        "reference": lambda v, out: rows_to_trajectory(Time(sec=7), v[0][:26].reshape(2, 13), 0.01, out=out),
    }


def _as_received(msg) -> str:
    """What a subscriber gets: ``msg`` serialised and deserialised (CDR's alignment padding is not
    part of the value, and Fast CDR leaves it unset, so the bytes are not compared), as its repr: a
    command's NaN ("not commanded") equals itself there, never in ``==``."""
    return repr(deserialize_message(serialize_message(msg), type(msg)))


@pytest.mark.parametrize("name", sorted(_builders()))
def test_a_reused_message_is_received_exactly_like_a_fresh_one_with_the_latest_values(name: str) -> None:
    build = _builders()[name]
    first = (RNG.normal(size=26), RNG.normal(size=9))
    second = (RNG.normal(size=26), RNG.normal(size=9))
    reused = build(first, None)
    assert build(second, reused) is reused
    assert _as_received(reused) == _as_received(build(second, None))
    assert _as_received(reused) != _as_received(build(first, None))


def test_joint_states_carry_the_fingers_in_metres_closed_on_the_cube_and_open_by_the_travel() -> None:
    closed, opened = (robot_joint_state(Time(), np.zeros(12), np.zeros(9), g) for g in (1.0, 0.0))
    assert list(closed.name[-2:]) == list(FINGER_JOINT_NAMES) == ["gripper_finger_joint_l", "gripper_finger_joint_r"]
    assert list(closed.position[-2:]) == [0.0, 0.0] and list(opened.position[-2:]) == [FINGER_TRAVEL] * 2
    assert (parse_robot_joint_state(closed)[2], parse_robot_joint_state(opened)[2]) == (1.0, 0.0)


def test_a_joint_state_in_another_order_parses_like_ours_and_missing_fingers_read_open() -> None:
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
    no_gripper = JointState(name=list(ROBOT_JOINT_NAMES[:-2]), position=list(ours.position)[:-2])
    assert parse_robot_joint_state(no_gripper)[2] == 0.0
    assert np.all(np.isnan(robot_wheel_speeds(no_gripper)))  # no velocities: NaN, never a guess


@pytest.mark.parametrize("names, positions, says", [
    (list(ROBOT_JOINT_NAMES), [0.0] * 10, "11 names but 10 positions"),
    (list(ROBOT_JOINT_NAMES[1:]), [0.0] * 10, "missing joints ['arm_joint_1']"),
    ([*ROBOT_JOINT_NAMES, "extra"], [0.0] * 12, "unknown joints ['extra']"),
    (list(ROBOT_JOINT_NAMES), [0.0] * 3 + [float("nan")] + [0.0] * 7, "NaN or inf"),
    (list(ROBOT_JOINT_NAMES), [0.0] * 10 + [float("nan")], "finger position contains NaN"),
    (["gripper", *ROBOT_JOINT_NAMES[:-2]], [1.0] + [0.0] * 9, "unknown joints ['gripper']"),  # the old 0/1 joint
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


def test_an_arm_command_carries_the_arm_velocities_and_the_finger_targets_and_parses_in_any_order() -> None:
    speeds = RNG.normal(size=5)
    ours = arm_command(Time(sec=4), speeds, 1.0)
    assert list(ours.name) == list(ARM_COMMAND_NAMES) == [*ARM_JOINT_NAMES, *FINGER_JOINT_NAMES]
    assert len(ours.velocity) == len(ours.position) == 7  # one value per name in each field, as JointState asks
    assert np.isnan(ours.velocity[5:]).all() and np.isnan(ours.position[:5]).all()  # not commanded there
    assert list(ours.position[5:]) == [0.0, 0.0]  # closed: on the cube's faces
    got, gripper = parse_arm_command(ours)
    np.testing.assert_array_equal(got, speeds)
    assert gripper == 1.0 and parse_arm_command(arm_command(Time(), speeds, 0.0))[1] == 0.0
    order = RNG.permutation(7)
    shuffled = JointState(name=[ours.name[i] for i in order], velocity=[ours.velocity[i] for i in order],
                          position=[ours.position[i] for i in order])
    np.testing.assert_array_equal(parse_arm_command(shuffled)[0], speeds)
    assert parse_arm_command(shuffled)[1] == 1.0
    arm_only = JointState(name=list(ARM_JOINT_NAMES), velocity=list(speeds))  # a controller without a gripper
    np.testing.assert_array_equal(parse_arm_command(arm_only)[0], speeds)
    assert parse_arm_command(arm_only)[1] is None  # the gripper stays as it is


@pytest.mark.parametrize("names, velocity, position, says", [
    (list(ARM_JOINT_NAMES[1:]), [0.0] * 4, [], "arm command must name"),
    (list(ARM_COMMAND_NAMES), [0.0] * 6, [0.0] * 7, "arm command must name"),
    (list(ARM_JOINT_NAMES), [0.0, float("inf"), 0.0, 0.0, 0.0], [], "arm command velocity contains NaN or inf"),
    (list(ARM_COMMAND_NAMES), [0.0] * 7, [0.0] * 6 + [float("nan")], "finger position target contains NaN"),
    (list(ARM_COMMAND_NAMES), [0.0] * 7, [], "names the fingers but has 0 positions"),
])
def test_a_malformed_arm_command_is_refused_with_the_reason(names, velocity, position, says) -> None:
    with pytest.raises(InputError, match=says.replace("(", r"\(")):
        parse_arm_command(JointState(name=names, velocity=velocity, position=position))


def test_cmd_vel_is_stamped_in_base_footprint_and_both_kinds_parse_alike() -> None:
    planar = np.array([0.3, -0.2, 0.1])
    stamped, plain = cmd_vel_msg(Time(sec=9), planar), cmd_vel_msg(Time(sec=9), planar, stamped=False)
    assert (stamped.header.stamp.sec, stamped.header.frame_id) == (9, "base_footprint")
    assert type(plain).__name__ == "Twist"
    np.testing.assert_array_equal(parse_cmd_vel(stamped), planar)
    np.testing.assert_array_equal(parse_cmd_vel(plain), planar)
