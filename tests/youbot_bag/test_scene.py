"""The scene writer's parts against rosbags' (de)serializer: the TFMessage packer and the field reader.

What the scene holds in the bag of a real run, read back by two readers, is tests/youbot_description/test_scene.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from youbot_bag import scene
from youbot_bag.scene import TFPacker, joint_state_fields, pose_fields
from youbot_core.stamps import ns_to_stamp


def typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


# --- the packer and the field reader against rosbags' serializer ------------------------------------

def rosbags_tf(store, frames, stamp_ns, poses):
    t = store.types
    sec, nanosec = ns_to_stamp(stamp_ns)
    msg = t["tf2_msgs/msg/TFMessage"](transforms=[
        t["geometry_msgs/msg/TransformStamped"](
            header=t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                                            frame_id=parent),
            child_frame_id=child,
            transform=t["geometry_msgs/msg/Transform"](
                translation=t["geometry_msgs/msg/Vector3"](x=p[0], y=p[1], z=p[2]),
                rotation=t["geometry_msgs/msg/Quaternion"](x=p[3], y=p[4], z=p[5], w=p[6])))
        for (parent, child), p in zip(frames, poses)])
    return bytes(store.serialize_cdr(msg, "tf2_msgs/msg/TFMessage"))


@pytest.mark.parametrize("lengths", [(0, 0), (1, 2), (3, 4), (5, 7), (8, 9), (13, 2)])
def test_the_tf_packer_is_byte_for_byte_rosbags_serializer_for_every_padding(lengths):
    store = typestore()
    rng = np.random.default_rng(sum(lengths))
    frames = [("p" * lengths[0], "c" * lengths[1]), ("odom", "base_footprint"), ("x" * lengths[1], "y" * lengths[0])]
    poses = rng.normal(size=(3, 7))
    stamp = 1_234_567_890_123
    assert TFPacker(frames).pack(stamp, poses) == rosbags_tf(store, frames, stamp, poses)


def test_the_field_reader_equals_rosbags_on_both_byte_orders():
    store = typestore()
    t = store.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=3, nanosec=7), frame_id="odo")
    js = t["sensor_msgs/msg/JointState"](header=header, name=["a", "bb", "ccc"], position=np.array([1.0, -2.0, 0.5]),
                                         velocity=np.zeros(3), effort=np.zeros(0))
    pose = t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=3.0),
                                       orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.6, z=0.0, w=0.8))
    ps = t["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)
    odom = store.deserialize_cdr(store.serialize_cdr(t["nav_msgs/msg/Odometry"](
        header=header, child_frame_id="base_footprint_x",
        pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.arange(36.0)),
        twist=t["geometry_msgs/msg/TwistWithCovariance"](
            twist=t["geometry_msgs/msg/Twist"](linear=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                                               angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)),
            covariance=np.zeros(36))), "nav_msgs/msg/Odometry"), "nav_msgs/msg/Odometry")
    for little in (True, False):
        raw = bytes(store.serialize_cdr(js, "sensor_msgs/msg/JointState", little_endian=little))
        assert joint_state_fields(raw) == (3_000_000_007, ("a", "bb", "ccc"), (1.0, -2.0, 0.5))
        raw = bytes(store.serialize_cdr(ps, "geometry_msgs/msg/PoseStamped", little_endian=little))
        assert pose_fields(raw, odometry=False) == (3_000_000_007, "odo", "", (1.0, 2.0, 3.0, 0.0, 0.6, 0.0, 0.8))
        raw = bytes(store.serialize_cdr(odom, "nav_msgs/msg/Odometry", little_endian=little))
        assert pose_fields(raw, odometry=True) == (3_000_000_007, "odo", "base_footprint_x",
                                                   (1.0, 2.0, 3.0, 0.0, 0.6, 0.0, 0.8))


def test_names_are_decoded_again_when_the_names_change():
    store = typestore()
    t = store.types
    previous: list = []

    def raw(names):
        header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id="")
        msg = t["sensor_msgs/msg/JointState"](header=header, name=names, position=np.arange(float(len(names))),
                                              velocity=np.zeros(0), effort=np.zeros(0))
        return bytes(store.serialize_cdr(msg, "sensor_msgs/msg/JointState"))

    assert joint_state_fields(raw(["a", "b"]), previous)[1:] == (("a", "b"), (0.0, 1.0))
    assert joint_state_fields(raw(["a", "b"]), previous)[1:] == (("a", "b"), (0.0, 1.0))  # from the cache
    assert joint_state_fields(raw(["a", "c", "d"]), previous)[1:] == (("a", "c", "d"), (0.0, 1.0, 2.0))


def test_no_joint_state_no_scene():
    assert scene.scene_topics(scene.SceneInputs(), typestore()) == []
