"""The robot, the cube and the lift in the bag of a real default-task run, read back by two readers.

Every new topic (/robot_description, /lift/robot_description, /tf_static, /tf, /scene/markers) is
decoded from the bag by rosbags' AnyReader and by the ``mcap`` reader with ``mcap-ros2-support``'s
decoder, which reads the schemas embedded in the file (what Foxglove does). The transforms are
checked against ``youbot_core``: composing the bag's /tf_static and /tf from ``odom`` to
``end_effector`` at every tick gives ``end_effector_pose`` of the recorded configuration.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

from youbot_bag import scene
from youbot_core.model import end_effector_pose
from youbot_core.se3 import quaternion_to_rotation, rp_to_trans
from youbot_core.stamps import stamp_to_ns
from youbot_description import generate
from youbot_description import scene as description
from youbot_ros import topics

from tests.youbot_bringup.bags import recorded_trajectory

from .conftest import bag_messages

TOL = 1e-9
# The bag is the session's default graph run (tests/conftest.py), which tests/reliability/test_robot.py compares
# with a second run: one worker runs both (xdist group), one run.
pytestmark = pytest.mark.xdist_group("default_graph_run")
SCENE = [t.path for t in topics.SCENE_TOPICS]
LATCHED = [t.path for t in topics.SCENE_TOPICS if t.qos == topics.LATCHED]
ROBOT_CHILDREN = {"base_footprint", "base_footprint_truth", "cube", "gripper_finger_l", "gripper_finger_r",
                  *(f"arm_link_{i}" for i in range(1, 6)), *(f"{w}_link" for w in ("wheel_fl", "wheel_fr", "wheel_rr",
                                                                                  "wheel_rl"))}
LIFT_CHILDREN = {"lift_platform", *(f"lift_clamp_{i}" for i in range(1, 5))}


# --- the default run's bag ---------------------------------------------------------------------------

@pytest.fixture(scope="module", params=["anyreader", "mcap"])
def bag(request, default_bag):
    return bag_messages(default_bag["bag"], request.param)


def tf_tables(msgs) -> tuple[dict, list[tuple[int, dict]]]:
    """(static child -> (parent, T)), [(stamp, child -> (parent, T))] per /tf message."""
    def table(message):
        out = {}
        for tr in message.transforms:
            q, p = tr.transform.rotation, tr.transform.translation
            out[tr.child_frame_id] = (tr.header.frame_id, rp_to_trans(quaternion_to_rotation(
                np.array([q.x, q.y, q.z, q.w])), np.array([p.x, p.y, p.z])))
        return out

    ((_, static),) = msgs["/tf_static"]
    stamped = []
    for _, m in msgs["/tf"]:
        s = m.transforms[0].header.stamp
        assert all(tr.header.stamp == s for tr in m.transforms)
        stamped.append((stamp_to_ns(s.sec, s.nanosec), table(m)))
    return table(static), stamped


def chain(frame: str, root: str, *tables: dict) -> np.ndarray:
    """root -> frame, following parents through the tables."""
    T = np.eye(4)
    while frame != root:
        table = next(t for t in tables if frame in t)
        parent, T_pc = table[frame]
        T, frame = T_pc @ T, parent
    return T


def test_every_scene_topic_is_in_the_bag_with_its_count_in_the_index(default_bag, bag):
    msgs, counts = bag
    for topic in SCENE:
        assert len(msgs[topic]) >= 1 and counts[topic] == len(msgs[topic]), topic
    for topic in LATCHED:
        assert len(msgs[topic]) == 1, topic
    ticks = default_bag["result"]["ticks"]
    assert len(msgs["/joint_states"]) == ticks
    # lift_node publishes its joint states at 10 Hz of scan time while anything moves, 1 Hz idle.
    assert 1 <= len(msgs["/lift/joint_states"]) < ticks
    assert len(msgs["/tf"]) == ticks + len(msgs["/lift/joint_states"])  # one per state tick, one per lift state


def test_metadata_yaml_lists_the_scene_with_its_counts_and_robot_state_publishers_qos(default_bag, bag):
    _, counts = bag
    info = yaml.safe_load((default_bag["bag"] / "metadata.yaml").read_text(encoding="utf-8"))
    topics_meta = {t["topic_metadata"]["name"]: t for t in info["rosbag2_bagfile_information"]["topics_with_message_count"]}
    for topic in SCENE:
        meta = topics_meta[topic]
        assert meta["message_count"] == counts[topic]
        (qos,) = meta["topic_metadata"]["offered_qos_profiles"]
        assert qos["reliability"] == "reliable"
        if topic in LATCHED:
            assert (qos["durability"], qos["depth"]) == ("transient_local", 1), topic
        else:
            assert (qos["durability"], qos["depth"]) == ("volatile", scene.TF_DEPTH), topic
    assert info["rosbag2_bagfile_information"]["message_count"] == sum(t["message_count"] for t in topics_meta.values())


def test_the_descriptions_are_the_shipped_urdfs_and_latched_at_the_bag_start(bag):
    msgs, _ = bag
    start = min(t for items in msgs.values() for t, _ in items)
    assert msgs["/robot_description"] == [(start, msgs["/robot_description"][0][1])]
    assert msgs["/robot_description"][0][1].data == description.urdf_text("youbot")
    assert msgs["/lift/robot_description"][0][1].data == description.urdf_text("lift")
    for topic in LATCHED:
        assert msgs[topic][0][0] == start, topic


def test_tf_static_holds_every_fixed_joint_and_the_lift_station(bag):
    msgs, _ = bag
    static, _ = tf_tables(msgs)
    youbot = description.robot("youbot")
    assert {c: p for c, (p, _) in static.items()} == {
        **{j.child: j.parent for j in youbot.fixed_joints}, description.LIFT_ROOT: topics.ODOM_FRAME,
        topics.ODOM_FRAME: topics.WORLD_FRAME}  # world -> odom: the identity, the odometry starts at the truth
    np.testing.assert_array_equal(static[topics.ODOM_FRAME][1], np.eye(4))
    x, y, yaw = description.LIFT_STATION
    np.testing.assert_allclose(static[description.LIFT_ROOT][1][:3, 3], [x, y, 0.0], atol=TOL)
    assert math.atan2(static[description.LIFT_ROOT][1][1, 0], static[description.LIFT_ROOT][1][0, 0]) == pytest.approx(yaw)


def test_tf_at_every_tick_composes_to_youbot_cores_end_effector_pose(default_bag, bag):
    msgs, _ = bag
    static, stamped = tf_tables(msgs)
    robot = [(s, t) for s, t in stamped if "base_footprint" in t]
    lift = [(s, t) for s, t in stamped if "lift_platform" in t]
    assert len(robot) == default_bag["result"]["ticks"] and len(lift) == len(msgs["/lift/joint_states"])
    assert all(set(t) == ROBOT_CHILDREN for _, t in robot)
    assert all(set(t) == LIFT_CHILDREN for _, t in lift)
    rows = recorded_trajectory(msgs)  # (φ, x, y, θ1..5, w1..4, gripper) per tick, from /joint_states and truth
    stamps = [stamp_to_ns(m.header.stamp.sec, m.header.stamp.nanosec) for _, m in msgs["/joint_states"]]
    assert [s for s, _ in robot] == stamps
    worst = 0.0
    for row, (_, table) in zip(rows, robot):
        T = chain("end_effector", topics.ODOM_FRAME, table, static)
        worst = max(worst, float(np.max(np.abs(T - end_effector_pose(row)))))
    assert worst <= TOL


def test_the_cube_frame_follows_cube_pose_and_the_fingers_follow_the_gripper(bag):
    msgs, _ = bag
    static, stamped = tf_tables(msgs)
    robot = [t for _, t in stamped if "base_footprint" in t]
    for (_, pose), table in zip(msgs["/cube/pose"], robot):
        p = pose.pose.position
        np.testing.assert_allclose(chain("cube", topics.ODOM_FRAME, table, static)[:3, 3], [p.x, p.y, p.z], atol=TOL)
    gripper = recorded_trajectory(msgs)[:, 12]
    gaps = []
    for table in robot:
        e_inv = np.linalg.inv(chain("end_effector", "arm_link_5", table, static))
        left, right = (e_inv @ chain(f"gripper_finger_{s}", "arm_link_5", table, static) for s in ("l", "r"))
        gaps.append(left[1, 3] - right[1, 3])
    expected = 0.05 + 2 * generate.FINGER_TRAVEL * (1 - gripper)
    np.testing.assert_allclose(gaps, expected, atol=TOL)
    assert set(np.round(gripper)) == {0.0, 1.0}  # both branches seen: the run grasps and releases


def test_the_lift_platform_rides_the_cylinder_and_the_clamps_close_and_open(default_bag, bag):
    msgs, _ = bag
    _, stamped = tf_tables(msgs)
    lift = [t for _, t in stamped if "lift_platform" in t]
    heights = np.array([t["lift_platform"][1][2, 3] for t in lift])
    positions = np.array([m.position[list(m.name).index("lift_cylinder")] for _, m in msgs["/lift/joint_states"]])
    np.testing.assert_allclose(heights, positions + description.robot("lift").joint("lift_cylinder").xyz[2], atol=TOL)
    from youbot_core.sim_config import shipped_config

    lift_section = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))["lift_node"]["ros__parameters"]
    assert positions.max() == pytest.approx(lift_section["working_height_m"], abs=0.01)
    clamp = np.array([abs(t["lift_clamp_1"][1][1, 3]) for t in lift])
    travel = generate.LiftParams().clamp_travel_m
    open_y = generate.WORKPIECE_SIZE[1] / 2 + travel
    assert clamp.max() == pytest.approx(open_y, abs=TOL) and clamp.min() == pytest.approx(open_y - travel, abs=1e-6)
    assert clamp[0] == pytest.approx(open_y) and clamp[-1] == pytest.approx(open_y)  # open, closed, open again


def test_markers_show_the_cube_in_its_frame_its_start_and_goal_and_the_workpiece(default_bag, bag):
    msgs, _ = bag
    ((_, array),) = msgs["/scene/markers"]
    by_ns = {m.ns: m for m in array.markers}
    assert set(by_ns) == {"cube", "cube_start", "cube_goal", "workpiece"}
    cube = by_ns["cube"]
    assert (cube.header.frame_id, cube.frame_locked, cube.type) == (description.CUBE_FRAME, True, 1)
    assert (cube.scale.x, cube.scale.y, cube.scale.z) == (0.05, 0.05, 0.05)
    gx, gy, gyaw = default_bag["cfg"].task.cube_goal
    goal = by_ns["cube_goal"].pose
    assert (goal.position.x, goal.position.y, goal.position.z) == pytest.approx((gx, gy, 0.025))
    assert 2 * math.atan2(goal.orientation.z, goal.orientation.w) == pytest.approx(gyaw)
    first_cube = msgs["/cube/pose"][0][1].pose.position
    start = by_ns["cube_start"].pose.position
    assert (start.x, start.y, start.z) == (first_cube.x, first_cube.y, first_cube.z)
    assert by_ns["workpiece"].header.frame_id == "lift_platform"


def test_the_mcap_carries_complete_ros2msg_schemas_for_the_new_types(default_bag):
    from mcap.reader import make_reader

    (path,) = default_bag["bag"].glob("*.mcap")
    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
    schemas = {s.name: s for s in summary.schemas.values()}
    for name, deps in (("tf2_msgs/msg/TFMessage", 6), ("visualization_msgs/msg/MarkerArray", 12)):
        assert schemas[name].encoding == "ros2msg"
        assert schemas[name].data.decode().count("\nMSG: ") >= deps - 1, name


def test_a_recovered_bag_gets_the_scene_of_the_ticks_that_survived(default_bag, tmp_path):
    """youbot-bag-recover on a copy cut at 40 %: the scene at the file's end is gone and is recomputed."""
    import subprocess
    import sys
    from pathlib import Path

    (source,) = default_bag["bag"].glob("*.mcap")
    cut = tmp_path / "cut.mcap"
    data = source.read_bytes()
    cut.write_bytes(data[: int(len(data) * 0.4)])
    exe = Path(sys.executable).with_name("youbot-bag-recover")
    proc = subprocess.run([str(exe), str(cut), "--out", str(tmp_path / "recovered")], capture_output=True, text=True,
                          timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    msgs, counts = bag_messages(tmp_path / "recovered", "anyreader")
    states = len(msgs["/joint_states"])
    assert 0 < states < default_bag["result"]["ticks"]
    robot = [m for _, m in msgs["/tf"] if not any(t.child_frame_id == "lift_platform" for t in m.transforms)]
    assert len(robot) == len({*(scene_stamp(m) for _, m in msgs["/joint_states"]),
                              *(scene_stamp(m) for _, m in msgs["/ground_truth/odom"]),
                              *(scene_stamp(m) for _, m in msgs["/cube/pose"])})
    assert counts["/tf_static"] == counts["/robot_description"] == 1
    assert len(msgs["/tf"]) == len(robot) + len(msgs["/lift/joint_states"])


def scene_stamp(msg) -> int:
    return stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)


