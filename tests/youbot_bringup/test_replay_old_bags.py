"""youbot-replay of a bag recorded before issue 32, and the JSON topics of a real run against their schemas.

One short run is recorded (in process, 512 ticks); a copy of it is written in the interfaces the graph had
before issue 32 (youbot_bag.legacy's docstring lists them, tests/youbot_analysis/bagfixture.py writes the
same shapes): /joint_states with the 0/1 ``gripper`` joint, the arm's velocities alone on /arm/command and the
gripper's 0/1 on /gripper/command, a plain Twist /cmd_vel, and no offered QoS in metadata.yaml. Replaying
today's controller_node on the old copy must say IDENTICAL: the replay feeds the gripper as fingers and
compares the old outputs in today's form. The real run's /task/config and /plant/result must satisfy the
schemas the README links (youbot_ros.schemas); a doctored copy must not.
"""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from youbot_bag.legacy import GRIPPER_COMMAND, GRIPPER_JOINT
from youbot_bag.writer import BAG_VERSION
from youbot_core.model import ARM_JOINT_NAMES, FINGER_JOINT_NAMES, FINGER_TRAVEL, gripper_state
from youbot_ros import schemas

from ..youbot_bringup.bags import read_anyreader
from ..reliability.runs import short_run
from .replay_helpers import TS, cli, one_line_error, serialize, stamp

JS = "sensor_msgs/msg/JointState"


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("old")
    result = short_run(base / "run")
    assert result["code"] == 0 and result["result"]["success"]
    return {**result, "base": base, "old": write_old_copy(result["bag"], base / "old_bag")}


def old_joint_state(msg):
    """Today's /joint_states as the graph published it before issue 32: the fingers as one 0/1 ``gripper``."""
    names = list(msg.name)
    fingers = [names.index(n) for n in FINGER_JOINT_NAMES]
    body = [i for i in range(len(names)) if i not in fingers]
    closed = float(gripper_state(float(np.mean(np.asarray(msg.position)[fingers]))))
    return TS.types[JS](header=msg.header, name=[names[i] for i in body] + [GRIPPER_JOINT],
                        position=np.append(np.asarray(msg.position)[body], closed),
                        velocity=np.append(np.asarray(msg.velocity)[body], 0.0), effort=np.zeros(0))


def old_commands(msg):
    """Today's /arm/command as two old ones: the arm's velocities alone, the gripper's 0/1 on /gripper/command."""
    index = {n: i for i, n in enumerate(msg.name)}
    arm = TS.types[JS](header=msg.header, name=list(ARM_JOINT_NAMES), position=np.zeros(0),
                       velocity=np.asarray(msg.velocity)[[index[n] for n in ARM_JOINT_NAMES]], effort=np.zeros(0))
    closed = float(gripper_state(float(np.mean(np.asarray(msg.position)[[index[n] for n in FINGER_JOINT_NAMES]]))))
    gripper = TS.types[JS](header=msg.header, name=[GRIPPER_JOINT], position=np.array([closed]),
                           velocity=np.zeros(0), effort=np.zeros(0))
    return arm, gripper


