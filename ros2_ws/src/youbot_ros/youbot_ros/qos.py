"""QoS profiles of the graph, named once.

State and command topics are reliable and transient-local with a deep history, so a
node or the recorder that matches a publisher a little late during start-up still
receives every message from the first tick: in lockstep mode a lost message would
stall the loop, and the recorder must count exactly what was published.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Messages kept for late joiners (start-up discovery takes well under this many ticks).
STARTUP_HISTORY = 1000

#: Per-tick state, reference and command topics.
STREAM = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=STARTUP_HISTORY,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

#: Published once and kept for every later subscriber (the whole plan, the final result).
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

#: Sensor-style stream for fault injection: dropped messages are not retransmitted.
BEST_EFFORT = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)
