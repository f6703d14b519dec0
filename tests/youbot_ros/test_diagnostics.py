"""youbot_ros.diagnostics.NodeDiagnostics on a real node: on change, at 1 Hz of tick stamps, aggregated."""

from __future__ import annotations

import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402

from youbot_ros import qos, topics  # noqa: E402
from youbot_ros.convert import time_to_ns  # noqa: E402
from youbot_ros.diagnostics import PERIOD_NS, NodeDiagnostics  # noqa: E402

TICK_NS = 10_000_000  #: 100 Hz ticks: a period is 100 of them
PER_PERIOD = PERIOD_NS // TICK_NS


class Rig:
    """A node with NodeDiagnostics and a listener on /diagnostics, on one executor."""

    def __init__(self, ros_context, executor, spin_until) -> None:
        self.node = rclpy.create_node("diag_test_node", context=ros_context)
        self.diag = NodeDiagnostics(self.node)
        self.got: list[DiagnosticArray] = []
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.got.append, qos.STREAM)
        executor.add_node(self.node)
        self.spin_until = spin_until

    def received(self) -> list[DiagnosticArray]:
        """Every array published so far (they are counted at the publisher, then awaited here)."""
        n = self.diag.published
        assert self.spin_until(lambda: len(self.got) >= n, timeout_s=10), (len(self.got), n)
        return self.got

    @staticmethod
    def of(array: DiagnosticArray, kind: str) -> dict[str, str]:
        (status,) = [s for s in array.status if s.name == f"diag_test_node: {kind}"]
        return {"level": status.level, "message": status.message, **{kv.key: kv.value for kv in status.values}}


@pytest.fixture
def rig(ros_context, executor, spin_until) -> Rig:
    return Rig(ros_context, executor, spin_until)


def stamp_ns(array: DiagnosticArray) -> int:
    return time_to_ns(array.header.stamp)


