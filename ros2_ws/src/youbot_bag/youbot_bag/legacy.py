"""The graph's interfaces before issue 32, so that bags recorded with them still read.

What changed (old -> new; the README's "Interface changes" lists the same):

- ``/joint_states``: the gripper state as a revolute joint ``gripper``, 0 open and 1 closed -> the two
  prismatic fingers ``gripper_finger_joint_l``/``_r`` in metres (``youbot_core.model.FINGER_JOINT_NAMES``).
- ``/lift/<signal>``: std_msgs/Bool -> a stamped JointState of one named value (1.0 on, 0.0 off);
  ``/lift/state``: std_msgs/String -> a stamped JointState naming the mode; ``/lift/pressures``:
  std_msgs/Float64MultiArray -> a stamped JointState of ``lift_pa``, ``clamp_pa``, ``line_pa``. An old
  bag's lift messages have no stamp: their time is the recorder's log (receive) time.
- ``/gripper/command`` (0/1) -> the fingers in ``/arm/command``; ``/cmd_vel`` Twist -> TwistStamped.

The analysis (``youbot_analysis.signals``) and the scene writer read both; youbot-replay feeds a node of
today an old bag's robot inputs through :func:`upgrade`, and compares its outputs with the recording's upgraded
ones.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from youbot_core.model import ARM_JOINT_NAMES, FINGER_JOINT_NAMES, finger_opening, gripper_state
from youbot_core.stamps import stamp_to_ns
from youbot_ros import topics
from youbot_ros.topics import LIFT_PRESSURE_NAMES, LIFT_SIGNALS, LIFT_TOPICS

JOINT_STATES, ARM_COMMAND = topics.spec(topics.JOINT_STATES).path, topics.spec(topics.ARM_COMMAND).path

#: The old /joint_states' gripper joint: the grasp state 0/1, no distance.
GRIPPER_JOINT = "gripper"


def gripper_column(index: Mapping[str, int], positions: NDArray[np.float64]) -> NDArray[np.float64]:
    """The capstone's gripper state (0/1) per row of /joint_states ``positions`` (rows, one column per name
    in ``index``): from the fingers' mean opening, or from an old bag's ``gripper`` joint; 0 (open) with neither.

    >>> fingers = {"gripper_finger_joint_l": 0, "gripper_finger_joint_r": 1}
    >>> gripper_column(fingers, np.array([[0.0, 0.0], [0.0115, 0.0115]]))
    array([1., 0.])
    >>> gripper_column({"gripper": 1}, np.array([[0.3, 1.0]]))
    array([1.])
    """
    positions = np.asarray(positions, dtype=float).reshape(len(positions), -1)
    fingers = [index[n] for n in FINGER_JOINT_NAMES if n in index]
    if fingers:
        return gripper_state(positions[:, fingers].mean(axis=1))
    if GRIPPER_JOINT in index:
        return positions[:, index[GRIPPER_JOINT]].astype(float)
    return np.zeros(len(positions))


def lift_time_ns(log_ns: int, msg: Any) -> int:
    """When a lift message happened: its header stamp, or an old bag's unstamped message's log time.

    >>> from types import SimpleNamespace as N
    >>> lift_time_ns(7, N(data=True)), lift_time_ns(7, N(header=N(stamp=N(sec=1, nanosec=5))))
    (7, 1000000005)
    """
    header = getattr(msg, "header", None)
    return log_ns if header is None else stamp_to_ns(header.stamp.sec, header.stamp.nanosec)


def lift_value(msg: Any) -> Any:
    """A lift signal's or state's value: a stamped message's one named value (a signal's 1/0 as a bool, the
    state's mode name), or an old Bool's / String's ``data``.

    >>> from types import SimpleNamespace as N
    >>> lift_value(N(name=["y1"], position=[1.0])), lift_value(N(name=["RAISING"], position=[8.0]))
    (True, 'RAISING')
    >>> lift_value(N(data=False))
    False
    """
    if not hasattr(msg, "name"):
        return msg.data
    (name,) = msg.name
    return bool(msg.position[0]) if name in LIFT_SIGNALS else str(name)


def lift_pressures(msg: Any) -> list[float]:
    """(lift, clamp, line) pressures (Pa) of a /lift/pressures message, stamped named values or an old array."""
    if not hasattr(msg, "name"):
        return [float(v) for v in msg.data]
    index = {n: i for i, n in enumerate(msg.name)}
    return [float(msg.position[index[n]]) for n in LIFT_PRESSURE_NAMES if n in index]


def with_fingers(positions: dict[str, NDArray[np.float64]]) -> dict[str, NDArray[np.float64]]:
    """Joint positions by name, with an old bag's ``gripper`` state (0/1) turned into the fingers' openings (m)
    when the fingers are not given themselves.

    >>> with_fingers({"gripper": np.array([1.0, 0.0])})["gripper_finger_joint_r"].tolist()
    [0.0, 0.0115]
    """
    if GRIPPER_JOINT not in positions or any(n in positions for n in FINGER_JOINT_NAMES):
        return positions
    out = {k: v for k, v in positions.items() if k != GRIPPER_JOINT}
    for name in FINGER_JOINT_NAMES:
        out[name] = finger_opening(positions[GRIPPER_JOINT])
    return out


# --- replaying an old bag (youbot-replay) --------------------------------------------------------
#: The topic an old graph carried the gripper command on (JointState ``gripper``, position 0/1).
GRIPPER_COMMAND = topics.OLD_GRIPPER_COMMAND


def old_interfaces(msgtypes: Mapping[str, str], joint_names: Sequence[str] = ()) -> list[str]:
    """What marks a bag as recorded before issue 32 (empty: none), from its topics' types and its first
    /joint_states' names.

    >>> old_interfaces({"/gripper/command": "sensor_msgs/msg/JointState", "/lift/y1": "std_msgs/msg/Bool"}, ["gripper"])
    ['/joint_states has the 0/1 gripper joint', '/gripper/command', '/lift/y1 std_msgs/msg/Bool']
    >>> old_interfaces({"/cmd_vel": "geometry_msgs/msg/TwistStamped", "/lift/y1": "sensor_msgs/msg/JointState"})
    []
    """
    out = [f"{JOINT_STATES} has the 0/1 gripper joint"] if GRIPPER_JOINT in joint_names else []
    out += [GRIPPER_COMMAND] if GRIPPER_COMMAND in msgtypes else []
    current = {t.path: t.msgtype for t in LIFT_TOPICS}
    out += [f"{t} {m}" for t, m in msgtypes.items() if t in current and m != current[t]]
    return out


def _as_fingers(values: Any, names: int, gripper: int, finger: float) -> NDArray[np.float64]:
    """A JointState field of ``names`` joints with the ``gripper`` joint's entry left out and ``finger`` appended
    for each finger; a field without one entry per name (an empty effort) as it is.

    >>> _as_fingers([1.0, 2.0, 0.0], 3, 2, 0.0115).tolist(), _as_fingers([], 3, 2, 0.0).tolist()
    ([1.0, 2.0, 0.0115, 0.0115], [])
    """
    values = np.asarray(values, dtype=float)
    if len(values) != names:
        return values
    return np.append(np.delete(values, gripper), [finger] * len(FINGER_JOINT_NAMES))


def upgrade(bag: Any) -> Any:
    """A :class:`youbot_bag.bag_play.RawBag` of a bag recorded before issue 32, its robot topics in today's
    interfaces, so a node of today can be fed it and its outputs compared with it:

    - /joint_states: the ``gripper`` joint (0/1) -> the fingers ``gripper_finger_joint_l``/``_r`` at
      :func:`youbot_core.model.finger_opening` (m), velocity 0, as the plant publishes them;
    - /arm/command (the arm's velocities) and /gripper/command (0/1) of one stamp -> one /arm/command of the
      arm's velocities and the fingers' position targets (m), NaN where not commanded
      (``youbot_ros.convert.arm_command``'s layout); /gripper/command is gone.

    A plain Twist /cmd_vel stays: today's controller publishes one with ``link.cmd_vel_stamped: false``
    (youbot-replay sets it). The lift's unstamped Bool/String/array topics are not converted (youbot-replay
    refuses lift_node on such a bag). Every other message keeps its bytes.
    """
    from dataclasses import replace

    from youbot_bag.bag_play import RawMessage

    ts, channels = bag.typestore, dict(bag.channels)
    js_type = "sensor_msgs/msg/JointState"

    def decode(m: Any) -> Any:
        return bag.deserialize(m.data, channels[m.topic].msgtype)

    gripper_at: dict[int, float] = {}  # /gripper/command by stamp (ns)
    if GRIPPER_COMMAND in channels:
        for m in bag.messages:
            if m.topic == GRIPPER_COMMAND:
                g = decode(m)
                gripper_at[stamp_to_ns(g.header.stamp.sec, g.header.stamp.nanosec)] = float(g.position[0])
    out = []
    last_gripper: float | None = None
    for m in bag.messages:
        if m.topic == GRIPPER_COMMAND:
            continue
        if m.topic == JOINT_STATES:
            msg = decode(m)
            names = list(msg.name)
            if GRIPPER_JOINT in names:
                i = names.index(GRIPPER_JOINT)
                opening = float(finger_opening(float(msg.position[i])))
                msg = ts.types[js_type](header=msg.header, name=[*names[:i], *names[i + 1:], *FINGER_JOINT_NAMES],
                                        position=_as_fingers(msg.position, len(names), i, opening),
                                        velocity=_as_fingers(msg.velocity, len(names), i, 0.0),
                                        effort=_as_fingers(msg.effort, len(names), i, 0.0))
                m = RawMessage(m.time_ns, m.topic, bytes(ts.serialize_cdr(msg, js_type)))
        elif m.topic == ARM_COMMAND and GRIPPER_COMMAND in channels:
            msg = decode(m)
            if not any(n in msg.name for n in FINGER_JOINT_NAMES):
                stamp_ns = stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)
                last_gripper = gripper_at.get(stamp_ns, last_gripper)
                index = {n: i for i, n in enumerate(msg.name)}
                speeds = np.asarray(msg.velocity, dtype=float)[[index[n] for n in ARM_JOINT_NAMES]]
                if last_gripper is None:  # no gripper command yet: the arm only, as today's parser takes it
                    names, velocity, position = list(ARM_JOINT_NAMES), speeds, np.zeros(0)
                else:
                    fingers = float(finger_opening(last_gripper))
                    names = [*ARM_JOINT_NAMES, *FINGER_JOINT_NAMES]
                    velocity = np.concatenate([speeds, np.full(len(FINGER_JOINT_NAMES), np.nan)])
                    position = np.concatenate([np.full(len(ARM_JOINT_NAMES), np.nan), [fingers, fingers]])
                msg = ts.types[js_type](header=msg.header, name=names, position=position, velocity=velocity,
                                        effort=np.zeros(0))
                m = RawMessage(m.time_ns, m.topic, bytes(ts.serialize_cdr(msg, js_type)))
        out.append(m)
    channels.pop(GRIPPER_COMMAND, None)
    return replace(bag, channels=channels, messages=out)
