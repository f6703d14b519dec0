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


#: The per-tick topics that a ``state`` selection leaves out: what the nodes derive from the plant's state
#: every tick (the odometry, the reference, the commands, X_err). The plant's own per-tick state (/clock,
#: /joint_states, the ground truth, the cube) and every topic that is not per-tick stay.
DERIVED_PER_TICK = tuple(topics.spec(name).path for name in (topics.ODOM, topics.REFERENCE, topics.ARM_COMMAND,
                                                              topics.CMD_VEL, topics.EE_ERROR))
#: The named selection of :func:`selected`.
STATE = "state"


def selected(recorded: Sequence[tuple[str, str]], selection: str) -> tuple[tuple[str, str], ...]:
    """The part of ``recorded`` a selection keeps (``record_topics``, ``youbot-launch --record-topics``): ''
    everything; ``state`` all but :data:`DERIVED_PER_TICK`; else a comma-separated list of topic paths,
    each one that ``recorded`` has. /joint_states is always kept: the plant's start waits for the recorder
    among its subscribers, so the state's first tick is never left unrecorded.

    >>> [p for p, _ in selected(RECORDED_TOPICS, "state")][:6]
    ['/clock', '/joint_states', '/ground_truth/odom', '/cube/pose', '/plant/result', '/task/config']
    >>> len(RECORDED_TOPICS) - len(selected(RECORDED_TOPICS, "state"))
    5
    >>> [p for p, _ in selected(RECORDED_TOPICS, "/clock, /ee_error")]
    ['/clock', '/joint_states', '/ee_error']
    >>> selected(RECORDED_TOPICS, "/clock,/odometry")
    Traceback (most recent call last):
    ...
    youbot_core.errors.InputError: record_topics: '/odometry' is not a recorded topic (give 'state', or paths of: /clock, /joint_states, /ground_truth/odom, /cube/pose, /plant/result, /task/config, /odom, /reference/plan, /reference/path, /reference/current, /arm/command, /cmd_vel, /ee_error, /diagnostics, /lift/y1, /lift/yn1, /lift/y2, /lift/yn2, /lift/pump, /lift/b2, /lift/a1, /lift/state, /lift/joint_states, /lift/pressures)
    """
    from youbot_core.errors import InputError

    text = selection.strip()
    if not text:
        return tuple(recorded)
    if text == STATE:
        return tuple(t for t in recorded if t[0] not in DERIVED_PER_TICK)
    wanted = {p.strip() for p in text.split(",") if p.strip()}
    paths = [p for p, _ in recorded]
    for path in sorted(wanted - set(paths)):
        raise InputError(f"record_topics: {path!r} is not a recorded topic (give {STATE!r}, or paths of: "
                         f"{', '.join(paths)})")
    return tuple(t for t in recorded if t[0] in wanted or t[0] == JOINT_STATES_PATH)