def test_a_limited_joint_state_goes_out_at_its_start_its_end_and_once_a_period_between(rig) -> None:
    """A joint limited from tick 10 to tick 349 (340 ticks), then free to tick 499: its start and end at
    their stamps, and whole periods of ticks between them (at ticks 100 + n·100 since tick 0)."""
    for tick in range(500):
        limited = 10 <= tick < 350
        if limited or "joint_limit" in rig.diag:
            rig.diag.set(tick * TICK_NS, "joint_limit", DiagnosticStatus.OK,
                         "joint limit avoidance" if limited else "no joint limited",
                         **({"arm_joint_3": "limited"} if limited else {}))
        rig.diag.tick(tick * TICK_NS)
    got = rig.received()
    ticks = [stamp_ns(a) // TICK_NS for a in got]
    assert ticks == [0, 10, 100, 200, 300, 350, 400]  # tick 0: the node's health alone, OK
    assert [s.name for s in got[0].status] == ["diag_test_node: health"]
    assert Rig.of(got[0], "health")["level"] == DiagnosticStatus.OK
    got = got[1:]
    assert [Rig.of(a, "joint_limit").get("arm_joint_3") for a in got] == ["limited"] * 4 + [None, None]
    assert Rig.of(got[-1], "joint_limit")["message"] == "no joint limited"


def test_a_storm_of_one_rejection_is_one_message_a_period_and_the_last_count_goes_out_at_the_end(rig) -> None:
    for tick in range(250):
        rig.diag.reject(tick * TICK_NS, "command timeout: holding", kind="timeout", ticks_since_command=tick + 6)
        rig.diag.tick(tick * TICK_NS)
    got = rig.received()
    assert [stamp_ns(a) // TICK_NS for a in got] == [0, 100, 200]
    assert [Rig.of(a, "timeout")["count"] for a in got] == ["1", "101", "201"]
    assert Rig.of(got[0], "timeout")["level"] == DiagnosticStatus.WARN
    rig.diag.flush()
    got = rig.received()
    assert len(got) == 4 and stamp_ns(got[-1]) // TICK_NS == 249
    assert Rig.of(got[-1], "timeout")["count"] == "250" and Rig.of(got[-1], "timeout")["ticks_since_command"] == "255"
    assert rig.diag.counts == {"timeout": 250}
    rig.diag.flush()  # nothing left
    assert rig.diag.published == 4


def test_each_episode_of_a_holding_condition_starts_and_ends_at_its_own_stamp(rig) -> None:
    """Two command timeouts, at ticks 20-24 and 40-41: four messages, at 20, 25, 40 and 42."""
    for tick in range(60):
        if 20 <= tick < 25 or 40 <= tick < 42:
            rig.diag.reject(tick * TICK_NS, "command timeout: holding", kind="timeout")
        else:
            rig.diag.recovered(tick * TICK_NS, "timeout", "commands fresh again")
        rig.diag.tick(tick * TICK_NS)
    got = rig.received()
    assert [stamp_ns(a) // TICK_NS for a in got] == [0, 20, 25, 40, 42]  # 0: the health alone
    got = got[1:]
    assert [Rig.of(a, "timeout")["level"] for a in got] == [DiagnosticStatus.WARN, DiagnosticStatus.OK] * 2
    assert [Rig.of(a, "timeout")["count"] for a in got] == ["1", "5", "6", "7"]


def test_a_nodes_statuses_travel_together_and_a_received_stamp_never_moves_the_period(rig) -> None:
    """A rejected message stamped 10^6 s (its stamp is the sender's, anything) and a new ERROR kind:
    each array carries every status of the node, and the periods still follow the node's ticks."""
    for tick in range(210):
        if tick == 5:
            rig.diag.reject(10**15, "joint state dropped: NaN", kind="rejected")
        if tick == 150:
            rig.diag.set(tick * TICK_NS, "safe_stop", DiagnosticStatus.ERROR, "safe stop: commands lost")
        rig.diag.tick(tick * TICK_NS)
    got = rig.received()
    assert [stamp_ns(a) for a in got] == [0, 10**15, 100 * TICK_NS, 150 * TICK_NS, 200 * TICK_NS]
    assert [len(a.status) for a in got] == [1, 2, 2, 3, 3]  # the health, OK, in every one
    assert {s.name for s in got[-1].status} == {"diag_test_node: health", "diag_test_node: rejected",
                                                "diag_test_node: safe_stop"}
    assert Rig.of(got[-1], "safe_stop")["level"] == DiagnosticStatus.ERROR


def test_a_healthy_node_publishes_its_ok_health_once_a_period_from_its_first_tick(rig) -> None:
    """diagnostic_updater's rule: OK goes out too, so a healthy node is told from a dead one."""
    for tick in range(3 * PER_PERIOD + 50):
        rig.diag.tick(tick * TICK_NS)
    rig.diag.flush()  # nothing pending: no extra message
    got = rig.received()
    assert [stamp_ns(a) // TICK_NS for a in got] == [0, 100, 200, 300]
    assert all([(s.name, s.level, s.message) for s in a.status] == [("diag_test_node: health", DiagnosticStatus.OK,
                                                                     "running")] for a in got)


def test_a_tracked_deadline_counter_is_read_at_each_publication_not_each_tick_and_warns_over_one_percent(
        rig) -> None:
    """``track``: the counter's summary goes out with the 1 Hz publications (never one of its own a tick),
    OK while at most 1 % of its events missed and WARN beyond; ``flush`` sends counts added since."""
    from youbot_core.deadlines import DeadlineCounter

    counter = DeadlineCounter(threshold_ns=500_000)
    rig.diag.track("handling", counter, "a tick's last input in to its command out")
    for tick in range(3 * PER_PERIOD):
        counter.add(800_000 if tick == 150 else 100_000)  # one miss in 300: 0.33 %
        rig.diag.tick(tick * TICK_NS)
    assert rig.diag.published == 3  # the first tick's and two whole periods': the counts changed no level
    got = rig.received()
    first, last = rig.of(got[0], "handling"), rig.of(got[-1], "handling")
    assert (first["count"], first["misses"]) == ("1", "0")
    assert (last["count"], last["misses"], last["level"]) == ("201", "1", DiagnosticStatus.OK)
    for _ in range(10):  # 11 misses in 310: 3.5 %
        counter.add(900_000)
    rig.diag.flush()
    final = rig.of(rig.received()[-1], "handling")
    assert (final["count"], final["misses"], final["level"]) == ("310", "11", DiagnosticStatus.WARN)
    assert final["threshold_ms"] == "0.500" and final["max_ms"] == "0.900"
    published = rig.diag.published
    rig.diag.flush()  # nothing new: nothing sent
    assert rig.diag.published == published
