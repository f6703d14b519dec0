"""Shared by the replay tests: the CLIs as subprocesses, a recorder process, small bags written in tmp_path."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Callable

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from youbot_bag.bag_qos import graph_profile, to_bag_qos
from youbot_bag.writer import BAG_VERSION
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.stamps import ns_to_stamp, stamp_to_ns

BIN = Path(sys.executable).parent
#: Guards against a hung process, not performance assertions.
GUARD_S = 300
TS = get_typestore(Stores.ROS2_JAZZY)


def ros_env() -> dict[str, str]:
    return dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"])


def cli(name: str, *args: object, timeout: float = GUARD_S) -> subprocess.CompletedProcess:
    """Run ``.venv/bin/<name> args`` to the end."""
    return subprocess.run([str(BIN / name), *map(str, args)], env=ros_env(), capture_output=True, text=True,
                          timeout=timeout, check=False)


def start(name: str, *args: object, env: dict[str, str] | None = None) -> subprocess.Popen:
    return subprocess.Popen([str(BIN / name), *map(str, args)], env=ros_env() if env is None else env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_line(proc: subprocess.Popen, text: str) -> str:
    """Read ``proc``'s stdout until a line contains ``text`` (the process must print it)."""
    for line in proc.stdout:
        if text in line:
            return line
    raise AssertionError(f"{proc.args[0]} ended without printing {text!r}: {proc.stderr.read()}")


#: How long a signalled CLI may take to end (a guard against a hang, not a performance figure).
STOP_GUARD_S = 60


def interrupt(proc: subprocess.Popen, sig: int = signal.SIGINT,
              spin_until: Callable[..., bool] | None = None) -> tuple[int, str, str]:
    """Send ``sig`` and wait for ``proc`` to end: its exit code, stdout and stderr.

    ``spin_until`` (the test's executor) keeps this process's subscribers spinning meanwhile, as a live
    graph's would: a reliable reader that nobody spins is not what the player meets in use. A process
    still alive after :data:`STOP_GUARD_S` fails the test with its Python and native stacks (py-spy),
    so that a hang says where it is, and is killed.
    """
    proc.send_signal(sig)
    if spin_until is not None:
        spin_until(lambda: proc.poll() is not None, timeout_s=STOP_GUARD_S)
    try:
        out, err = proc.communicate(timeout=STOP_GUARD_S if spin_until is None else 5)
    except subprocess.TimeoutExpired:
        stacks = py_spy_dump(proc.pid)
        proc.kill()
        out, err = proc.communicate()
        raise AssertionError(f"{Path(proc.args[0]).name} still running {STOP_GUARD_S} s after "
                             f"{signal.Signals(sig).name}; its stacks:\n{stacks}\nstdout:\n{out}\nstderr:\n{err}") from None
    return proc.returncode, out, err


def py_spy_dump(pid: int) -> str:
    """The Python and native stacks of every thread of ``pid`` (py-spy, from requirements-dev), or why not."""
    spy = BIN / "py-spy"
    if not spy.exists():
        return "(py-spy is not installed: no stacks)"
    done = subprocess.run([str(spy), "dump", "--native", "--pid", str(pid)], capture_output=True, text=True,
                          timeout=60, check=False)
    return done.stdout or done.stderr


def record_with_sim_time(out: Path) -> subprocess.Popen:
    """The graph's recorder as a process on sim time (its clock follows /clock), once it is ready."""
    proc = start("recorder", "--out", out, "--ros-args", "-p", "use_sim_time:=true")
    wait_for_line(proc, "recorder: ready")
    return proc


