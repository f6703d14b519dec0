"""youbot_ros.raw_cdr: templates publish the exact CDR of the equivalent message on every per-tick type, and
readers read every message by name, in place when its layout is the template's, the slow way otherwise.

Oracles: ``serialize_message`` of the equivalent message object (every byte but padding, which Fast CDR
leaves uninitialised, and its trailing estimate bytes), and rosbags' CDR serialiser, an independent
implementation that zeroes padding and writes the exact length, so there the bytes are equal outright.
"""

from __future__ import annotations

import copy
import time

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from youbot_core.errors import InputError
from youbot_core.model import ARM_JOINT_NAMES, N_ARM
from youbot_core.se3 import planar_pose
from youbot_ros import qos, topics
from youbot_ros.cdr_layout import LayoutError, layout_of
from youbot_ros.convert import (
    ROBOT_JOINT_NAMES,
    arm_command,
    arm_command_fields,
    cmd_vel_fields,
    cmd_vel_msg,
    command_joint_state,
    odometry_fields,
    odometry_msg,
    pose_stamped,
    pose_stamped_fields,
    robot_joint_fields,
    robot_joint_state,
    rows_to_trajectory,
    tick_example,
    trajectory_fields,
    truth_msg,
    twist_stamped,
    twist_stamped_fields,
)
from youbot_ros.raw_cdr import CdrTemplate, RawPublisher, RawReader, field_at

RNG = np.random.default_rng(29)
N_JOINTS = len(ROBOT_JOINT_NAMES)  #: /joint_states: the arm, the wheels and the fingers
EDGE = np.array([np.nan, np.inf, -np.inf, -0.0, 0.0, 5e-324, 1.7976931348623157e308, -1e-300])
#: (sec, nanosec) stamps at the ends of their ranges: int32 sec, uint32 nanosec < 1e9.
EDGE_STAMPS = ((0, 0), (2**31 - 1, 999_999_999), (-2**31, 0), (-1, 999_999_999), (1_700_000_000, 1))


def _named(names, values=None) -> JointState:
    """A stamped vector of named values as the cell's status and the lift's cell I/O carry it."""
    return JointState(name=list(names), position=[0.0] * len(names) if values is None else list(values))


#: One example of every message a tick sends (today's builders: a TwistStamped /cmd_vel, a plain Twist
#: with ``link.cmd_vel_stamped: false``, the fingers in the arm's command), plus /clock, the lift's
#: pressures and Bool.
EXAMPLES = {
    "clock": Clock(),
    "joint_states": robot_joint_state(Time(), np.zeros(12), np.zeros(9), 0.0),
    "arm_command": arm_command(Time(), np.zeros(N_ARM), 0.0),
    "arm_velocity_command": command_joint_state(Time(), ARM_JOINT_NAMES, velocities=np.zeros(N_ARM)),
    "odom": odometry_msg(Time(), np.zeros(3), np.zeros(3)),
    "cube_pose": pose_stamped(Time(), planar_pose(0.0, 0.0, 0.0)),
    "cmd_vel": cmd_vel_msg(Time(), np.zeros(3)),
    "cmd_vel_plain": cmd_vel_msg(Time(), np.zeros(3), stamped=False),
    "ee_error": twist_stamped(Time(), np.zeros(6)),
    "reference": rows_to_trajectory(Time(), np.zeros((2, 13)), 0.01),
    "lift_pressures": Float64MultiArray(layout=MultiArrayLayout(dim=[MultiArrayDimension(label="p", size=3, stride=3)]),
                                        data=[0.0] * 3),
    "cell_status": _named(topics.CELL_STATUS_FIELDS),
    "lift_cell_io": _named(topics.LIFT_CELL_IO_FIELDS),
    "lift_ground_truth": _named(topics.LIFT_GROUND_TRUTH_FIELDS),
    "lift_signal": Bool(),
    "empty_joint_state": JointState(),
}


