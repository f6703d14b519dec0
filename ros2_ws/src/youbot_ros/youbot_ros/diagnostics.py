"""Diagnostics on /diagnostics: every rejected input is counted and published with its reason."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from youbot_ros import qos, topics


class DiagnosticCounter:
    """Publishes one DiagnosticStatus per event, with a running count per kind."""

    def __init__(self, node: Node, name: str) -> None:
        self.node = node
        self.name = f"{node.get_name()}: {name}"
        self.counts: dict[str, int] = {}
        self.pub = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.STREAM)

    def publish(self, stamp: Time, level: bytes, message: str, **values: object) -> None:
        """One DiagnosticArray with a single status."""
        status = DiagnosticStatus(level=level, name=self.name, message=message, hardware_id="youbot")
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        arr = DiagnosticArray()
        arr.header.stamp = stamp
        arr.status = [status]
        self.pub.publish(arr)

    def reject(self, stamp: Time, reason: str, kind: str = "rejected", **values: object) -> None:
        """Count and publish a dropped input (WARN, with ``values`` as further key/value pairs), and log it
        once per kind."""
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if self.counts[kind] == 1:
            self.node.get_logger().warning(reason)
        self.publish(stamp, DiagnosticStatus.WARN, reason, kind=kind, count=self.counts[kind], **values)