def one_line_error(proc: subprocess.CompletedProcess, prog: str) -> str:
    """The single stderr line of a bad-input exit (asserted: exit 2, one line, no traceback)."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: "), proc.stderr
    return lines[0]


def aligned(raw: bytes) -> bytes:
    """A CDR payload padded with zeros to a multiple of 4 bytes, as DDS sends it between processes.

    A bag of the in-process graph stores the payload as serialized (a /task/config of 1185 bytes); a
    subscriber in another process receives it padded (1188). "The recorded bytes, unchanged" is
    equality of the two after this.

    >>> aligned(b"abcde"), aligned(b"abcd")
    (b'abcde\\x00\\x00\\x00', b'abcd')
    """
    return raw + b"\0" * (-len(raw) % 4)


def serialize(msgtype: str, **fields):
    return TS.serialize_cdr(TS.types[msgtype](**fields), msgtype)


def stamp(ns: int):
    sec, nanosec = ns_to_stamp(ns)
    return TS.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)


#: A user's own topic in a bag: not in the graph's registry, nobody in the graph subscribes to it.
USER_TOPIC = "/my/notes"


def write_tiny_bag(path: Path, *, ticks: int = 20, task_config: bool = True, qos: bool = True,
                   chunk_per_message: bool = True, user_topic: bool = False) -> Path:
    """A bag shaped like the recorder's: /clock and /odom-free /cube/pose ticks, a latched /task/config.

    /clock k and /cube/pose k at t_k = k·10 ms; /task/config (the default config's JSON) at 0;
    with ``user_topic``, :data:`USER_TOPIC` (std_msgs/String 'note k') at every tick too.
    """
    writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {}
    for topic, msgtype in (("/clock", "rosgraph_msgs/msg/Clock"), ("/cube/pose", "geometry_msgs/msg/PoseStamped"),
                           ("/task/config", "std_msgs/msg/String"),
                           *([(USER_TOPIC, "std_msgs/msg/String")] if user_topic else [])):
        offered = [to_bag_qos(graph_profile(topic))] if qos else []
        conns[topic] = writer.add_connection(topic, msgtype, typestore=TS, offered_qos_profiles=offered)

    def write(topic: str, t: int, raw: bytes) -> None:
        writer.write(conns[topic], t, raw)
        if chunk_per_message:
            writer.storage.close_chunk()

    if task_config:
        flat = SimConfig.from_file(shipped_config("default")).to_flat()
        write("/task/config", 0, serialize("std_msgs/msg/String", data=json.dumps(flat)))
    for k in range(ticks):
        t = k * 10_000_000
        write("/clock", t, serialize("rosgraph_msgs/msg/Clock", clock=stamp(t)))
        pose = TS.types["geometry_msgs/msg/Pose"](
            position=TS.types["geometry_msgs/msg/Point"](x=0.01 * k, y=0.0, z=0.025),
            orientation=TS.types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
        header = TS.types["std_msgs/msg/Header"](stamp=stamp(t), frame_id="odom")
        write("/cube/pose", t, serialize("geometry_msgs/msg/PoseStamped", header=header, pose=pose))
        if user_topic:
            write(USER_TOPIC, t, serialize("std_msgs/msg/String", data=f"note {k}"))
    writer.close()
    return path


def tiny_bags(base: Path) -> dict:
    """The tiny bags the unit tests read: one chunk per message (the recorder's), one chunk for all, no QoS."""
    return {"chunked": write_tiny_bag(base / "chunked"), "one_chunk": write_tiny_bag(base / "one", chunk_per_message=False),
            "no_qos": write_tiny_bag(base / "no_qos", qos=False), "base": base}


def bad_input_bags(base: Path) -> dict:
    """What the bad-input tests of youbot-bag-play and youbot-replay give them: tiny bags (one with a user's
    topic, one without /task/config), a text file named .mcap and an empty directory."""
    text = base / "notes.mcap"
    text.write_text("not a bag\n", encoding="utf-8")
    (base / "empty_dir").mkdir()
    return {"tiny": write_tiny_bag(base / "tiny"), "user": write_tiny_bag(base / "user", user_topic=True),
            "no_config": write_tiny_bag(base / "no_config", task_config=False),
            "text": text, "empty_dir": base / "empty_dir", "base": base}


def stamps_ns(msgs) -> list[int]:
    """Header stamps (or Clock values) of decoded messages, ns."""
    out = []
    for _, m in msgs:
        t = m.clock if hasattr(m, "clock") else m.header.stamp
        out.append(stamp_to_ns(t.sec, t.nanosec))
    return out


def column(msgs, get) -> np.ndarray:
    """An array of ``get(msg)`` over decoded messages."""
    return np.array([np.asarray(get(m), dtype=float) for _, m in msgs])
