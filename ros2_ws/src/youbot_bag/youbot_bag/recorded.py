"""What the recorder records: (topic, type) pairs, derived from the declared graph (youbot_ros.topics and
the workcell's layer): every topic its nodes publish.

``youbot_bringup.graph`` takes them from here (the launcher, the launch file and the split launch
use them under its name), so the recorder needs nothing of the launch package.
"""

from __future__ import annotations

from collections.abc import Sequence

from youbot_cell.layer import declared
from youbot_ros import topics


def _paths(found: Sequence[topics.Topic]) -> tuple[tuple[str, str], ...]:
    return tuple((t.path, t.msgtype) for t in found)


#: (topic, type) of everything recorded: what the graph's nodes publish ...
RECORDED_TOPICS: tuple[tuple[str, str], ...] = _paths(declared().published())
ROBOT_TOPICS = tuple(t for t in RECORDED_TOPICS if t in _paths(topics.ROBOT_TOPICS))
LIFT_TOPICS = tuple(t for t in RECORDED_TOPICS if t in _paths(topics.LIFT_TOPICS))  #: the lift's own signals
#: ... and in a workcell, these too (the recorder adds them when cell.enabled).
CELL_TOPICS: tuple[tuple[str, str], ...] = tuple(t for t in _paths(declared(cell=True).published())
                                                 if t not in RECORDED_TOPICS)

#: The topic the plant's first tick waits for subscribers on, as recorded.
JOINT_STATES_PATH = topics.spec(topics.JOINT_STATES).path


def on_link(recorded: Sequence[tuple[str, str]], *, cmd_vel_stamped: bool) -> tuple[tuple[str, str], ...]:
    """``recorded`` with each graph topic's type on links that are stamped or not (``link.cmd_vel_stamped``:
    /cmd_vel a TwistStamped or a plain Twist, :meth:`youbot_ros.topics.Topic.type_on`).

    >>> dict(on_link(RECORDED_TOPICS, cmd_vel_stamped=False))["/cmd_vel"]
    'geometry_msgs/msg/Twist'
    """
    return tuple((path, topics.spec(path).type_on(cmd_vel_stamped)) for path, _ in recorded)
