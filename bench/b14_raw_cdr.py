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
- **the hop across two processes** (as the graph's nodes are): this process sends and takes, an echo
  process (``python bench/b14_raw_cdr.py echo msg|raw``) takes, converts and sends back the same way,
  one message at a time as the lockstep graph sends them; EventsExecutor, spin_once. CPU of this side
  per message handled (one take and one publish, each with its conversion, as
  ``../shared/tools/rclpy_pingpong.py`` counts it) and the wall time per hop (half a round trip);
- **the hop inside one process**: both ends on one EventsExecutor; CPU of both per message. Fast DDS
  can hand the message over inside the process (its intra-process delivery), so the transport costs
  less than across processes; the figure is mostly the Python-side work.
"""

from __future__ import annotations

import os
import resource
import time
from collections.abc import Callable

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
    q, w = np.array(msg.position), np.array(msg.velocity)  # the layout the builder makes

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


WAYS = {"msg": "message objects", "raw": "raw CDR"}


def _endpoint(node, tag: str, send_topic: str | None, take_topic: str | None,
              on_take: Callable[[int], None]) -> Callable[[int], None]:
    """The plant's and the controller's ends of the hop on ``node``, the way ``tag`` ('msg', 'raw'):
    ``send(ns)`` publishes the joint state stamped ns on ``send_topic``; every message taken on
    ``take_topic`` is converted to the arrays the controller uses, then ``on_take(stamp_ns)`` is called."""
    from builtin_interfaces.msg import Time
    from sensor_msgs.msg import JointState

    from youbot_ros import qos, topics
    from youbot_ros.convert import (ns_to_time, parse_robot_joint_state, robot_joint_state, robot_wheel_speeds,
                                    time_to_ns)
    from youbot_ros.raw_cdr import RawPublisher, RawReader

    rng = np.random.default_rng(14)
    config, speeds = rng.normal(size=12), rng.normal(size=9)
    msg = robot_joint_state(Time(), config, speeds, 1.0)
    q, w = np.array(msg.position), np.array(msg.velocity)  # the layout the builder makes
    spec = lambda name: topics.Topic(name, topics.spec(topics.JOINT_STATES).msgtype, topics.STREAM)  # noqa: E731
    send = None
    if tag == "msg":
        if send_topic:
            pub = node.create_publisher(JointState, send_topic, qos.STREAM)

            def send(ns: int) -> None:
                pub.publish(robot_joint_state(ns_to_time(ns), config, speeds, 1.0, out=msg))

        def on_msg(m: JointState) -> None:
            parse_robot_joint_state(m)
            robot_wheel_speeds(m)
            on_take(time_to_ns(m.header.stamp))

        if take_topic:
            node.create_subscription(JointState, take_topic, on_msg, qos.STREAM)
    else:
        if send_topic:
            raw_pub = RawPublisher(node, spec(send_topic), msg)

            def send(ns: int) -> None:
                raw_pub.publish(ns, position=q, velocity=w)

        def on_sample(sample) -> None:
            pos, vel = sample.values("position"), sample.values("velocity")
            pos[:5], pos[5:9], float(pos[9]), vel[5:9]  # noqa: B018 - what the controller reads
            on_take(sample.stamp_ns)

        if take_topic:
            RawReader(node, spec(take_topic), msg, on_sample)
    return send


def _matched(node, exe, topic_count: int, timeout_s: float = 20.0) -> None:
    """Spin until each of the node's publishers and subscriptions has a peer (or the timeout: then raise)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        pubs = [p.get_subscription_count() for p in node.publishers if p.topic_name.startswith("/b14")]
        subs = [s.get_publisher_count() for s in node.subscriptions if s.topic_name.startswith("/b14")]
        if len(pubs) + len(subs) >= topic_count and all(pubs) and all(subs):
            return
        exe.spin_once(timeout_sec=0.02)
    raise RuntimeError(f"B14: {node.get_name()}'s endpoints found no peers in {timeout_s:g} s")


def hop_us(n: int, repeats: int) -> dict[str, dict[str, dict[str, float]]]:
    """Median per message of the hop, each way, as ``{"one process": ..., "two processes": ...}``:

    - one process: a plant end and a controller end on one EventsExecutor; CPU µs of both ends (publish,
      DDS, take, convert) and wall µs per message;
    - two processes: this process sends and takes, an echo process (``python b14_raw_cdr.py echo``) takes
      and sends back the same way; CPU µs of this side per message handled (one take + one publish, as
      ``../shared/tools/rclpy_pingpong.py``), and wall µs per hop (half a round trip).
    """
    import subprocess
    import sys

    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node

    context = rclpy.context.Context()
    rclpy.init(context=context)
    # one executor per kind of hop: a spin serves only the nodes of the hop timed
    executors = {where: EventsExecutor(context=context) for where in ("one process", "two processes")}
    got = [0]

    def on_take(_ns: int) -> None:
        got[0] += 1

    echoes = {tag: subprocess.Popen([sys.executable, __file__, "echo", tag], stdin=subprocess.PIPE)
              for tag in WAYS}
    try:
        sends = {}
        for tag in WAYS:
            plant, controller = Node(f"b14_plant_{tag}", context=context), Node(f"b14_controller_{tag}", context=context)
            remote = Node(f"b14_ping_{tag}", context=context)
            for node in (plant, controller):
                executors["one process"].add_node(node)
            executors["two processes"].add_node(remote)
            sends[("one process", tag)] = _endpoint(plant, tag, f"b14_{tag}/joint_states", None, on_take)
            _endpoint(controller, tag, None, f"b14_{tag}/joint_states", on_take)
            sends[("two processes", tag)] = _endpoint(remote, tag, f"b14_ping_{tag}", f"b14_pong_{tag}", on_take)
            _matched(plant, executors["one process"], 1)
            _matched(remote, executors["two processes"], 2)
        out: dict[tuple[str, str], dict[str, list[float]]] = {k: {"cpu": [], "wall": []} for k in sends}
        for repeat in range(repeats + 1):  # the first round warms up, untimed
            for key, send in sends.items():
                exe = executors[key[0]]
                got[0] = 0
                c0, t0 = _cpu(), time.perf_counter()
                for i in range(n):
                    send(i)
                    while got[0] <= i:
                        exe.spin_once(timeout_sec=1.0)
                c1, t1 = _cpu(), time.perf_counter()
                if repeat:
                    out[key]["cpu"].append((c1 - c0) / n * 1e6)
                    out[key]["wall"].append((t1 - t0) / n * 1e6 / (2 if key[0] == "two processes" else 1))
        result: dict[str, dict[str, dict[str, float]]] = {}
        for (where, tag), d in out.items():
            result.setdefault(where, {})[WAYS[tag]] = {k: float(np.median(v)) for k, v in d.items()}
        return result
    finally:
        for proc in echoes.values():
            proc.stdin.close()  # the echo stops when its stdin closes
        for proc in echoes.values():
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        for exe in executors.values():
            for node in list(exe.get_nodes()):
                exe.remove_node(node)
                node.destroy_node()
            exe.shutdown()
        rclpy.shutdown(context=context)


def echo(tag: str) -> int:
    """The far end of the two-process hop: take on b14_ping_<tag>, send back on b14_pong_<tag> with the
    stamp taken, the way ``tag``; until stdin closes."""
    import selectors
    import sys

    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node

    rclpy.init()
    node = Node(f"b14_echo_{tag}")
    exe = EventsExecutor()
    exe.add_node(node)
    send: list[Callable[[int], None]] = []
    send.append(_endpoint(node, tag, f"b14_pong_{tag}", f"b14_ping_{tag}", lambda ns: send[0](ns)))
    stdin = selectors.DefaultSelector()
    stdin.register(sys.stdin, selectors.EVENT_READ)
    try:
        while not stdin.select(timeout=0):  # readable: closed by the parent
            exe.spin_once(timeout_sec=0.05)
    finally:
        exe.shutdown()
        node.destroy_node()
        rclpy.shutdown()
    return 0


def run(quick: bool = False) -> dict:
    load0 = os.getloadavg()[0]
    codec = codec_us(100 if quick else 5000, 1 if quick else 7)
    hop = hop_us(50 if quick else 2000, 1 if quick else 5)
    load1 = os.getloadavg()[0]
    m, r = "message objects", "raw CDR"
    codec_ratio = (codec[m]["encode"] + codec[m]["decode"]) / (codec[r]["encode"] + codec[r]["decode"])
    one, two = hop["one process"], hop["two processes"]
    hop_share = two[r]["cpu"] / two[m]["cpu"]
    measured = (f"two processes: CPU per message handled (take + publish + convert) {two[m]['cpu']:.0f} us as "
                f"message objects, {two[r]['cpu']:.0f} us raw ({hop_share * 100:.0f}%), hop {two[m]['wall']:.0f} vs "
                f"{two[r]['wall']:.0f} us; one process (both ends): CPU {one[m]['cpu']:.0f} vs {one[r]['cpu']:.0f} us, "
                f"wall {one[m]['wall']:.0f} vs {one[r]['wall']:.0f} us; encode {codec[m]['encode']:.1f} vs {codec[r]['encode']:.1f} us, decode {codec[m]['decode']:.1f} "
                f"vs {codec[r]['decode']:.1f} us ({codec_ratio:.1f}x); load average {load0:.1f} at the start, "
                f"{load1:.1f} at the end, on {os.cpu_count()} cores")
    return {
        "id": "B14",
        "what": f"/joint_states hop ({N_JOINTS} joints): message objects vs raw CDR (youbot_ros.raw_cdr), publish + "
                "take + convert on one EventsExecutor, and encode/decode alone; medians",
        "measured": measured,
        "hop_us": hop,
        "codec_us": codec,
        "target": "raw CPU per message handled (two processes) <= 75% of message objects', encode + decode >= 3x "
                  "faster",
        "met": hop_share <= 0.75 and codec_ratio >= 3.0,
        "notes": "medians of the per-repeat means, the ways taking turns in every repeat. One process: Fast DDS "
                 "can deliver inside the process, so its hop is cheaper than the graph's, which crosses processes; "
                 "two processes: this side's CPU, the echo's is alike",
    }


if __name__ == "__main__":
    import json
    import sys

    if sys.argv[1:2] == ["echo"]:
        sys.exit(echo(sys.argv[2]))
    print(json.dumps(run(quick=False), indent=1))
