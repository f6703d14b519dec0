"""youbot-replay's verdict (youbot_analysis.replay_diff) on small bags written with rosbags' Writer.

The whole replay, a node started and fed, is tests/youbot_bringup/.
"""

from __future__ import annotations

from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from youbot_analysis.compare import DIFFERENT, IDENTICAL, SignalDiff
from youbot_analysis.replay_diff import compare_replay, first_divergence, own_status, recorded_outputs
from youbot_bag.bag_play import read_raw

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
OUTPUTS = ["/diagnostics", "/ee_error"]
DT_NS = 10_000_000


def ee_error(k: int, x: float) -> bytes:
    stamp = T["builtin_interfaces/msg/Time"](sec=0, nanosec=k * DT_NS)
    twist = T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=x, y=0.0, z=0.0),
                                         angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0))
    msg = T["geometry_msgs/msg/TwistStamped"](header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=""), twist=twist)
    return bytes(TS.serialize_cdr(msg, "geometry_msgs/msg/TwistStamped"))


def diagnostics(k: int, node: str, count: int) -> bytes:
    stamp = T["builtin_interfaces/msg/Time"](sec=0, nanosec=k * DT_NS)
    status = T["diagnostic_msgs/msg/DiagnosticStatus"](
        level=0, name=f"{node}: joint_limit", message="", hardware_id=node,
        values=[T["diagnostic_msgs/msg/KeyValue"](key="count", value=str(count))])
    msg = T["diagnostic_msgs/msg/DiagnosticArray"](header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=""),
                                                  status=[status])
    return bytes(TS.serialize_cdr(msg, "diagnostic_msgs/msg/DiagnosticArray"))


def write(path: Path, xs: list[float], *, plant_diagnostics: bool, with_messages: bool = True) -> Path:
    """/ee_error with linear.x = xs[k] at tick k, the controller's /diagnostics at each tick (and the plant's)."""
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        diag = writer.add_connection("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", typestore=TS)
        err = writer.add_connection("/ee_error", "geometry_msgs/msg/TwistStamped", typestore=TS)
        for k, x in enumerate(xs if with_messages else []):
            writer.write(err, k * DT_NS, ee_error(k, x))
            writer.write(diag, k * DT_NS, diagnostics(k, "controller_node", k))
            if plant_diagnostics:
                writer.write(diag, k * DT_NS, diagnostics(k, "plant_node", 7))
    return path


def test_only_the_nodes_own_diagnostics_are_the_recorded_outputs(tmp_path) -> None:
    recording = read_raw(write(tmp_path / "recording", [0.0, 0.1, 0.2], plant_diagnostics=True))
    out = recorded_outputs(recording, OUTPUTS, "controller_node")
    assert [own_status(m, "controller_node") for _, m in out.topics["/diagnostics"]] == [True] * 3
    assert len(out.topics["/ee_error"]) == 3
    assert not own_status(recording.deserialize(diagnostics(0, "plant_node", 1), "diagnostic_msgs/msg/DiagnosticArray"),
                          "controller_node")


def test_a_replay_of_the_same_outputs_is_identical(tmp_path) -> None:
    recording = read_raw(write(tmp_path / "recording", [0.0, 0.1, 0.2], plant_diagnostics=True))
    replayed = write(tmp_path / "replayed", [0.0, 0.1, 0.2], plant_diagnostics=False)
    identical, table, verdict = compare_replay(replayed, recording, OUTPUTS, "controller_node", 1e-9)
    assert identical and verdict == "IDENTICAL to the recording within --tol 1e-09 on /diagnostics, /ee_error"
    assert table.splitlines()[-1].startswith("overall: identical")


def test_a_different_output_names_its_first_diverging_signal_and_time(tmp_path) -> None:
    recording = read_raw(write(tmp_path / "recording", [0.0, 0.1, 0.2], plant_diagnostics=True))
    replayed = write(tmp_path / "replayed", [0.0, 0.1, 0.25], plant_diagnostics=False)
    identical, _, verdict = compare_replay(replayed, recording, OUTPUTS, "controller_node", 1e-9)
    # |0.25 - 0.2| at tick 2, t = 0.02 s
    assert not identical
    assert verdict == ("DIFFERENT: first divergence /ee_error twist.linear.x at 0.0200 s (max |a-b| 0.05); "
                       "1 signals beyond --tol 1e-09 on /ee_error")
    identical, _, _ = compare_replay(replayed, recording, OUTPUTS, "controller_node", 0.06)
    assert identical  # within a tolerance above the difference


def test_a_node_that_published_nothing_differs_by_its_message_counts(tmp_path) -> None:
    recording = read_raw(write(tmp_path / "recording", [0.0, 0.1], plant_diagnostics=False))
    silent = write(tmp_path / "replayed", [], plant_diagnostics=False, with_messages=False)
    identical, table, verdict = compare_replay(silent, recording, OUTPUTS, "controller_node", 1e-9)
    assert not identical and "message counts differ: 0 vs 2" in verdict
    assert "overall: different" in table


def test_the_first_divergence_is_the_earliest_then_by_topic_and_signal() -> None:
    def diff(topic, signal, at, verdict=DIFFERENT):
        return SignalDiff(topic, signal, 1.0, at, verdict)

    diffs = [diff("/odom", "b", 0.5), diff("/cmd_vel", "z", 0.5), diff("/cmd_vel", "a", 0.5), diff("/a", "x", None),
             diff("/z", "x", 0.1, IDENTICAL)]
    assert (first_divergence(diffs).topic, first_divergence(diffs).signal) == ("/cmd_vel", "a")
    assert first_divergence([diff("/a", "x", None)]).topic == "/a" and first_divergence([]) is None
