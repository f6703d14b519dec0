"""Read a recorded graph bag back with both readers, and turn it into youbot_core arrays.

Both ``rosbags.highlevel.AnyReader`` and ``mcap.reader`` (with the ``mcap_ros2``
decoder) yield messages with the same attribute names, so one extractor serves both:
what the tests assert holds for the bag as any rosbag2/MCAP tool sees it.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from youbot_core.model import continuous_heading
from youbot_core.se3 import quaternion_to_rotation, yaw_of
from youbot_core.stamps import stamp_to_ns
from youbot_core.model import ARM_JOINT_NAMES, FINGER_JOINT_NAMES, WHEEL_JOINT_NAMES, gripper_state

#: topic -> [(log time ns, decoded message)], in file order.
Messages = dict[str, list[tuple[int, object]]]


def read_anyreader(bag: Path) -> tuple[Messages, dict[str, int]]:
    """Messages per topic, and the per-connection message count from metadata.yaml."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    out: Messages = defaultdict(list)
    with AnyReader([Path(bag)], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        for conn, ts, raw in reader.messages():
            out[conn.topic].append((ts, reader.deserialize(raw, conn.msgtype)))
    return out, counts


def read_mcap(bag: Path) -> tuple[Messages, dict[str, int]]:
    """Messages per topic from the .mcap file itself, and the counts from its summary section."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    (path,) = Path(bag).glob("*.mcap")
    out: Messages = defaultdict(list)
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = summary.channels
        counts = {channels[cid].topic: n for cid, n in summary.statistics.channel_message_counts.items()}
        for _schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            out[channel.topic].append((message.log_time, decoded))
    return out, counts


READERS = {"anyreader": read_anyreader, "mcap": read_mcap}


def stamp_ns(msg: object) -> int:
    """Header stamp (or Clock) of a decoded message, in integer ns."""
    t = msg.clock if hasattr(msg, "clock") else msg.header.stamp
    return stamp_to_ns(t.sec, t.nanosec)


def recorded_trajectory(msgs: Messages) -> NDArray[np.float64]:
    """(N, 13) rows φ, x, y, θ1..θ5, w1..w4, gripper (scene 6's format) from /ground_truth/odom + /joint_states
    (the gripper state 0/1 of the fingers' openings, m)."""
    joints = [m for _, m in msgs["/joint_states"]]
    truth = [m for _, m in msgs["/ground_truth/odom"]]
    assert len(joints) == len(truth)
    rows = np.empty((len(joints), 13))
    for i, (js, gt) in enumerate(zip(joints, truth)):
        assert stamp_ns(js) == stamp_ns(gt)
        names = list(js.name)
        rows[i, 3:12] = [js.position[names.index(n)] for n in (*ARM_JOINT_NAMES, *WHEEL_JOINT_NAMES)]
        rows[i, 12] = gripper_state(np.mean([js.position[names.index(n)] for n in FINGER_JOINT_NAMES]))
        o, p = gt.pose.pose.orientation, gt.pose.pose.position
        rows[i, 0] = yaw_of(quaternion_to_rotation(np.array([o.x, o.y, o.z, o.w])))
        rows[i, 1:3] = p.x, p.y
    rows[:, 0] = continuous_heading(rows[:, 0], start=rows[0, 0] if len(rows) else 0.0)  # φ runs past ±π, as NextState's
    return rows


def recorded_xerr(msgs: Messages) -> NDArray[np.float64]:
    """(N−1, 6) X_err (ω, v) from /ee_error."""
    return np.array([[t.angular.x, t.angular.y, t.angular.z, t.linear.x, t.linear.y, t.linear.z]
                     for t in (m.twist for _, m in msgs["/ee_error"])])