def test_every_path_the_foxglove_layout_plots_resolves_on_a_recorded_message(default_bag):
    from tests.youbot_description.test_layout import message_paths, resolve

    layout = json.loads(description.layout_path().read_text(encoding="utf-8"))
    msgs, _ = bag_messages(default_bag["bag"], "anyreader")
    paths = message_paths(layout)
    assert any("/ee_error" in p for p in paths) and any("/lift/state" in p for p in paths)
    for path in paths:
        topic = next(t for t in msgs if path.startswith(t + "."))
        value = resolve(msgs[topic][-1][1], path[len(topic):])
        assert isinstance(value, (bool, int, float, str)), path


# --- animation.gif from youbot-analyze on the same bag ----------------------------------------------

@pytest.fixture(scope="module")
def analysis(default_bag, tmp_path_factory):
    import subprocess
    import sys
    from pathlib import Path

    out = tmp_path_factory.mktemp("analysis") / "analysis"
    exe = Path(sys.executable).with_name("youbot-analyze")
    proc = subprocess.run([str(exe), str(default_bag["bag"]), "--out", str(out)], capture_output=True, text=True,
                          timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    return out, proc


def gold_centroid(frame) -> np.ndarray:
    """(column, row) centre of the cube's gold pixels in the top view (the upper part of the frame)."""
    rgb = np.asarray(frame.convert("RGB")).astype(int)
    band = rgb[: int(0.7 * len(rgb))]
    mask = (band[:, :, 0] > 200) & (band[:, :, 1] > 170) & (band[:, :, 1] < 235) & (band[:, :, 2] < 80)
    rows, cols = np.nonzero(mask)
    assert len(rows) > 0
    return np.array([cols.mean(), rows.mean()])


def test_youbot_analyze_writes_an_animation_of_at_least_10_frames_per_sim_second(default_bag, analysis):
    from PIL import Image

    out, proc = analysis
    gif = out / "animation.gif"
    assert f"animation {gif}" in proc.stdout
    sim_s = default_bag["result"]["sim_time_s"]
    with Image.open(gif) as im:
        assert im.n_frames >= 10 * sim_s
        assert im.info["duration"] == 100 and im.info["loop"] == 0  # plays at 10 frames per second: real time
    assert gif.stat().st_size < 5_000_000


def test_the_animation_moves_the_cube_from_its_start_to_its_goal(default_bag, analysis):
    """On the top view (equal axes) the cube's pixels travel in the direction of goal - start."""
    from PIL import Image

    out, _ = analysis
    with Image.open(out / "animation.gif") as im:
        first = gold_centroid(im)
        im.seek(im.n_frames - 1)
        last = gold_centroid(im)
    (x0, y0, _), (x1, y1, _) = default_bag["cfg"].task.cube_initial, default_bag["cfg"].task.cube_goal
    moved = last - first
    expected = np.array([x1 - x0, -(y1 - y0)])  # image rows grow downward
    cos = moved @ expected / (np.linalg.norm(moved) * np.linalg.norm(expected))
    assert cos > 0.99
