"""The realtime plant on a lost link, on loopback: a short loss holds and resumes, a long one latches a safe stop.

One real plant node (realtime, on this worker's DDS domain) and a probe that plays the
controller: a command, then silence. ``plant_node.command_loss_safe_stop_s`` is set short here
(0.2 s, 20 ticks) so the test stays quick; the two-host cable pull runs the default (1 s).
"""

from __future__ import annotations

import numpy as np
import pytest

import rclpy  # noqa: F401 - tests.required checks it imports

from youbot_ros import qos, topics
from youbot_ros.convert import arm_command, cmd_vel_msg, rows_to_trajectory
from youbot_sim.plant_node import PlantNode

from tests.node_rig import DT, PLAN, Probe, make_node

LOSS_S = 0.2


@pytest.fixture
def probe(ros_context, executor, spin_until) -> Probe:
    return Probe(ros_context, executor, spin_until)


def _zero():
    from builtin_interfaces.msg import Time

    return Time()


def _command(probe: Probe, speed: float) -> None:
    probe.publish(topics.CMD_VEL, cmd_vel_msg(_zero(), np.zeros(3)))
    probe.publish(topics.ARM_COMMAND, arm_command(_zero(), np.array([speed, 0, 0, 0, 0]), 0.0))


def _plant(probe, ros_context, executor):
    from sensor_msgs.msg import JointState

    node = make_node(PlantNode, "plant_node", ros_context, executor, **{
        "plant_node.realtime": True, "plant_node.command_loss_safe_stop_s": LOSS_S})
    js = probe.listen(JointState, topics.JOINT_STATES)
    probe.publish(topics.PLAN, rows_to_trajectory(_zero(), PLAN.rows, DT), qos.LATCHED)
    probe.wait_for(topics.JOINT_STATES)
    return node, js


def test_a_loss_longer_than_command_loss_safe_stop_s_latches_a_safe_stop(probe, ros_context, executor) -> None:
    node, js = _plant(probe, ros_context, executor)
    _command(probe, 0.5)
    assert probe.spin_until(lambda: node.latest is not None)
    received_at = node.latest[0]
    loss_ticks = round(LOSS_S / node.dt)
    assert probe.spin_until(lambda: node.session.holding, timeout_s=10)
    latched_at = node.tick
    assert node.session.safe_stop == (f"commands lost: none for {loss_ticks + 1} ticks ({(loss_ticks + 1) * node.dt:.2f} "
                                      f"s, more than plant_node.command_loss_safe_stop_s = {LOSS_S:g} s)")
    assert latched_at - received_at >= loss_ticks + 1  # not before the tick that finds it too old
    # The safe stop holds for good: a command arriving now moves nothing.
    _command(probe, 0.5)
    assert probe.spin_until(lambda: node.tick > latched_at + 10)
    assert all(m.velocity[0] == 0.0 for m in js[latched_at + 1:])
    assert node.diag.counts.get("timeout", 0) >= loss_ticks - round(node.opts.command_timeout_s / node.dt)


def test_a_loss_shorter_than_command_loss_safe_stop_s_holds_then_resumes(probe, ros_context, executor) -> None:
    node, js = _plant(probe, ros_context, executor)
    _command(probe, 0.5)
    assert probe.spin_until(lambda: node.latest is not None)
    received_at = node.latest[0]
    timeout_ticks = round(node.opts.command_timeout_s / node.dt)
    assert probe.spin_until(lambda: node.tick > received_at + timeout_ticks + 3)  # held, well short of the loss
    assert not node.session.holding
    _command(probe, 0.5)
    assert probe.spin_until(lambda: node.latest is not None and node.latest[0] > received_at + timeout_ticks + 3)
    resumed_at = node.latest[0]
    assert probe.spin_until(lambda: len(js) > resumed_at + 3)
    assert any(m.velocity[0] != 0.0 for m in js[resumed_at:resumed_at + 3])  # moving again on the new command
    assert node.session.safe_stop is None
