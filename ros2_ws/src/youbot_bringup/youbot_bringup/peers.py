"""The other side of a split launch, watched from this one.

``youbot-launch --nodes ...`` starts part of the graph; another launch, usually on another
host, starts the rest. This side cannot see the other side's processes, only its DDS
endpoints and messages, so a :class:`PeerWatch` (one small rclpy node in the launcher) gives
the launcher what process supervision gives it on one host:

- **start-up**: which endpoints of the other side are still missing
  (:func:`youbot_bringup.graph.crossing_endpoints`: the publishers of what our nodes take,
  the subscriptions to what our nodes publish), by node and topic;
- **agreement**: when the plant runs over there, its ``/task/config`` (the task, trajectory,
  control and plant parameters it runs with) against our params file, before any node of ours
  starts (:func:`config_differences`);
- **running**: whether each remote node's heartbeat topic (:meth:`NodeSpec.heartbeat`, one
  message per tick) has spoken yet; then how long since it last spoke, and the stamp it carried;
- **the end**: the plant's ``/plant/result``; when the plant runs over there, this side stops
  once its own nodes have settled (their heartbeats quiet for :data:`SETTLE_S`): the plant's
  last state is still on its way through them when its verdict arrives.

The heartbeat subscriptions are best effort with a history of one and take raw CDR bytes:
they add no acknowledgements to the graph's reliable links and decode nothing. The watch
never subscribes to ``/joint_states``, whose subscriber count the plant waits for.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from youbot_bringup.graph import CELL_NODE, PUBLISHER, Endpoint, NodeSpec, crossing_endpoints
from youbot_ros import topics
from youbot_ros.dds import ensure_profile

#: A remote node quiet for this long is reported (and again when it speaks), s.
SILENCE_REPORT_S = 1.0
#: After a remote plant's verdict, our nodes have settled once each heartbeat is this quiet, s.
SETTLE_S = 0.5


def describe_endpoints(missing: Sequence[Endpoint], shown: int = 3) -> str:
    """The first ``shown`` missing endpoints by name, and how many more.

    >>> e = [Endpoint("controller_node", "/arm/command", "publisher"), Endpoint("recorder", "/clock", "subscription")]
    >>> describe_endpoints(e)
    "controller_node's /arm/command publisher, recorder's /clock subscription"
    >>> describe_endpoints(e, shown=1)
    "controller_node's /arm/command publisher (and 1 more)"
    """
    text = ", ".join(str(e) for e in missing[:shown])
    return text + (f" (and {len(missing) - shown} more)" if len(missing) > shown else "")


def config_differences(ours: dict[str, Any], theirs: dict[str, Any]) -> list[str]:
    """Every parameter (flat name) whose value differs between two ``SimConfig.to_flat()`` dicts.

    Lists and tuples compare alike (JSON has no tuples).

    >>> config_differences({"control.kp": 2.0, "control.k": 1}, {"control.kp": 5.0, "control.k": 1})
    ['control.kp = 2.0 here, 5.0 on the other side']
    >>> config_differences({"task.cube_goal": (0.0, -1.0, 0.5)}, {"task.cube_goal": [0.0, -1.0, 0.5]})
    []
    """
    def norm(value: Any) -> Any:
        return json.loads(json.dumps(value))

    names = sorted(set(ours) | set(theirs))
    return [f"{n} = {ours.get(n, '(unset)')!r} here, {theirs.get(n, '(unset)')!r} on the other side"
            for n in names if norm(ours.get(n)) != norm(theirs.get(n))]


@dataclass
class Heartbeat:
    """What one remote node last said on its heartbeat topic."""

    node: str
    topic: str
    heard: float | None = None  #: time.monotonic() of the last message, None before the first
    stamp_ns: int | None = None  #: its header stamp, when the type has one
    count: int = 0


class PeerWatch:
    """One rclpy node, in its own context, that watches the other side of a split launch."""

    def __init__(self, local: Sequence[NodeSpec], remote: Sequence[NodeSpec], mode: str) -> None:
        import rclpy
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        from youbot_bag.cdr import header_stamp_ns
        from youbot_bag.recorder import STAMPED_TYPES, message_class
        from youbot_ros import qos
        from youbot_ros.main import make_executor

        self.needed = crossing_endpoints(local, remote, mode)
        cell = any(s.name == CELL_NODE.name for s in (*local, *remote))
        self.context = rclpy.context.Context()
        # The launcher keeps its own SIGINT/SIGTERM handling (Ctrl-C stops the graph, closes the bag).
        ensure_profile()  # the launcher has set its run's (youbot_ros.dds); used on its own, ours
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node(f"youbot_launch_{os.getpid()}", context=self.context, enable_rosout=False,
                         start_parameter_services=False)
        self.executor = make_executor(self.context)
        self.executor.add_node(self.node)
        self.heartbeats: dict[str, Heartbeat] = {}  #: the other side's nodes
        self.local_beats: dict[str, Heartbeat] = {}  #: ours, to tell when they have settled
        for spec in (*remote, *local):
            if (heartbeat := spec.heartbeat(cell)) is None:
                continue
            beats = self.heartbeats if spec in remote else self.local_beats
            beat = beats[spec.name] = Heartbeat(spec.name, heartbeat)
            msgtype = topics.spec(heartbeat).msgtype

            def on_beat(raw: bytes, beat: Heartbeat = beat, stamped: bool = msgtype in STAMPED_TYPES) -> None:
                beat.heard = time.monotonic()
                beat.stamp_ns = header_stamp_ns(raw) if stamped else None
                beat.count += 1

            self.node.create_subscription(message_class(msgtype), heartbeat, on_beat, qos.BEST_EFFORT, raw=True)
        from std_msgs.msg import String

        self.result: dict | None = None  #: the plant's verdict, wherever the plant runs
        self.task_config: dict | None = None
        self.node.create_subscription(String, topics.spec(topics.PLANT_RESULT).path, self._on_result, qos.LATCHED)
        if any(s.name == "plant_node" for s in remote):
            self.node.create_subscription(String, topics.spec(topics.TASK_CONFIG).path, self._on_config, qos.LATCHED)

    def _on_result(self, msg: Any) -> None:
        self.result = json.loads(msg.data)

    def _on_config(self, msg: Any) -> None:
        self.task_config = json.loads(msg.data)

    def spin(self, timeout_s: float) -> None:
        """Take what arrived, waiting at most ``timeout_s``."""
        self.executor.spin_once(timeout_sec=timeout_s)

    def missing(self) -> list[Endpoint]:
        """The endpoints of :attr:`needed` not (yet) in the ROS graph, in order."""
        seen: dict[tuple[str, str], set[str]] = {}

        def nodes_on(topic: str, kind: str) -> set[str]:
            if (topic, kind) not in seen:
                infos = (self.node.get_publishers_info_by_topic(topic) if kind == PUBLISHER
                         else self.node.get_subscriptions_info_by_topic(topic))
                seen[topic, kind] = {i.node_name for i in infos}
            return seen[topic, kind]

        return [e for e in self.needed if e.node not in nodes_on(e.topic, e.kind)]

    def unheard(self) -> list[Heartbeat]:
        """The remote heartbeats that have not spoken yet."""
        return [b for b in self.heartbeats.values() if b.heard is None]

    def silent(self, now: float | None = None) -> list[tuple[Heartbeat, float]]:
        """Each remote heartbeat heard so far and how long it has been quiet since, s."""
        now = time.monotonic() if now is None else now
        return [(b, now - b.heard) for b in self.heartbeats.values() if b.heard is not None]

    def settled(self, now: float, since: float) -> bool:
        """Whether each of our nodes has been quiet for :data:`SETTLE_S` (counting from ``since`` for one not heard)."""
        return all(now - max(b.heard or since, since) >= SETTLE_S for b in self.local_beats.values())

    def close(self) -> None:
        import rclpy

        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()
        rclpy.try_shutdown(context=self.context)


def describe_silence(quiet: Sequence[tuple[Heartbeat, float]]) -> str:
    """Each silent node, what it has not said for how long, and the stamp of its last message.

    >>> b = Heartbeat("controller_node", "/arm/command", heard=1.0, stamp_ns=2_120_000_000, count=213)
    >>> describe_silence([(b, 3.04), (Heartbeat("lift_node", "/lift/state", heard=1.0), 3.04)])
    'controller_node (no /arm/command for 3.0 s, the last stamped 2.120 s), lift_node (no /lift/state for 3.0 s)'
    """
    parts = []
    for beat, quiet_s in quiet:
        last = f", the last stamped {beat.stamp_ns / 1e9:.3f} s" if beat.stamp_ns is not None else ""
        parts.append(f"{beat.node} (no {beat.topic} for {quiet_s:.1f} s{last})")
    return ", ".join(parts)


def describe_unheard(unheard: Sequence[Heartbeat]) -> str:
    """The nodes not heard yet and the topic each will speak on.

    >>> describe_unheard([Heartbeat("plant_node", "/clock")])
    "plant_node's first /clock"
    """
    return ", ".join(f"{b.node}'s first {b.topic}" for b in unheard)


def side_names(specs: Sequence[NodeSpec]) -> str:
    """'plant_node, lift_node' (the recorder included when it is there)."""
    return ", ".join(s.name for s in specs) or "(nothing)"
