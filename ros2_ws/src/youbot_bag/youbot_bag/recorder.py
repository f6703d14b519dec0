"""recorder: records the graph's topics into a rosbag2 directory with MCAP storage.

Subscriptions take the raw CDR bytes (``raw=True``) and the rosbags Writer stores
them as they are: no deserialise/serialise round trip. In lockstep mode the log time
of a message is its header stamp (sim time) when the type starts with a Header or a
Time, read from the first 8 bytes of the CDR payload; otherwise the recorder's own
clock (sim time with ``use_sim_time``). With ``log_receive_time`` (realtime mode) every
message is logged at its receive time, so stamp -> log time is the latency of each hop.

Start-up: with ``await_publishers`` (the launcher's list of the topics the run's nodes publish,
youbot_bringup.graph.awaited_publishers) the recorder subscribes to ``/joint_states`` only once it
has matched a publisher on each of them (at most ``AWAIT_LIMIT_S``, then it names those that have
none). The plant's first tick waits for its joint_states
subscribers, the recorder among them, so no topic's first ticks are left to a discovery that lags.

Crash safety: after every message the pending MCAP chunk is closed and the file
flushed, so a SIGKILL loses only what was still in flight (measured: at most one tick); ``youbot-bag-recover`` rebuilds
the index. SIGINT/SIGTERM close a complete bag (summary, footer, metadata.yaml).

The scene (``/robot_description``, ``/tf_static``, ``/tf``, ``/scene/markers``): the payloads of
the few topics it is computed from are kept as they arrive; :mod:`youbot_bag.scene` computes
and writes it when the bag closes, before the summary, so ``metadata.yaml`` lists it.
"""

from __future__ import annotations

import gc
import importlib
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rosbags.rosbag2 import StoragePlugin, Writer

from youbot_bag.bag_qos import graph_profile
from youbot_bag.cdr import header_stamp_ns, starts_with_stamp
from youbot_bag.recorded import CELL_TOPICS, JOINT_STATES_PATH, RECORDED_TOPICS
from youbot_bag.scene import SceneInputs, write_scene
from youbot_bag.typestore import typestore as jazzy
from youbot_core.cli_args import ArgumentParser
from youbot_ros import qos
from youbot_ros.main import make_executor

#: Types whose CDR payload begins with a builtin_interfaces/Time (a Header or the Clock): of every topic
#: a recorder takes, read from the message definitions.
STAMPED_TYPES = frozenset(t for _, t in (*RECORDED_TOPICS, *CELL_TOPICS)
                          if starts_with_stamp(jazzy(), t))
#: How long the recorder waits for a publisher on each awaited topic before it takes /joint_states anyway, s.
AWAIT_LIMIT_S = 10.0
BAG_VERSION = 9  # rosbag2 metadata version of Jazzy


