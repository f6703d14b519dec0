"""QoS as a bag stores it, and the QoS the graph uses on a topic.

rosbag2 keeps the publishers' QoS per topic (``offered_qos_profiles``, in ``metadata.yaml``
and in each MCAP channel's metadata), so ``ros2 bag play`` can publish a latched topic
transient-local again. ``youbot-bag-play`` and ``youbot-replay`` read it back (the reader's
:attr:`~youbot_bag.reader.Topic.offered_qos`). Our recorder stores the profile it subscribed with,
the graph's (:func:`graph_profile`), which its publishers offer (rosbags' YAML dump of the profiles
costs the close about 60 ms, benchmark B10); a bag that has none (recorded before it did) is
played with :func:`graph_profile` too.

>>> from youbot_ros import qos
>>> from_bag_qos(to_bag_qos(qos.LATCHED)) == qos.LATCHED
True
>>> is_latched(graph_profile("/task/config")), is_latched(graph_profile("/joint_states"))
(True, False)
"""

from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

from youbot_core.stamps import ns_to_stamp, stamp_to_ns
from youbot_ros import qos, topics

_REGISTERED = {t.path for t in (*topics.GRAPH_TOPICS, *topics.SCENE_TOPICS)}


def graph_profile(topic: str) -> QoSProfile:
    """The profile of ``topic``'s QoS kind in the registry (the graph's and the scene's topics); STREAM for a
    topic the registry does not know.

    >>> describe(graph_profile("/tf")), describe(graph_profile("/camera/image"))
    ('reliable, volatile, keep_last 100', 'reliable, transient_local, keep_last 1000')
    """
    return qos.profile(topics.spec(topic).qos) if topic in _REGISTERED else qos.STREAM


def is_latched(profile: QoSProfile) -> bool:
    """Transient-local with a history of one: the newest message is the state a late joiner gets."""
    return profile.durability == DurabilityPolicy.TRANSIENT_LOCAL and profile.depth == 1


def _bag_time(d: Duration) -> QosTime:
    return QosTime(*ns_to_stamp(d.nanoseconds))


def to_bag_qos(profile: QoSProfile) -> Qos:
    """An rclpy profile as rosbags writes it into ``offered_qos_profiles`` (the rmw enum values are shared)."""
    return Qos(
        QosHistory(int(profile.history)), profile.depth, QosReliability(int(profile.reliability)),
        QosDurability(int(profile.durability)), _bag_time(profile.deadline), _bag_time(profile.lifespan),
        QosLiveliness(int(profile.liveliness)), _bag_time(profile.liveliness_lease_duration),
        profile.avoid_ros_namespace_conventions,
    )


def from_bag_qos(q: Qos) -> QoSProfile:
    """The inverse of :func:`to_bag_qos`: a profile to publish with."""
    def duration(t: QosTime) -> Duration:
        return Duration(nanoseconds=stamp_to_ns(t.sec, t.nsec))

    return QoSProfile(
        history=HistoryPolicy(q.history.value), depth=q.depth, reliability=ReliabilityPolicy(q.reliability.value),
        durability=DurabilityPolicy(q.durability.value), deadline=duration(q.deadline),
        lifespan=duration(q.lifespan), liveliness=LivelinessPolicy(q.liveliness.value),
        liveliness_lease_duration=duration(q.liveliness_lease_duration),
        avoid_ros_namespace_conventions=q.avoid_ros_namespace_conventions,
    )


def describe(profile: QoSProfile) -> str:
    """'reliable, transient_local, keep_last 1', for messages.

    >>> describe(qos.STREAM)
    'reliable, transient_local, keep_last 1000'
    """
    history = profile.history.name.lower() + (f" {profile.depth}" if profile.history == HistoryPolicy.KEEP_LAST else "")
    return f"{profile.reliability.name.lower()}, {profile.durability.name.lower()}, {history}"
