"""QoS profiles of the graph, named once.

State and command topics are reliable and transient-local with a deep history, so a
node or the recorder that matches a publisher a little late during start-up still
receives every message from the first tick: in lockstep mode a lost message would
stall the loop, and the recorder must count exactly what was published.
"""

from __future__ import annotations

from dataclasses import dataclass

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from youbot_core.declared_params import param
from youbot_ros import topics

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


#: Reliable with every message kept (a subscriber that must take each one, however late: the lift's clock).
KEEP_ALL = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)

#: /tf as tf2's dynamic broadcaster offers it (robot_state_publisher): reliable, volatile, depth 100.
VOLATILE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)


def profile(kind: str, link: LinkConfig | None = None) -> QoSProfile:
    """The profile of a QoS kind of the declared graph (:mod:`youbot_ros.topics`); ``link``: the
    /joint_states link's configuration, for the LINK kind (default: a reliable stream)."""
    if kind == topics.LINK:
        return joint_states_qos(link if link is not None else LinkConfig())
    return {topics.STREAM: STREAM, topics.LATCHED: LATCHED, topics.KEEP_ALL: KEEP_ALL, topics.VOLATILE: VOLATILE}[kind]


@dataclass(frozen=True)
class LinkConfig:
    """How the graph's links travel, set on every node of a link together (and the recorder).

    /joint_states: best effort models a lossy sensor link (dropped states are not
    retransmitted); it is realtime-only, because lockstep waits for the state of every tick.
    The launcher sets it on the plant, odometry, controller and recorder together when
    ``plant_faults.state_drop_rate`` > 0, since a reliable subscriber never matches a
    best-effort publisher.

    /cmd_vel: TwistStamped, or a plain Twist for consumers that take only that (``cmd_vel_stamped``:
    false); the controller, the plant and the recorder must agree, since a subscription of one type
    never matches a publisher of the other.
    """

    joint_states_best_effort: bool = param(False, "publish/subscribe joint_states best effort (lossy link)")
    cmd_vel_stamped: bool = param(
        True,
        "cmd_vel as geometry_msgs/TwistStamped, stamped t_k (Jazzy's default); false: plain Twist for old "
        "consumers (the plant then pairs each twist with the next arm command, in arrival order)",
    )


def joint_states_qos(link: LinkConfig) -> QoSProfile:
    """STREAM, or BEST_EFFORT for a lossy link."""
    return BEST_EFFORT if link.joint_states_best_effort else STREAM
