"""B14 raw CDR: what the JointState hop costs as message objects and as raw CDR (youbot_ros.raw_cdr).

The message is /joint_states as the plant publishes it (10 joints: arm, wheels, gripper; positions and
velocities) and as the controller reads it (θ1..θ5, w1..w4 and the gripper). Two ways, timed in turns:

- ``message objects`` (shipped): ``convert.robot_joint_state(..., out=msg)`` then ``publish(msg)``;
  a normal subscription, ``convert.parse_robot_joint_state`` and ``robot_wheel_speeds``;
- ``raw CDR``: ``RawPublisher.publish(stamp_ns, position=q, velocity=w)`` (patch the template, publish
  the bytes); a ``RawReader`` (``raw=True``), the same arrays through ``Sample.values``.

Timed:

- **encode/decode alone** (no transport): builder + ``serialize_message`` against patch + bytes; and
  ``deserialize_message`` + parse against the layout check + ``numpy.frombuffer`` views;
- **the hop**: a publisher and a subscriber in one process on one EventsExecutor (spin_once), one message
  at a time, as the lockstep graph sends them: CPU of the process per message (publish, DDS on both
  sides, take, convert) and the wall time per message. Both ends are in this process, so the CPU is
  both sides' (``../shared/tools/rclpy_pingpong.py`` measures one side across two processes).
"""

from __future__ import annotations

import os
import resource
import time

import numpy as np

N_JOINTS = 10


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _ways():
    """(encode, decode) callables of each way and the bytes each decodes."""
    from builtin_interfaces.msg import Time
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState

    from youbot_ros.convert import ns_to_time, parse_robot_joint_state, robot_joint_state, robot_wheel_speeds
    from youbot_ros.raw_cdr import CdrTemplate

    rng = np.random.default_rng(14)
    config, speeds = rng.normal(size=12), rng.normal(size=9)
    msg = robot_joint_state(Time(), config, speeds, 1.0)
    template = CdrTemplate(msg)
    q, w = np.append(config[3:12], 1.0), np.append(speeds, 0.0)

    def encode_msg(ns: int) -> bytes:
        return serialize_message(robot_joint_state(ns_to_time(ns), config, speeds, 1.0, out=msg))

    def encode_raw(ns: int) -> bytes:
        template.patch(ns, position=q, velocity=w)
        return template.payload()

    def decode_msg(data: bytes):
        m = deserialize_message(data, JointState)
        arm, wheels, gripper = parse_robot_joint_state(m)
        return arm, wheels, gripper, robot_wheel_speeds(m)

    def decode_raw(data: bytes):
        s = template.decode(data)
        pos, vel = s.values("position"), s.values("velocity")
        return pos[:5], pos[5:9], float(pos[9]), vel[5:9], s.stamp_ns

    return {"message objects": (encode_msg, decode_msg), "raw CDR": (encode_raw, decode_raw)}


def codec_us(n: int, repeats: int) -> dict[str, dict[str, float]]:
    """Median CPU µs per message of encode and of decode, each way (the ways in turns in each repeat)."""
    ways = _ways()
    data = {w: ways[w][0](1) for w in ways}
    out: dict[str, dict[str, list[float]]] = {w: {"encode": [], "decode": []} for w in ways}
    for repeat in range(repeats + 1):  # the first round warms up, untimed
        for way, (encode, decode) in ways.items():
            t0 = time.process_time()
            for i in range(n):
                encode(i)
            t1 = time.process_time()
            for _ in range(n):
                decode(data[way])
            t2 = time.process_time()
            if repeat == 0:
                continue
            out[way]["encode"].append((t1 - t0) / n * 1e6)
            out[way]["decode"].append((t2 - t1) / n * 1e6)
    return {w: {k: float(np.median(v)) for k, v in d.items()} for w, d in out.items()}