def _draw(dtype: np.dtype, n: int, edge: bool) -> np.ndarray:
    """``n`` random values of ``dtype``; with ``edge``, floats from :data:`EDGE` and ints at their limits."""
    dtype = np.dtype(dtype)
    if dtype.kind == "f":
        pool = EDGE if edge else RNG.normal(size=n) * 10.0 ** RNG.integers(-6, 7, size=n)
        return RNG.choice(pool, size=n).astype(dtype) if edge else pool.astype(dtype)
    if dtype.kind == "b":
        return RNG.integers(0, 2, size=n).astype(bool)
    info = np.iinfo(dtype)
    if edge:
        return RNG.choice(np.array([info.min, info.max, 0], dtype=dtype), size=n)
    return RNG.integers(info.min, info.max, size=n, endpoint=True, dtype=dtype)


def _set(msg, path: str, values: np.ndarray) -> None:
    """Write ``values`` into the message object's field at ``path`` (a leaf: a number or a numeric array)."""
    parent, _, name = path.rpartition(".")
    target = field_at(msg, parent) if parent else msg
    current = getattr(target, name)
    if isinstance(current, (bool, int, float)):
        setattr(target, name, type(current)(values[0].item()))
    else:
        setattr(target, name, values.tolist())


def _fill(template: CdrTemplate, edge: bool):
    """Random values (a stamp at the ends of its range with ``edge``) into the template and an equivalent
    message object; returns the message."""
    msg = copy.deepcopy(template.example)
    for path in template.layout.leaves:
        span = template.layout.values[path]
        values = _draw(np.dtype(span.dtype), span.count, edge)
        if template.stamp_path and path.startswith(template.stamp_path + "."):
            continue
        template.view(path)[:] = values
        _set(msg, path, values)
    if template.stamp_path:
        sec, nanosec = EDGE_STAMPS[RNG.integers(len(EDGE_STAMPS))] if edge else \
            (int(RNG.integers(-2**31, 2**31)), int(RNG.integers(0, 10**9)))
        template.set_stamp_ns(sec * 10**9 + nanosec)
        stamp = field_at(msg, template.stamp_path)
        stamp.sec, stamp.nanosec = sec, nanosec
    return msg


def _equal_but_padding(template: CdrTemplate, ours: bytes, reference: bytes) -> bool:
    mask = template.layout.meaningful
    return len(reference) >= len(ours) and np.array_equal(
        np.frombuffer(ours, np.uint8)[mask], np.frombuffer(reference, np.uint8, len(ours))[mask])


@pytest.fixture(scope="module")
def rosbags_store():
    from youbot_bag.typestore import typestore

    return typestore()


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_template_bytes_equal_serialize_message_for_random_and_edge_values(name: str, rosbags_store) -> None:
    template = CdrTemplate(EXAMPLES[name])
    for draw in range(40):
        msg = _fill(template, edge=draw % 3 == 0)
        ours, reference = template.payload(), serialize_message(msg)
        assert _equal_but_padding(template, ours, reference), (name, draw)
        # an independent serialiser (zeroed padding, exact length) agrees on every byte
        # (fed serialize_message's bytes cut to our length: rosbags refuses its trailing estimate bytes, and
        # fails to parse if the cut were short)
        clean = bytes(rosbags_store.serialize_cdr(
            rosbags_store.deserialize_cdr(reference[:len(ours)], template.msgtype), template.msgtype))
        assert ours == clean, (name, draw)
        # and the template reads its own bytes back as they were written
        sample = template.decode(ours)
        assert sample.fast
        for path in template.layout.leaves:
            np.testing.assert_array_equal(sample.values(path), template.view(path))