def write_old_copy(bag: Path, out: Path) -> Path:
    """``bag`` (today's interfaces) rewritten in the interfaces before issue 32, its other messages' bytes kept."""
    with AnyReader([bag]) as reader, Writer(out, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as writer:
        types = {c.topic: c.msgtype for c in reader.connections}
        types["/cmd_vel"] = "geometry_msgs/msg/Twist"
        conns = {t: writer.add_connection(t, mt, typestore=TS) for t, mt in types.items()}  # no offered QoS: old
        conns[GRIPPER_COMMAND] = writer.add_connection(GRIPPER_COMMAND, JS, typestore=TS)
        for conn, t, raw in reader.messages():
            if conn.topic not in ("/joint_states", "/arm/command", "/cmd_vel"):
                writer.write(conns[conn.topic], t, raw)
                continue
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/joint_states":
                writer.write(conns[conn.topic], t, TS.serialize_cdr(old_joint_state(msg), JS))
            elif conn.topic == "/arm/command":
                arm, gripper = old_commands(msg)
                writer.write(conns[conn.topic], t, TS.serialize_cdr(arm, JS))
                writer.write(conns[GRIPPER_COMMAND], t, TS.serialize_cdr(gripper, JS))
            else:
                writer.write(conns[conn.topic], t, TS.serialize_cdr(msg.twist, "geometry_msgs/msg/Twist"))
    return out


def test_the_old_copy_has_the_old_interfaces(run) -> None:
    msgs, _ = read_anyreader(run["old"])
    assert GRIPPER_JOINT in msgs["/joint_states"][0][1].name
    assert list(msgs["/arm/command"][0][1].name) == list(ARM_JOINT_NAMES)
    assert len(msgs[GRIPPER_COMMAND]) == len(msgs["/arm/command"]) > 500
    assert msgs["/cmd_vel"][0][1].__msgtype__ == "geometry_msgs/msg/Twist"


def test_todays_controller_replays_an_old_bag_identically_in_todays_interfaces(run) -> None:
    out = run["base"] / "replay_controller"
    proc = cli("youbot-replay", run["old"], "--node", "controller_node", "--out", out, "--tol", 1e-9)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "youbot-replay: note: the bag was recorded before issue 32 (/joint_states has the 0/1 gripper joint; " \
           "/gripper/command)" in proc.stdout
    assert "youbot-replay: note: the bag's /cmd_vel is a plain Twist: the node runs with link.cmd_vel_stamped: false" \
           in proc.stdout
    assert "outputs /arm/command, /cmd_vel, /diagnostics, /ee_error" in proc.stdout
    assert "IDENTICAL to the recording within --tol 1e-09 on /arm/command, /cmd_vel, /diagnostics, /ee_error" \
           in proc.stdout
    # The replayed node's own output, read independently: today's arm command, fingers in metres, and as many as
    # the old recording had arm commands.
    ours, _ = read_anyreader(out / "bag")
    old, _ = read_anyreader(run["old"])
    assert len(ours["/arm/command"]) == len(old["/arm/command"])
    assert list(ours["/arm/command"][0][1].name) == [*ARM_JOINT_NAMES, *FINGER_JOINT_NAMES]
    fingers = np.array([m.position[-2:] for _, m in ours["/arm/command"]])
    closed = np.array([m.position[0] for _, m in old[GRIPPER_COMMAND]])
    assert set(closed) == {0.0, 1.0}
    assert np.array_equal(fingers[:, 0], FINGER_TRAVEL * (1.0 - closed))  # each finger open by its travel, or shut


def test_lift_node_on_an_old_bag_is_refused_up_front_in_one_line(tmp_path) -> None:
    """The old lift signals are unstamped Bools: nothing to convert them by, so the replay says so and exits 2."""
    from youbot_bag.bag_qos import graph_profile, to_bag_qos
    from youbot_core.sim_config import SimConfig

    bag = tmp_path / "old_lift"
    with Writer(bag, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {t: writer.add_connection(t, mt, typestore=TS, offered_qos_profiles=[to_bag_qos(graph_profile(t))])
                 for t, mt in (("/clock", "rosgraph_msgs/msg/Clock"), ("/task/config", "std_msgs/msg/String"),
                               ("/lift/y1", "std_msgs/msg/Bool"))}
        writer.write(conns["/task/config"], 0, serialize("std_msgs/msg/String", data=json.dumps(SimConfig().to_flat())))
        for t in range(0, 50_000_000, 10_000_000):
            writer.write(conns["/clock"], t, serialize("rosgraph_msgs/msg/Clock", clock=stamp(t)))
        writer.write(conns["/lift/y1"], 0, serialize("std_msgs/msg/Bool", data=False))
    proc = cli("youbot-replay", bag, "--node", "lift_node", "--out", tmp_path / "out")
    line = one_line_error(proc, "youbot-replay")
    assert "lift_node cannot be replayed on this bag: it was recorded before issue 32 (/lift/y1 std_msgs/msg/Bool)" \
        in line
    assert not (tmp_path / "out" / "logs").exists()  # refused before the node started


# --- the JSON topics of a real run ------------------------------------------------------------------
def test_a_real_runs_task_config_and_plant_result_satisfy_their_schemas(run) -> None:
    msgs, _ = read_anyreader(run["bag"])
    config = json.loads(msgs["/task/config"][0][1].data)
    result = json.loads(msgs["/plant/result"][0][1].data)
    for name, doc in ((schemas.TASK_CONFIG, config), (schemas.PLANT_RESULT, result)):
        jsonschema.validate(doc, schemas.load(name), cls=jsonschema.Draft202012Validator)
    with pytest.raises(jsonschema.ValidationError, match="'2' is not of type 'number'"):
        jsonschema.validate({**config, "control.kp": "2"}, schemas.load(schemas.TASK_CONFIG),
                            cls=jsonschema.Draft202012Validator)
    with pytest.raises(jsonschema.ValidationError, match="'ticks' is a required property"):
        jsonschema.validate({k: v for k, v in result.items() if k != "ticks"}, schemas.load(schemas.PLANT_RESULT),
                            cls=jsonschema.Draft202012Validator)