def hop_us(n: int, repeats: int) -> dict[str, dict[str, float]]:
    """Median per message of the hop, each way: process CPU µs and wall µs."""
    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from youbot_ros import qos, topics
    from youbot_ros.convert import ns_to_time, parse_robot_joint_state, robot_joint_state, robot_wheel_speeds
    from youbot_ros.raw_cdr import RawPublisher, RawReader

    context = rclpy.context.Context()
    rclpy.init(context=context)
    exe = EventsExecutor(context=context)
    rng = np.random.default_rng(14)
    config, speeds = rng.normal(size=12), rng.normal(size=9)
    q, w = np.append(config[3:12], 1.0), np.append(speeds, 0.0)
    got = [0]
    try:
        nodes = {}
        for way in ("message objects", "raw CDR"):
            tag = "msg" if way == "message objects" else "raw"
            a, b = Node(f"b14_plant_{tag}", context=context), Node(f"b14_controller_{tag}", context=context)
            exe.add_node(a)
            exe.add_node(b)
            topic = f"b14_{tag}/{topics.JOINT_STATES}"
            msg = robot_joint_state(Time(), config, speeds, 1.0)
            if way == "message objects":
                pub = a.create_publisher(JointState, topic, qos.STREAM)

                def send(ns: int, pub=pub, msg=msg) -> None:
                    pub.publish(robot_joint_state(ns_to_time(ns), config, speeds, 1.0, out=msg))

                def on_msg(m: JointState) -> None:
                    parse_robot_joint_state(m)
                    robot_wheel_speeds(m)
                    got[0] += 1

                b.create_subscription(JointState, topic, on_msg, qos.STREAM)
                count = pub.get_subscription_count
            else:
                spec = topics.Topic(topic, topics.spec(topics.JOINT_STATES).msgtype, topics.STREAM)
                raw_pub = RawPublisher(a, spec, msg)

                def send(ns: int, raw_pub=raw_pub) -> None:
                    raw_pub.publish(ns, position=q, velocity=w)

                def on_sample(s) -> None:
                    pos, vel = s.values("position"), s.values("velocity")
                    pos[:5], pos[5:9], float(pos[9]), vel[5:9], s.stamp_ns  # noqa: B018 - what a node reads
                    got[0] += 1

                RawReader(b, spec, msg, on_sample)
                count = raw_pub.publisher.get_subscription_count
            deadline = time.monotonic() + 10
            while count() == 0 and time.monotonic() < deadline:
                exe.spin_once(timeout_sec=0.01)
            nodes[way] = send
        for _ in range(20):
            exe.spin_once(timeout_sec=0.01)
        out: dict[str, dict[str, list[float]]] = {w: {"cpu": [], "wall": []} for w in nodes}
        for repeat in range(repeats + 1):  # the first round warms up, untimed
            for way, send in nodes.items():
                got[0] = 0
                c0, t0 = _cpu(), time.perf_counter()
                for i in range(n):
                    send(i)
                    while got[0] <= i:
                        exe.spin_once(timeout_sec=1.0)
                c1, t1 = _cpu(), time.perf_counter()
                if repeat == 0:
                    continue
                out[way]["cpu"].append((c1 - c0) / n * 1e6)
                out[way]["wall"].append((t1 - t0) / n * 1e6)
        return {w: {k: float(np.median(v)) for k, v in d.items()} for w, d in out.items()}
    finally:
        for node in list(exe.get_nodes()):
            exe.remove_node(node)
            node.destroy_node()
        exe.shutdown()
        rclpy.shutdown(context=context)


def run(quick: bool = False) -> dict:
    load0 = os.getloadavg()[0]
    codec = codec_us(200 if quick else 5000, 1 if quick else 7)
    hop = hop_us(100 if quick else 2000, 1 if quick else 5)
    load1 = os.getloadavg()[0]
    m, r = "message objects", "raw CDR"
    codec_ratio = (codec[m]["encode"] + codec[m]["decode"]) / (codec[r]["encode"] + codec[r]["decode"])
    hop_share = hop[r]["cpu"] / hop[m]["cpu"]
    measured = (f"hop CPU per message {hop[m]['cpu']:.0f} us as message objects, {hop[r]['cpu']:.0f} us raw "
                f"({hop_share * 100:.0f}%); wall {hop[m]['wall']:.0f} vs {hop[r]['wall']:.0f} us; "
                f"encode {codec[m]['encode']:.1f} vs {codec[r]['encode']:.1f} us, decode {codec[m]['decode']:.1f} "
                f"vs {codec[r]['decode']:.1f} us ({codec_ratio:.1f}x); load average {load0:.1f} at the start, "
                f"{load1:.1f} at the end, on {os.cpu_count()} cores")
    return {
        "id": "B14",
        "what": f"/joint_states hop ({N_JOINTS} joints): message objects vs raw CDR (youbot_ros.raw_cdr), publish + "
                "take + convert on one EventsExecutor, and encode/decode alone; medians",
        "measured": measured,
        "hop_us": hop,
        "codec_us": codec,
        "target": "raw hop CPU <= 75% of message objects', encode + decode >= 3x faster",
        "met": hop_share <= 0.75 and codec_ratio >= 3.0,
        "notes": "CPU of the whole process (both ends of the hop are in it), medians of the per-repeat means; the "
                 "two ways take turns in every repeat",
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(quick=False), indent=1))