def test_a_template_is_laid_out_by_cdr_rules_not_by_hand() -> None:
    # JointState, 1 joint "a": stamp at payload 0..8, frame_id "" (len 1 + NUL) 8..13, pad to 16, name count
    # 16..20, "a" (len 2 + "a\0") 20..26, pad to 28, position count 28..32, float64 aligned to 8 -> 32: byte 36
    lay = layout_of(JointState(name=["a"], position=[1.0]))
    assert lay.values["position"].offset == 4 + 32
    # 2 joints "a", "bb": counts end at 40, already 8-aligned; float64 at payload 40 -> byte 44
    assert layout_of(JointState(name=["a", "bb"], position=[1.0, 2.0])).values["position"].offset == 4 + 40
    # an empty float64 sequence adds no alignment: velocity's count at payload 40, effort's at 44
    lay = layout_of(JointState(name=["a"], position=[1.0]))
    assert lay.values["velocity"].offset == 4 + 44 and lay.values["effort"].offset == 4 + 48
    assert len(lay.data) == 4 + 48
    # Odometry's pose (7 float64) and twist (6) are one view each, its covariances 36
    odom = CdrTemplate(EXAMPLES["odom"])
    assert odom.view("pose.pose").shape == (7,) and odom.view("twist.twist").shape == (6,)
    assert odom.view("pose.covariance").shape == (36,)
    assert all((s.offset - 4) % 8 == 0 for s in odom.layout.values.values() if s.dtype == "<f8")


def test_serialize_message_output_with_its_uninitialised_padding_is_still_read_in_place() -> None:
    template = CdrTemplate(EXAMPLES["joint_states"])
    msg = _fill(template, edge=False)
    sample = template.decode(serialize_message(msg))
    assert sample.fast
    assert sample.stamp_ns == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
    np.testing.assert_array_equal(sample.values("position"), np.asarray(msg.position))


@pytest.mark.parametrize("name", ["joint_states", "reference", "odom", "lift_pressures", "cell_status"])
def test_padding_is_ignored_and_any_change_of_a_layout_byte_leaves_the_fast_path(name: str) -> None:
    template = CdrTemplate(EXAMPLES[name])
    _fill(template, edge=False)
    ours = bytearray(template.payload())
    for start, end in template.layout.padding:  # padding is unspecified: whatever is there, read in place
        ours[start:end] = b"\xaa" * (end - start)
    assert template.decode(bytes(ours) + b"\x55" * 8).fast
    assert not template.layout.same_layout(bytes(ours[:-1]))
    with pytest.raises(InputError, match=f"are no {template.msgtype}"):
        template.decode(bytes(ours[:-9]))
    for offset, run in template.layout.signature:  # a name, a frame, a count, the header: one byte each
        for i in range(offset, offset + len(run)):
            changed = bytearray(ours)
            changed[i] ^= 0x01
            assert not template.layout.same_layout(bytes(changed)), (name, i)


def _by_name(msg: JointState, names, field: str) -> np.ndarray:
    index = {n: i for i, n in enumerate(msg.name)}
    return np.array([getattr(msg, field)[index[n]] for n in names])


def test_foreign_joint_orders_extra_joints_and_frames_are_decoded_the_slow_way_and_read_by_name() -> None:
    template = CdrTemplate(EXAMPLES["joint_states"])
    ours = list(ROBOT_JOINT_NAMES)
    reordered = JointState(name=ours[::-1], position=RNG.normal(size=N_JOINTS).tolist(), velocity=RNG.normal(size=N_JOINTS).tolist())
    extra = JointState(name=[*ours[:4], "lift_cylinder", *ours[4:]], position=RNG.normal(size=N_JOINTS + 1).tolist(),
                       velocity=RNG.normal(size=N_JOINTS + 1).tolist())
    framed = JointState(name=ours, position=RNG.normal(size=N_JOINTS).tolist(), velocity=RNG.normal(size=N_JOINTS).tolist())
    framed.header.frame_id = "base_link"
    for msg in (reordered, extra, framed):
        sample = template.decode(serialize_message(msg))
        assert not sample.fast
        for field in ("position", "velocity"):
            np.testing.assert_array_equal(sample.values(field), _by_name(msg, ours, field))
    # a joint of ours missing, or fewer values than names: a clear InputError, no values
    missing = JointState(name=ours[1:], position=[0.0] * (N_JOINTS - 1), velocity=[0.0] * (N_JOINTS - 1))
    with pytest.raises(InputError, match=r"missing \['arm_joint_1'\]"):
        template.decode(serialize_message(missing)).values("position")
    short = JointState(name=ours, position=[0.0] * N_JOINTS)
    with pytest.raises(InputError, match=f"0 values for {N_JOINTS} names"):
        template.decode(serialize_message(short)).values("velocity")


