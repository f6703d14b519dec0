"""The graph's interfaces before issue 32, so that bags recorded with them still read.

What changed (old -> new; the README's "Interface changes" lists the same):

- ``/joint_states``: the gripper state as a revolute joint ``gripper``, 0 open and 1 closed -> the two
  prismatic fingers ``gripper_finger_joint_l``/``_r`` in metres (``youbot_core.model.FINGER_JOINT_NAMES``).
- ``/lift/<signal>``: std_msgs/Bool -> a stamped JointState of one named value (1.0 on, 0.0 off);
  ``/lift/state``: std_msgs/String -> a stamped JointState naming the mode; ``/lift/pressures``:
  std_msgs/Float64MultiArray -> a stamped JointState of ``lift_pa``, ``clamp_pa``, ``line_pa``. An old
  bag's lift messages have no stamp: their time is the recorder's log (receive) time.
- ``/gripper/command`` (0/1) -> the fingers in ``/arm/command``; ``/cmd_vel`` Twist -> TwistStamped.

The analysis (``youbot_analysis.signals``) and the scene writer read both.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from youbot_core.model import FINGER_JOINT_NAMES, finger_opening, gripper_state
from youbot_core.stamps import stamp_to_ns
from youbot_ros.topics import LIFT_PRESSURE_NAMES, LIFT_SIGNALS

#: The old /joint_states' gripper joint: the grasp state 0/1, no distance.
GRIPPER_JOINT = "gripper"


def gripper_column(index: Mapping[str, int], positions: NDArray[np.float64]) -> NDArray[np.float64]:
    """The capstone's gripper state (0/1) per row of /joint_states ``positions`` (rows, one column per name
    in ``index``): from the fingers' mean opening, or from an old bag's ``gripper`` joint; 0 (open) with neither.

    >>> gripper_column({"gripper_finger_joint_l": 0, "gripper_finger_joint_r": 1}, np.array([[0.0, 0.0], [0.0115, 0.0115]]))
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
