"""A node's diagnostics on /diagnostics, aggregated: diagnostic_updater's 1 Hz plus on change.

Each node keeps one status per kind of event, named ``"<node>: <kind>"`` (for example
``"controller_node: joint_limit"``), and publishes all of them together in one DiagnosticArray:

- at once when a status appears or its level, message or values change;
- at least once a second of the node's own stamps (the ticks it works on: graph time, so a
  lockstep bag stays deterministic), OK included: every node has its ``health`` status from the
  start (OK, "running"), so its first tick publishes and an aggregator can tell a healthy node from
  a dead one, as diagnostic_updater's 1 Hz does;
- and once more when the node ends (:meth:`NodeDiagnostics.flush`, from ``run_node``).

Running figures (``count``, a rejection's ``tally``) are not changes: they go out with the next
publication. So a state that holds for many ticks (a limited joint, a speed clipped) costs
two messages, its start and its end, and a storm of rejections with one reason costs one message a
second; every start and end of a state is published at the stamp it happens, so a reader can
rebuild the state tick by tick (``youbot_analysis.signals``).

Deadlines (realtime, a wall-clock loop): a node counts a per-tick latency in a
:class:`youbot_core.deadlines.DeadlineCounter` and hands it to :meth:`NodeDiagnostics.track`; its
summary (count, misses over the threshold, p50/p99/max in ms) is read only when the node publishes
(at least once a second, and at the end), never per tick: OK while at most 1 % of the events missed,
WARN beyond.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from youbot_core.deadlines import DeadlineCounter
from youbot_core.stamps import NS_PER_S
from youbot_ros import qos, topics
from youbot_ros.convert import ns_to_time, time_to_ns

#: Diagnostics at least this often (ns of the node's stamps).
PERIOD_NS = NS_PER_S
#: The status every node has from its start: OK while it runs (a node may set it otherwise).
HEALTH = "health"
#: A tracked deadline's status is WARN once more than this share of its events missed.
DEADLINE_WARN_SHARE = 0.01


def _ns(stamp: Time | int) -> int:
    return stamp if isinstance(stamp, int) else time_to_ns(stamp)


def _time(stamp: Time | int) -> Time:
    return stamp if isinstance(stamp, Time) else ns_to_time(stamp)


@dataclass
class _Status:
    level: bytes
    message: str
    values: dict[str, str]  #: a change of these publishes at once
    tally: dict[str, str] = field(default_factory=dict)  #: these go out with the next publication

    def message_of(self, name: str) -> DiagnosticStatus:
        pairs = {**self.values, **self.tally}
        return DiagnosticStatus(
            level=self.level,
            name=name,
            message=self.message,
            hardware_id="youbot",
            values=[KeyValue(key=k, value=v) for k, v in pairs.items()],
        )


class NodeDiagnostics:
    """One node's statuses, one per kind, published together (see the module)."""

    def __init__(self, node: Node, period_ns: int = PERIOD_NS) -> None:
        self.node = node
        self.period_ns = period_ns
        self.counts: dict[str, int] = {}  #: rejections by kind since the start
        self.statuses: dict[str, _Status] = {HEALTH: _Status(DiagnosticStatus.OK, "running", {"kind": HEALTH})}
        self.published = 0  #: DiagnosticArrays sent
        self._period_start: int | None = None  #: the tick stamp (ns) the current period began at
        self._now: Time | None = None  #: the latest tick stamp
        self._pending = False  #: a tally changed since the last publication
        #: kind -> (counter, message, extra values): deadlines read at each publication (:meth:`track`)
        self.tracked: dict[str, tuple[DeadlineCounter, str, Callable[[], dict[str, object]] | None]] = {}
        self._tracked_counts: tuple[int, ...] = ()  #: the tracked counts at the last publication
        self.pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.STREAM)

    @property
    def now(self) -> Time:
        """The latest tick stamp (zero before the first tick): where a status of no stamp of its own goes."""
        return self._now if self._now is not None else Time()

    def __contains__(self, kind: str) -> bool:
        return kind in self.statuses

    def set(
        self,
        stamp: Time | int,
        kind: str,
        level: bytes,
        message: str,
        tally: Mapping[str, object] | None = None,
        **values: object,
    ) -> None:
        """The status of ``kind`` as of ``stamp``: published at once if it is new or its level, message or
        ``values`` changed; ``tally`` (running figures) goes out with the next publication."""
        new = _Status(
            level,
            message,
            {"kind": kind, **{k: str(v) for k, v in values.items()}},
            {k: str(v) for k, v in (tally or {}).items()},
        )
        old = self.statuses.get(kind)
        self.statuses[kind] = new
        if old is None or (old.level, old.message, old.values) != (new.level, new.message, new.values):
            self._publish(stamp)
        elif old.tally != new.tally:
            self._pending = True

    def reject(self, stamp: Time | int, reason: str, kind: str = "rejected", **tally: object) -> None:
        """Count a dropped input (a WARN status of ``kind`` whose message is ``reason``; ``tally`` adds
        running figures), and log it once per kind."""
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if self.counts[kind] == 1:
            self.node.get_logger().warning(reason)
        self.set(stamp, kind, DiagnosticStatus.WARN, reason, tally={"count": self.counts[kind], **tally})

    def recovered(self, stamp: Time | int, kind: str, message: str) -> None:
        """The condition ``kind`` reported (a rejection that holds the robot: a command timeout) is over:
        its status goes back to OK with ``message``, a change, so each episode's start and end go out
        at their stamps. Nothing if ``kind`` is not reported or already OK."""
        old = self.statuses.get(kind)
        if old is not None and old.level != DiagnosticStatus.OK:
            self.set(stamp, kind, DiagnosticStatus.OK, message, tally=old.tally)

    def track(
        self, kind: str, counter: DeadlineCounter, message: str, extra: Callable[[], dict[str, object]] | None = None
    ) -> None:
        """Report ``counter`` as the status ``kind`` (``message``; ``extra()``: more values) with every
        publication from now on: its summary is read then, not per tick (see the module)."""
        self.tracked[kind] = (counter, message, extra)
        self._refresh_tracked()

    def _refresh_tracked(self) -> None:
        for kind, (counter, message, extra) in self.tracked.items():
            missed = counter.misses > DEADLINE_WARN_SHARE * counter.count
            tally = {**counter.summary(), **{k: str(v) for k, v in (extra() if extra else {}).items()}}
            self.statuses[kind] = _Status(
                DiagnosticStatus.WARN if missed else DiagnosticStatus.OK, message, {"kind": kind}, tally
            )

    def tick(self, stamp: Time | int) -> None:
        """The node worked on tick ``stamp``: publish everything once a period of ticks has passed.

        Only tick stamps count for the period, never a received message's (which may be anything).
        """
        ns = _ns(stamp)
        self._now = _time(stamp)
        if self._period_start is None or ns < self._period_start:
            self._period_start = ns
            if not self.published:  # the first tick: the statuses it starts with (health OK) go out
                self._publish(stamp)
        elif ns - self._period_start >= self.period_ns:
            self._period_start = ns
            if self.statuses:
                self._publish(stamp)

    def flush(self) -> None:
        """Publish what has not gone out yet (a tally, a tracked deadline's counts), at the latest tick; the
        node is ending."""
        if self._pending or self._tracked_counts != tuple(c.count for c, _, _ in self.tracked.values()):
            self._publish(self._now if self._now is not None else Time())

    def _publish(self, stamp: Time | int) -> None:
        if self.tracked:
            self._refresh_tracked()
            self._tracked_counts = tuple(c.count for c, _, _ in self.tracked.values())
        name = self.node.get_name()
        array = DiagnosticArray(status=[s.message_of(f"{name}: {kind}") for kind, s in self.statuses.items()])
        array.header.stamp = _time(stamp)
        self.pub.publish(array)
        self.published += 1
        self._pending = False