def test_big_endian_cdr_is_not_read_in_place(rosbags_store) -> None:
    template = CdrTemplate(EXAMPLES["ee_error"])
    msg = _fill(template, edge=False)
    rb = rosbags_store.deserialize_cdr(serialize_message(msg), template.msgtype)
    big = bytes(rosbags_store.serialize_cdr(rb, template.msgtype, little_endian=False))
    sample = template.decode(big)
    assert not sample.fast
    np.testing.assert_array_equal(sample.values("twist"), template.view("twist"))


def test_no_foreign_joint_state_is_ever_misread() -> None:
    """Random JointStates over a pool of names of the same lengths as ours (orders, subsets, extra joints,
    frames, lengths): every read equals the by-name oracle, in place or not; a message read in place has
    the template's names."""
    template = CdrTemplate(EXAMPLES["joint_states"])
    ours = list(ROBOT_JOINT_NAMES)
    pool = ours + ["arm_joint_6", "wheel_fx", "gripper_x", "lift_cylinder"]
    fast = slow = refused = 0
    for _ in range(400):
        n = int(RNG.integers(len(ours) - 1, len(pool) + 1))
        names = [str(s) for s in RNG.permutation(pool)[:n]] if RNG.random() < 0.7 else ours
        lengths = [len(names) if RNG.random() < 0.9 else int(RNG.integers(0, len(names) + 1)) for _ in range(2)]
        msg = JointState(name=names, position=RNG.normal(size=lengths[0]).tolist(),
                         velocity=RNG.normal(size=lengths[1]).tolist())
        msg.header.frame_id = "" if RNG.random() < 0.8 else "odom"
        sample = template.decode(serialize_message(msg))
        fast += sample.fast
        slow += not sample.fast
        if sample.fast:
            assert names == ours and msg.header.frame_id == "" and lengths == [N_JOINTS, N_JOINTS]
        for field, length in zip(("position", "velocity"), lengths):
            if set(ours) <= set(names) and length == len(names):
                np.testing.assert_array_equal(sample.values(field), _by_name(msg, ours, field))
            else:
                refused += 1
                with pytest.raises(InputError):
                    sample.values(field)
    assert fast and slow and refused  # the draw reached all three cases


def test_a_reference_reads_as_rows_in_place_and_from_a_foreign_joint_order() -> None:
    rows = RNG.normal(size=(2, 13))
    template = CdrTemplate(EXAMPLES["reference"])
    template.patch(10_000_000, **{f"points[{i}].positions": row for i, row in enumerate(rows)})
    sample = template.decode(template.payload())
    assert sample.fast
    np.testing.assert_array_equal(sample.stack("points[].positions"), rows)
    # another publisher: the 13 names reversed, three points
    theirs = rows_to_trajectory(Time(), np.vstack([rows, rows[:1]])[:, ::-1], 0.01)
    theirs.joint_names = theirs.joint_names[::-1]
    sample = template.decode(serialize_message(theirs))
    assert not sample.fast
    np.testing.assert_array_equal(sample.stack("points[].positions"), np.vstack([rows, rows[:1]]))


