"""The graph's interfaces before issue 32, so that bags recorded with them still read.

What changed (old -> new; the README's "Interface changes" lists the same):

- ``/joint_states``: the gripper state as a revolute joint ``gripper``, 0 open and 1 closed -> the two
  prismatic fingers ``gripper_finger_joint_l``/``_r`` in metres (``youbot_core.model.FINGER_JOINT_NAMES``).

The analysis (``youbot_analysis.signals``) and the scene writer read both.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from youbot_core.model import FINGER_JOINT_NAMES, finger_opening, gripper_state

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
