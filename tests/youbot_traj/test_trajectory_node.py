"""trajectory_node alone (the rig: tests/node_rig.py): the latched plan and the reference a tick ahead."""

from __future__ import annotations

import numpy as np
import pytest
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import JointTrajectory

from tests.node_rig import (
    PLAN,
    SIM,
    default_plan,
    make_node,
    stamp,
)
from youbot_ros import qos, topics
from youbot_ros.convert import (
    tick_to_ns,
    time_to_ns,
    trajectory_to_rows,
)
from youbot_traj.trajectory_node import TrajectoryNode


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
