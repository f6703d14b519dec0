"""plant_node alone (the rig: tests/node_rig.py): lockstep on the command stamped t_k, NextState, its refusals
and diagnostics."""

from __future__ import annotations

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from tests.node_rig import (
    CONFIG,
    DT,
    PLAN,
    SIM,
    PlantRig,
    _arm_nan,
    _twist_nan,
    first_controls,
    make_node,
    positions,
    stamp,
    velocities,
    warnings,
)
from youbot_core.mecanum import body_twist, wheel_speeds
from youbot_core.model import FINGER_TRAVEL, N_ARM, finger_opening
from youbot_core.next_state import next_state
from youbot_ros import qos, topics
from youbot_ros.convert import (
    ARM_COMMAND_NAMES,
    arm_command,
    cmd_vel_msg,
    parse_odometry,
    rows_to_trajectory,
    tick_to_ns,
    time_to_ns,
)
from youbot_ros.overrides import overrides_for
from youbot_sim.plant_node import PlantNode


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
    # The reference NextState (the plant runs the compiled kernel, held to it in tests/youbot_core).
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
