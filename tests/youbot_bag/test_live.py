"""``youbot-launch --foxglove``: one real lockstep run (separate processes, recorded) served live to two real
WebSocket clients, one that reads and one that never reads; and that run's bag, read as the real tools
read it (rosbags' rosbag2 reader, what ``ros2 bag play`` takes: the same metadata.yaml fields).

The reading client speaks ``foxglove.sdk.v1`` with the ``websockets`` package (tests/youbot_bag/
foxglove_client.py), subscribes to /joint_states, /tf, the lift's topics and the scene's, and decodes
every payload with the schema the server advertised. What it got is compared with the bag at the
same stamps. The stalled client subscribes to every channel and never reads a byte: the run must be
the run without a viewer (graph == youbot-sim, every tick recorded), and the reader is told about it.
The run's lift has a stroke that is not the default one, which its bag and its live view must draw.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
import yaml

from youbot_bag.reader import open_bag
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.simulate import simulate
from youbot_core.stamps import stamp_to_ns
from youbot_description import scene as description
from youbot_ros import topics

from tests.youbot_bringup.bags import read_anyreader, recorded_trajectory
from tests.youbot_bringup.replay_helpers import ros_env

from .foxglove_client import FoxgloveClient, free_port, stalled_socket

LAUNCH = Path(sys.executable).with_name("youbot-launch")
#: The run's lift stroke (m): not LiftParams' default (0.5), still above the demo's 0.3 m working height.
STROKE_M = 0.42
WATCHED = ["/joint_states", "/tf", "/lift/state", "/lift/joint_states", "/tf_static", "/robot_description",
           "/lift/robot_description", "/lift/config", "/scene/markers", "/clock", "/ee_error"]
LATCHED = sorted(t.path for t in (*topics.GRAPH_TOPICS, *topics.SCENE_TOPICS) if t.qos == topics.LATCHED)


def watched(command: list[str], port: int, topics_: list[str], *, timeout_s: float,
            also=lambda reader: None) -> tuple[dict, FoxgloveClient]:
    """Run ``command --foxglove 127.0.0.1:PORT`` to its end, watched by a reading client subscribed to
    ``topics_`` (``also(client)`` once it has subscribed); its exit code, stdout and stderr, and the client."""
    proc = subprocess.Popen([*command, "--foxglove", f"127.0.0.1:{port}"], env=ros_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    out: dict = {}
    drained = threading.Thread(target=lambda: out.update(zip(("stdout", "stderr"),
                                                             proc.communicate(timeout=timeout_s))))
    drained.start()
    client = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout_s=120)
    client.subscribe(topics_)
    also(client)
    drained.join()
    client.close()
    return {"code": proc.returncode, **out}, client


@pytest.fixture(scope="module")
def live_run(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("live")
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc["lift_node"]["ros__parameters"]["stroke_m"] = STROKE_M
    config = base / "stroke.yaml"
    config.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    port = free_port()
    stalled = []
    out, reader = watched([str(LAUNCH), "--config", str(config), "--out", str(base / "run")], port, WATCHED,
                          timeout_s=600, also=lambda reader: stalled.append(stalled_socket(
                              "127.0.0.1", port, [c["id"] for c in reader.channels.values()])))
    stalled[0].close()
    run = base / "run"
    msgs, counts = read_anyreader(run / "bag")
    with open_bag(run / "bag") as bag:
        raw = {}
        for topic, t_ns, payload in bag:
            raw.setdefault(topic, []).append((t_ns, payload))
    return {**out, "reader": reader, "run": run, "msgs": msgs, "counts": counts, "raw": raw,
            "cfg": SimConfig.from_file(config), "port": port}


def test_the_launch_serves_on_loopback_and_succeeds(live_run) -> None:
    assert live_run["code"] == 0, live_run["stderr"]
    assert f"youbot-launch: live view on ws://127.0.0.1:{live_run['port']}" in live_run["stderr"]
    assert "warning" not in live_run["stderr"]  # loopback: nothing exposed
    assert live_run["reader"].info["capabilities"] == ["time"]  # no publishing, services or parameters


def test_the_client_receives_hundreds_of_each_watched_stream_and_decodes_them_with_the_advertised_schema(
        live_run) -> None:
    reader = live_run["reader"]
    got = reader.received.messages
    for topic in ("/joint_states", "/tf", "/lift/joint_states"):
        assert len(got.get(topic, [])) >= 100, (topic, len(got.get(topic, [])))
    # The lift's state is published on change: a run has about ten, the client must have them all.
    assert [(t, p) for t, p in got["/lift/state"]] == live_run["raw"]["/lift/state"]
    assert reader.channels["/tf"]["schemaName"] == "tf2_msgs/msg/TFMessage"
    assert "MSG: geometry_msgs/TransformStamped" in reader.channels["/tf"]["schema"]


def test_the_decoded_joint_states_and_lift_states_equal_the_bags_at_the_same_stamps(live_run) -> None:
    reader, msgs = live_run["reader"], live_run["msgs"]

    def by_stamp(items):
        return {stamp_to_ns(m.header.stamp.sec, m.header.stamp.nanosec): m for m in items}

    for topic in ("/joint_states", "/lift/joint_states"):
        bag = by_stamp(m for _, m in msgs[topic])
        live = by_stamp(reader.decode(topic, payload) for _, payload in reader.received.messages[topic])
        assert len(live) >= 100 and set(live) <= set(bag)
        for stamp, m in live.items():
            assert list(m.name) == list(bag[stamp].name)
            assert np.array_equal(m.position, bag[stamp].position) and np.array_equal(m.velocity, bag[stamp].velocity)
    # /lift/state: a stamped JointState whose one name is the mode (issue 32).
    states = [(stamp_to_ns(m.header.stamp.sec, m.header.stamp.nanosec), tuple(m.name)) for m in (reader.decode("/lift/state", p)
                                                     for _, p in reader.received.messages["/lift/state"])]
    assert states == [(stamp_to_ns(m.header.stamp.sec, m.header.stamp.nanosec), tuple(m.name)) for _, m in msgs["/lift/state"]] and len(states) >= 5


def transforms(items) -> dict[tuple[int, str], tuple]:
    """(stamp ns, child frame) -> (parent, translation, rotation) of every transform of TFMessages."""
    out = {}
    for m in items:
        for tr in m.transforms:
            t, r = tr.transform.translation, tr.transform.rotation
            out[stamp_to_ns(tr.header.stamp.sec, tr.header.stamp.nanosec), tr.child_frame_id] = (
                tr.header.frame_id, (t.x, t.y, t.z), (r.x, r.y, r.z, r.w))
    return out


def test_live_tf_equals_the_bags_tf_at_the_same_stamps_robot_cube_and_lift(live_run) -> None:
    """The scene's live counterpart: the same transforms as the bag's /tf (computed at close), exactly."""
    reader = live_run["reader"]
    live = transforms(reader.decode("/tf", p) for _, p in reader.received.messages["/tf"])
    bag = transforms(m for _, m in live_run["msgs"]["/tf"])
    assert len(live) >= 100 * 10 and set(live) <= set(bag)
    assert {live[k] for k in live} <= {bag[k] for k in live}
    assert all(live[k] == bag[k] for k in live)
    children = {child for _, child in live}
    assert {"base_footprint", "cube", "arm_link_5", "gripper_finger_l", "lift_platform", "lift_clamp_1"} <= children


def test_the_latched_scene_comes_live_as_the_bag_has_it(live_run) -> None:
    """/robot_description, the lift's, /tf_static and the markers: the bag's bytes (logged at the bag's start)."""
    got = live_run["reader"].received.messages
    for topic in ("/robot_description", "/lift/robot_description", "/tf_static", "/scene/markers", "/lift/config"):
        ((log_ns, payload),) = live_run["raw"][topic]
        assert (log_ns, payload) in got[topic], topic


def test_clock_is_the_servers_time_and_follows_sim_time(live_run) -> None:
    times = live_run["reader"].received.times
    clocks = [t for t, _ in live_run["raw"]["/clock"]]
    assert len(times) >= 10 and times == sorted(times)
    assert set(times) <= set(clocks) and times[-1] > clocks[len(clocks) // 2]  # sim time (from 0), to the end


def test_every_topic_the_shipped_layout_uses_is_served_and_its_paths_resolve(live_run) -> None:
    from tests.youbot_description.test_layout import message_paths, resolve

    reader = live_run["reader"]
    layout = json.loads(description.layout_path().read_text(encoding="utf-8"))
    (panel,) = [c for pid, c in layout["configById"].items() if pid.startswith("3D!")]
    used = {*panel["topics"], *(layer["topic"] for layer in panel["layers"].values() if "topic" in layer)}
    assert used <= set(reader.channels), sorted(used - set(reader.channels))
    for path in message_paths(layout):
        topic = max((t for t in reader.channels if path.startswith(t + ".")), key=len)
        payload = reader.received.messages[topic][-1][1] if topic in reader.received.messages else \
            live_run["raw"][topic][-1][1]
        assert isinstance(resolve(reader.decode(topic, payload), path[len(topic):]), (bool, int, float, str)), path


def test_a_client_that_never_reads_changes_nothing_and_the_others_are_told(live_run) -> None:
    """The stalled client (subscribed to everything) lost its messages, not the run's: the bag has every
    tick and equals youbot-sim's run (the run without a viewer); the reader was told who was dropped."""
    msgs, counts = live_run["msgs"], live_run["counts"]
    batch = simulate(live_run["cfg"])
    n = len(batch.plan.rows)
    assert len(msgs["/joint_states"]) == counts["/joint_states"] == n and len(msgs["/ee_error"]) == n - 1
    np.testing.assert_allclose(recorded_trajectory(msgs), batch.scene6_rows, rtol=0, atol=1e-9)
    statuses = [s["message"] for s in live_run["reader"].received.statuses]
    assert any("reads too slowly; the server drops its oldest messages" in s for s in statuses), statuses
    log = (live_run["run"] / "logs" / "recorder.log").read_text(encoding="utf-8")
    assert "reads too slowly" in log


# --- the bag, as ros2 bag play reads it -----------------------------------------------------------

def test_metadata_yaml_offers_each_topics_qos_latched_topics_transient_local(live_run) -> None:
    """Read back by rosbags' rosbag2 Reader (metadata.yaml v9, the fields ros2 bag play takes): every topic
    has its publishers' profile; the latched ones (/robot_description, /tf_static, /task/config, ...) are
    reliable transient-local depth 1, a late subscriber gets them on replay; the streams as the graph has them."""
    from rosbags.interfaces import QosDurability, QosHistory, QosReliability
    from rosbags.rosbag2 import Reader

    with Reader(live_run["run"] / "bag") as bag:
        offered = {c.topic: c.ext.offered_qos_profiles for c in bag.connections}
    assert set(offered) == set(live_run["counts"]) and all(len(p) == 1 for p in offered.values()), offered
    for topic, (q,) in offered.items():
        assert q.reliability == QosReliability.RELIABLE and q.history == QosHistory.KEEP_LAST, topic
        if topic in LATCHED:
            assert (q.durability, q.depth) == (QosDurability.TRANSIENT_LOCAL, 1), topic
        elif topic == "/tf":
            assert (q.durability, q.depth) == (QosDurability.VOLATILE, 100)
        else:
            assert (q.durability, q.depth) == (QosDurability.TRANSIENT_LOCAL, 1000), topic
    assert {"/robot_description", "/tf_static", "/task/config", "/lift/robot_description", "/lift/config"} <= \
        set(LATCHED) & set(offered)
    # The same file as plain YAML, as rosbag2's metadata_io parses it (v9: a list of profiles, string enums).
    info = yaml.safe_load((live_run["run"] / "bag" / "metadata.yaml").read_text(encoding="utf-8"))
    plain = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
             for t in info["rosbag2_bagfile_information"]["topics_with_message_count"]}
    assert set(plain) == set(offered)
    for topic in set(LATCHED) & set(plain):
        ((q,),) = [plain[topic]]
        assert (q["reliability"], q["durability"], q["history"], q["depth"]) == \
            ("reliable", "transient_local", "keep_last", 1), topic
    assert info["rosbag2_bagfile_information"]["version"] == 9


def test_metadata_yaml_has_the_true_start_and_duration_and_the_mcap_the_same(live_run) -> None:
    from mcap.reader import make_reader

    from youbot_bag.mcap_scan import offered_qos

    info = yaml.safe_load((live_run["run"] / "bag" / "metadata.yaml").read_text(encoding="utf-8"))
    meta = info["rosbag2_bagfile_information"]
    logs = [t for items in live_run["raw"].values() for t, _ in items]
    assert meta["starting_time"]["nanoseconds_since_epoch"] == min(logs) == 0  # lockstep: sim time from 0
    plan = live_run["cfg"].plan()
    assert meta["duration"]["nanoseconds"] == max(logs) - min(logs) == round((len(plan.rows) - 1) * plan.dt * 1e9)
    assert meta["ros_distro"] == "jazzy"
    with (live_run["run"] / "bag" / "bag.mcap").open("rb") as f:
        reader = make_reader(f)
        channels = reader.get_summary().channels.values()
        record = next(m for m in reader.iter_metadata() if m.name == "rosbag2")
    assert all(offered_qos(c.metadata) for c in channels)
    assert yaml.safe_load(record.metadata["serialized_metadata"])["ros_distro"] == "jazzy"


# --- the lift as it ran -----------------------------------------------------------------------------

def test_the_bag_and_the_live_view_draw_the_lift_with_the_runs_stroke(live_run) -> None:
    from youbot_description.urdf import parse_urdf

    ((_, config),) = live_run["msgs"]["/lift/config"]
    assert json.loads(config.data)["stroke_m"] == STROKE_M
    ((_, urdf),) = live_run["msgs"]["/lift/robot_description"]
    cylinder = parse_urdf(urdf.data).joint("lift_cylinder")
    assert cylinder.upper == STROKE_M != parse_urdf(description.urdf_text("lift")).joint("lift_cylinder").upper
    reader = live_run["reader"]
    live = {reader.decode("/lift/robot_description", p).data for _, p in reader.received.messages["/lift/robot_description"]}
    assert live == {urdf.data}


# --- the same bag, played back and watched live -------------------------------------------------------

@pytest.fixture(scope="module")
def played_live(live_run) -> dict:
    """``youbot-bag-play --foxglove --rate 4 --clock`` of the run's bag, watched by a reading client."""
    play = Path(sys.executable).with_name("youbot-bag-play")
    out, client = watched([str(play), str(live_run["run"] / "bag"), "--rate", "4", "--clock", "100"], free_port(),
                          ["/joint_states", "/tf", "/lift/state", "/tf_static", "/robot_description", "/clock"],
                          timeout_s=300)
    return {**out, "client": client}


def test_bag_play_serves_the_bag_live_at_its_rate_tf_included_and_says_tf_is_not_played_over_dds(
        live_run, played_live) -> None:
    from youbot_bag.bag_play import type_installed

    assert played_live["code"] == 0, played_live["stderr"]
    client, raw = played_live["client"], live_run["raw"]
    got = client.received.messages
    for topic in ("/joint_states", "/tf"):
        live = got.get(topic, [])
        assert len(live) >= 100 and set(live) <= set(raw[topic]), topic  # the bag's bytes at the bag's log times
    assert [m for m in got["/lift/state"] if m in raw["/lift/state"]] == got["/lift/state"]
    ((static,),) = [raw["/tf_static"]]
    assert static in got["/tf_static"] and raw["/robot_description"][0] in got["/robot_description"]
    # Decoded with the advertised schema: the same transforms as the bag's at the same stamps.
    live_tf = transforms(client.decode("/tf", p) for _, p in got["/tf"])
    bag_tf = transforms(m for _, m in live_run["msgs"]["/tf"])
    assert live_tf and all(bag_tf[k] == v for k, v in live_tf.items())
    times, logs = client.received.times, {t for items in raw.values() for t, _ in items}
    assert len(times) >= 10 and times == sorted(times) and set(times) <= logs  # --clock: the recorded timeline
    if not type_installed("tf2_msgs/msg/TFMessage"):  # pip's ROS: one line says so
        (line,) = [ln for ln in played_live["stderr"].splitlines() if "not playing" in ln]
        assert "/tf, /tf_static over DDS" in line and "--foxglove serves them" in line


def test_the_analysis_and_its_animation_take_the_lift_as_it_ran_from_the_bag(live_run) -> None:
    """youbot-analyze reads /lift/config: the animation draws the lift from the run's parameters, not the defaults."""
    from lift_hydraulics.lift_params import LiftParams
    from youbot_analysis.bag import read_bag
    from youbot_analysis.signals import extract

    sig = extract(read_bag(live_run["run"] / "bag"))
    assert sig.lift_params is not None and sig.lift_params.stroke_m == STROKE_M != LiftParams().stroke_m