def message_class(msgtype: str) -> type:
    """'sensor_msgs/msg/JointState' -> the rclpy message class."""
    pkg, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class Recorder(Node):
    """Subscribes to every recorded topic and writes what arrives."""

    def __init__(self, bag_dir: Path, recorded: Sequence[tuple[str, str]] = RECORDED_TOPICS, *,
                 unstamped_time: Callable[[], int] | None = None, **node_kwargs) -> None:
        """``unstamped_time`` (ns) logs a message without a stamp instead of the node's clock (youbot-replay: the tick it feeds)."""
        super().__init__("recorder", **node_kwargs)
        self.unstamped_time = unstamped_time or (lambda: self.get_clock().now().nanoseconds)
        self.bag_dir = Path(bag_dir)
        self.writer = Writer(self.bag_dir, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        typestore = self.typestore = jazzy()
        self.scene = SceneInputs()
        self.scene_counts: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self.last_message = time.monotonic()
        self.log_receive_time = bool(self.declare_parameter("log_receive_time", False).value)
        lossy = bool(self.declare_parameter("link.joint_states_best_effort", False).value)
        if bool(self.declare_parameter("cell.enabled", False).value) and recorded == RECORDED_TOPICS:
            recorded = (*recorded, *CELL_TOPICS)  # a workcell: its supervisor's and the lift's cell topics too
        self.started = time.monotonic()
        awaited = str(self.declare_parameter("await_publishers", "").value)
        self.awaited = [t for t in awaited.split(",") if t]
        self.deferred: list[tuple] = []
        for topic, msgtype in recorded:
            profile = graph_profile(topic)
            if topic == JOINT_STATES_PATH:
                profile = qos.joint_states_qos(qos.LinkConfig(joint_states_best_effort=lossy))
            # Not stored in the bag (offered_qos_profiles): rosbags' YAML dump of it adds 0.27 s to the close
            # (B10), in the launcher's 5 s shutdown budget the scene shares. Players take the
            # registry's QoS for our topics (youbot_bag.bag_qos.graph_profile), the same profile.
            conn = self.writer.add_connection(topic, msgtype, typestore=typestore)
            self.counts[topic] = 0
            args = (message_class(msgtype), topic, self._callback(topic, msgtype, conn), profile)
            if topic == JOINT_STATES_PATH and self.awaited:
                self.deferred.append(args)
            else:
                self.create_subscription(*args, raw=True)
        if self.deferred:
            self.await_timer = self.create_timer(0.01, self.take_deferred, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.closed = False

    def unmatched(self) -> list[str]:
        """The awaited topics on which no publisher has been discovered yet."""
        return [t for t in self.awaited if self.count_publishers(t) == 0]

    def take_deferred(self) -> None:
        """Subscribe to /joint_states once every awaited topic has a publisher (or AWAIT_LIMIT_S has passed:
        then say which had none, and record what comes)."""
        unmatched = self.unmatched()
        if unmatched and time.monotonic() - self.started < AWAIT_LIMIT_S:
            return
        if unmatched:
            print(f"recorder: no publisher on {', '.join(unmatched)} after {AWAIT_LIMIT_S:g} s; recording without "
                  "waiting for them", file=sys.stderr, flush=True)
        for args in self.deferred:
            self.create_subscription(*args, raw=True)
        self.deferred = []
        self.await_timer.cancel()

    def _callback(self, topic: str, msgtype: str, conn: object):
        stamped = msgtype in STAMPED_TYPES and not self.log_receive_time
        keep = self.scene.messages.get(topic)  # the scene's inputs: one list append, nothing decoded

        def on_message(raw: bytes) -> None:
            ts = header_stamp_ns(raw) if stamped else self.unstamped_time()
            self.writer.write(conn, ts, raw)
            if keep is not None:
                keep.append((ts, raw))
            self.counts[topic] += 1
            self.last_message = time.monotonic()
            # Every message closes its own chunk: what was taken is on disk. (A chunk per /clock tick
            # lost two ticks of /reference/current on SIGKILL: the executor may take /clock k+1 first.)
            self.flush_chunk()

        return on_message

    def flush_chunk(self) -> None:
        """Close the pending MCAP chunk and flush it to disk (bounded loss on a crash)."""
        storage = self.writer.storage
        if storage is not None and storage.chunk.bio.tell():
            storage.close_chunk()
            storage.bio.flush()

    def close(self) -> None:
        """Write the scene, then the summary, footer and metadata.yaml."""
        if not self.closed:
            try:
                self.scene_counts = write_scene(self.writer, self.scene, self.typestore)
            except Exception as exc:  # noqa: BLE001 - the recorded data must be closed whatever the scene does
                print(f"recorder: the scene (tf, descriptions) was not written: {type(exc).__name__}: {exc}",
                      file=sys.stderr, flush=True)
            self.writer.close()
            self.closed = True


def drain(executor: Executor, recorder: Recorder, quiet_s: float = 0.3, limit_s: float = 5.0) -> None:
    """Keep receiving until nothing has arrived for ``quiet_s`` since this call at the earliest (or ``limit_s`` passed).

    Quiet is counted from the call too: when the last message came more than ``quiet_s`` before it (the
    plant's final tick took that long on a loaded machine), what is still queued (the final /clock,
    /plant/result, a controller's last /ee_error) is received rather than lost at close.
    """
    start = time.monotonic()
    end = start + limit_s
    while time.monotonic() < end and time.monotonic() - max(start, recorder.last_message) < quiet_s:
        executor.spin_once(timeout_sec=0.05)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index("--ros-args"):] if "--ros-args" in argv else []
    own = argv[: argv.index("--ros-args")] if "--ros-args" in argv else argv
    parser = ArgumentParser(prog="recorder", description="Record the youBot graph to an MCAP rosbag2 directory.")
    parser.add_argument("--out", type=Path, required=True, help="bag directory to create (must not exist)")
    args = parser.parse_args(own)
    if args.out.exists():
        print(f"recorder: error: {str(args.out)!r} already exists; choose a new bag directory", file=sys.stderr)
        return 2
    if not args.out.parent.is_dir():
        print(f"recorder: error: parent directory {str(args.out.parent)!r} does not exist", file=sys.stderr)
        return 2
    # Our own handlers: on SIGINT/SIGTERM the context must stay up so the recorder can drain.
    rclpy.init(args=["recorder", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    stop = {"now": False}

    def request_stop(*_: object) -> None:
        stop["now"] = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    recorder = Recorder(args.out)
    executor = make_executor()
    executor.add_node(recorder)
    print("recorder: ready", flush=True)
    try:
        while not stop["now"] and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        drain(executor, recorder)
    except ExternalShutdownException:
        pass
    finally:
        recorder.close()
        counts = ", ".join(f"{t}={n}" for t, n in {**recorder.counts, **recorder.scene_counts}.items())
        print(f"recorder: closed {args.out} ({counts})", flush=True)
        recorder.destroy_node()
        rclpy.try_shutdown()
        gc.freeze()  # skip the interpreter's last full collections: the process is ending (see youbot_ros.main)
    return 0


if __name__ == "__main__":
    sys.exit(main())