def test_a_template_refuses_what_it_does_not_carry() -> None:
    template = CdrTemplate(EXAMPLES["cmd_vel_plain"])
    with pytest.raises(LayoutError, match="no stamp"):
        template.set_stamp_ns(1)
    with pytest.raises(LayoutError, match="no numeric field 'header.stamp'"):
        template.view("header.stamp")
    with pytest.raises(LayoutError, match="geometry_msgs/msg/Twist has no stamp"):
        template.decode(template.payload()).stamp_ns


# --- on a real graph -------------------------------------------------------------------------------

@pytest.fixture
def events_executor(ros_context):
    from rclpy.experimental import EventsExecutor

    exe = EventsExecutor(context=ros_context)
    try:
        yield exe
    finally:  # its nodes go with it (the tests add theirs)
        nodes = list(exe.get_nodes())
        exe.shutdown()
        for node in nodes:
            node.destroy_node()


def _spin(exe, predicate, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not predicate():
        exe.spin_once(timeout_sec=0.01)
    return predicate()


def test_raw_publisher_and_reader_on_an_events_executor_with_standard_and_foreign_peers(
        ros_context, events_executor) -> None:
    from rclpy.node import Node

    plant, controller, other = (Node(n, context=ros_context) for n in ("plant_node", "controller_node", "foreign"))
    for node in (plant, controller, other):
        events_executor.add_node(node)
    example = EXAMPLES["joint_states"]
    pub = RawPublisher(plant, topics.JOINT_STATES, example)
    got = []
    reader = RawReader(controller, topics.JOINT_STATES, example,
                       lambda s: got.append((s.fast, s.stamp_ns, s.values("position").copy(), s.values("velocity").copy())))
    standard = []  # a node of anyone's: message objects, as the recorder and Foxglove see the topic
    other.create_subscription(JointState, topics.spec(topics.JOINT_STATES).name, standard.append, qos.STREAM)
    foreign = other.create_publisher(JointState, topics.spec(topics.JOINT_STATES).name, qos.STREAM)
    assert _spin(events_executor, lambda: pub.publisher.get_subscription_count() == 2
                 and foreign.get_subscription_count() == 2)

    sent = []
    for tick in range(5):
        q, w = RNG.normal(size=N_JOINTS), RNG.normal(size=N_JOINTS)
        pub.publish(tick * 10_000_000, position=q, velocity=w)
        sent.append((tick * 10_000_000, q, w))
    names = [*ROBOT_JOINT_NAMES[5:], "lift_cylinder", *ROBOT_JOINT_NAMES[:5]]  # another order, an extra joint
    theirs = JointState(name=names, position=RNG.normal(size=N_JOINTS + 1).tolist(), velocity=RNG.normal(size=N_JOINTS + 1).tolist())
    theirs.header.stamp.sec = 7
    foreign.publish(theirs)
    assert _spin(events_executor, lambda: len(got) == 6 and len(standard) == 6)

    ours = [g for g in got if g[0]]
    assert [g[1] for g in ours] == [s[0] for s in sent]
    for (_, _, q, w), (_, q_sent, w_sent) in zip(ours, sent):
        np.testing.assert_array_equal(q, q_sent)
        np.testing.assert_array_equal(w, w_sent)
    (_, stamp, q, w), = [g for g in got if not g[0]]
    assert stamp == 7 * 10**9
    np.testing.assert_array_equal(q, _by_name(theirs, ROBOT_JOINT_NAMES, "position"))
    np.testing.assert_array_equal(w, _by_name(theirs, ROBOT_JOINT_NAMES, "velocity"))
    assert (reader.fast, reader.slow) == (5, 1)
    # the standard subscriber got the message the raw bytes stand for
    received = [m for m in standard if list(m.name) == list(ROBOT_JOINT_NAMES)]
    for m, (ns, q_sent, w_sent) in zip(received, sent):
        expected = JointState(name=list(ROBOT_JOINT_NAMES), position=q_sent.tolist(), velocity=w_sent.tolist())
        expected.header.stamp = Time(sec=ns // 10**9, nanosec=ns % 10**9)
        assert m == deserialize_message(serialize_message(expected), JointState)


def test_a_raw_endpoint_refuses_a_template_of_another_type(ros_context) -> None:
    from rclpy.node import Node

    node = Node("typed", context=ros_context)
    try:
        with pytest.raises(LayoutError, match=f"/cmd_vel carries {topics.spec(topics.CMD_VEL).msgtype}, the "
                                              "template is a sensor_msgs/msg/JointState"):
            RawPublisher(node, topics.CMD_VEL, EXAMPLES["arm_command"])
        RawPublisher(node, topics.CMD_VEL, EXAMPLES["cmd_vel"])
    finally:
        node.destroy_node()


def test_bytes_that_are_no_message_are_dropped_and_counted_never_handed_on(ros_context, events_executor) -> None:
    from rclpy.node import Node

    node = Node("controller_node", context=ros_context)
    events_executor.add_node(node)
    got = []
    example = EXAMPLES["arm_command"]
    reader = RawReader(node, topics.ARM_COMMAND, example, got.append)
    sender = node.create_publisher(JointState, topics.spec(topics.ARM_COMMAND).name, qos.STREAM)
    good = CdrTemplate(example)
    assert _spin(events_executor, lambda: sender.get_subscription_count() == 1)
    sender.publish(good.payload()[:-12])  # cut short
    sender.publish(good.payload())
    assert _spin(events_executor, lambda: len(got) == 1)
    assert (reader.fast, reader.slow, reader.bad) == (1, 0, 1)


# --- the tick's path: what the nodes publish and read -------------------------------------------------

def _stamp(ns: int) -> Time:
    return Time(sec=ns // 10**9, nanosec=ns % 10**9)


def _tick_cases() -> dict:
    """Per tick topic: (template example, fields of random inputs, the message the builder makes of the same
    inputs), the nodes' two ways of writing one message."""
    q, speeds, gripper = RNG.normal(size=12), RNG.normal(size=9), float(RNG.random())
    twist3, twist6, T = RNG.normal(size=3), RNG.normal(size=6), planar_pose(*RNG.normal(size=3))
    rows, pv, tv = RNG.normal(size=(2, 13)), RNG.random(6), RNG.random(6)
    ns = int(RNG.integers(0, 2**40))
    return {
        "joint_states": (topics.JOINT_STATES, {}, robot_joint_fields(q, speeds, gripper),
                         robot_joint_state(_stamp(ns), q, speeds, gripper), ns),
        "ground_truth": (topics.GROUND_TRUTH, {}, odometry_fields(q[:3], twist3), truth_msg(_stamp(ns), q[:3], twist3), ns),
        "cube_pose": (topics.CUBE_POSE, {}, pose_stamped_fields(T), pose_stamped(_stamp(ns), T), ns),
        "clock": (topics.CLOCK, {}, {}, Clock(clock=_stamp(ns)), ns),
        "odom": (topics.ODOM, {}, odometry_fields(q[:3], twist3, pose_variance=pv, twist_variance=tv),
                 odometry_msg(_stamp(ns), q[:3], twist3, pose_variance=pv, twist_variance=tv), ns),
        "reference": (topics.REFERENCE, {"dt": 0.001}, trajectory_fields(rows),
                      rows_to_trajectory(_stamp(ns), rows, 0.001), ns),
        "arm_command": (topics.ARM_COMMAND, {}, arm_command_fields(speeds[:5], gripper),
                        arm_command(_stamp(ns), speeds[:5], gripper), ns),
        "cmd_vel": (topics.CMD_VEL, {}, cmd_vel_fields(twist3), cmd_vel_msg(_stamp(ns), twist3), ns),
        "cmd_vel_plain": (topics.CMD_VEL, {"stamped": False}, cmd_vel_fields(twist3, stamped=False),
                          cmd_vel_msg(_stamp(ns), twist3, stamped=False), None),
        "ee_error": (topics.EE_ERROR, {}, twist_stamped_fields(twist6), twist_stamped(_stamp(ns), twist6), ns),
    }


@pytest.mark.parametrize("case", sorted(_tick_cases()))
def test_the_bytes_a_node_patches_equal_serialize_message_of_the_message_its_builder_makes(case: str) -> None:
    """Each node publishes ``RawPublisher.publish(stamp, **X_fields(...))`` of the template
    ``tick_example(topic)``; the message-object path built ``X_msg(stamp, ...)``. Same inputs, same bytes."""
    for _ in range(20):
        topic, options, fields, msg, ns = _tick_cases()[case]
        template = CdrTemplate(tick_example(topic, **options))
        template.patch(ns, **fields)
        assert _equal_but_padding(template, template.payload(), serialize_message(msg)), case
        sample = template.decode(serialize_message(msg))  # and a message-object publisher's bytes read in place
        assert sample.fast


def test_every_tick_topic_of_a_recorded_graph_run_is_the_template_layout_and_canonical_cdr(tmp_path) -> None:
    """The whole graph in one process (the short task of tests/youbot_bringup), recorded: every message on every tick
    topic, as the recorder took the nodes' bytes, has its template's layout (read in place), is the CDR of
    the message it decodes to (serialize_message of it, padding aside), and decodes alike in rosbags."""
    import os

    from youbot_bag.reader import open_bag
    from youbot_bag.typestore import typestore
    from youbot_bringup.graph import LOCKSTEP, NODES
    from youbot_bringup.inprocess import run_graph
    from youbot_bringup.launcher import write_params
    from youbot_core.cli_args import ExitCode
    from youbot_core.sim_config import SimConfig
    from youbot_core.trajectory import servo_period

    from ..youbot_bringup.test_inprocess import short_task_config

    nodes = [n for n in NODES if n.name != "lift_node"]
    config = short_task_config(tmp_path / "short.yaml")
    params = write_params(config, tmp_path, k=None, mode=LOCKSTEP, result_file=tmp_path / "result.json", nodes=nodes)
    assert run_graph(params, tmp_path / "bag", nodes, timeout_s=120.0,
                     domain_id=int(os.environ["ROS_DOMAIN_ID"])) == ExitCode.OK
    dt = servo_period(SimConfig.from_file(config).control.k)  # the reference's point spacing
    templates = {topics.spec(t).path: CdrTemplate(tick_example(t, dt=dt)) for t in (
        topics.CLOCK, topics.JOINT_STATES, topics.GROUND_TRUTH, topics.CUBE_POSE, topics.ODOM, topics.REFERENCE,
        topics.ARM_COMMAND, topics.CMD_VEL, topics.EE_ERROR)}
    store, seen = typestore(), dict.fromkeys(templates, 0)
    with open_bag(tmp_path / "bag") as bag:
        for topic, _, raw in bag:
            template = templates.get(topic)
            if template is None:
                continue
            seen[topic] += 1
            raw = bytes(raw)
            assert template.layout.same_layout(raw), topic
            msg = deserialize_message(raw, template.msg_class)
            assert _equal_but_padding(template, raw, serialize_message(msg)), topic
            assert len(raw) == len(template.layout.data), topic  # the exact length, no trailing bytes
            theirs = store.deserialize_cdr(raw, template.msgtype)
            assert bytes(store.serialize_cdr(theirs, template.msgtype)) == raw, topic
    assert all(n > 100 for n in seen.values()), seen


def _odometry_node(ros_context):
    from youbot_core.sim_config import shipped_config
    from youbot_odom.odometry_node import OdometryNode
    from youbot_ros.overrides import overrides_for

    return OdometryNode(context=ros_context, parameter_overrides=overrides_for(
        shipped_config("default"), "odometry_node", {"use_sim_time": False}))


def test_a_foreign_joint_state_publisher_into_the_running_odometry_node_is_read_by_name_and_counted(
        ros_context, events_executor) -> None:
    """Our layout, then another publisher's (the joints reversed): the node's /odom follows WheelOdometry of
    the wheel angles by name both times; the foreign message went the slow way, counted on the reader and
    shown on /diagnostics as the OK status ``odometry_node: slow_path /joint_states`` with its count. One with
    an extra joint is read by name too, and then refused by the node's own rule (unknown joints: a WARN)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from rclpy.node import Node

    from youbot_core.mecanum import body_twist
    from youbot_core.odometry import WheelOdometry

    node = _odometry_node(ros_context)
    other = Node("foreign", context=ros_context)
    for n in (node, other):
        events_executor.add_node(n)
    odom, diags = [], []
    other.create_subscription(Odometry, topics.spec(topics.ODOM).name, odom.append, qos.STREAM)
    other.create_subscription(DiagnosticArray, topics.spec(topics.DIAGNOSTICS).name, diags.append, qos.STREAM)
    pub = other.create_publisher(JointState, topics.spec(topics.JOINT_STATES).name, qos.STREAM)
    assert _spin(events_executor, lambda: pub.get_subscription_count() >= 1
                 and node.pub.publisher.get_subscription_count() >= 1)
    q1, q2, w2 = RNG.normal(size=12), RNG.normal(size=12), RNG.normal(size=9)
    pub.publish(robot_joint_state(_stamp(10_000_000), q1, np.zeros(9), 0.0))
    assert _spin(events_executor, lambda: len(odom) == 1)
    ours = robot_joint_state(_stamp(20_000_000), q2, w2, 0.0)
    foreign = JointState(name=list(ours.name)[::-1], position=list(ours.position)[::-1],
                         velocity=list(ours.velocity)[::-1])
    foreign.header.stamp = _stamp(20_000_000)
    pub.publish(foreign)
    assert _spin(events_executor, lambda: len(odom) == 2)
    assert (node.js_in.fast, node.js_in.slow) == (1, 1)
    oracle = WheelOdometry(_initial_pose(), node.odometry.geom)
    oracle.update(q1[8:12])
    pose = oracle.update(q2[8:12])
    expected = odometry_fields(pose, body_twist(w2[5:9]))
    got = odom[1]
    np.testing.assert_allclose([got.pose.pose.position.x, got.pose.pose.position.y, got.pose.pose.position.z,
                                got.pose.pose.orientation.x, got.pose.pose.orientation.y,
                                got.pose.pose.orientation.z, got.pose.pose.orientation.w],
                               expected["pose.pose"], rtol=0, atol=1e-12)
    np.testing.assert_allclose([got.twist.twist.linear.x, got.twist.twist.linear.y, got.twist.twist.angular.z],
                               expected["twist.twist"][[0, 1, 5]], rtol=0, atol=1e-12)
    assert _spin(events_executor, lambda: any(s.name == "odometry_node: slow_path /joint_states"
                                              for d in diags for s in d.status))
    status = next(s for d in diags for s in d.status if s.name == "odometry_node: slow_path /joint_states")
    assert status.level == DiagnosticStatus.OK and {kv.key: kv.value for kv in status.values}["count"] == "1"
    extra = JointState(name=[*foreign.name, "lift_cylinder"], position=[*foreign.position, 0.3],
                       velocity=[*foreign.velocity, -0.2])
    extra.header.stamp = _stamp(30_000_000)
    pub.publish(extra)
    assert _spin(events_executor, lambda: node.js_in.slow == 2 and node.diag.counts.get("rejected") == 1)
    assert "unknown joints ['lift_cylinder']" in node.diag.statuses["rejected"].message and len(odom) == 2


def _initial_pose() -> list[float]:
    from youbot_core.sim_config import SimConfig, shipped_config

    return list(SimConfig.from_file(shipped_config("default")).task.initial_config[:3])
