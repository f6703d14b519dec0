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
flushed, so a SIGKILL loses nothing it took, only what was still in flight (measured on a recorder that had kept up:
at most one tick; one that lags, as when a reliable writer's samples wait for a repair under load, loses its backlog
with any crash); ``youbot-bag-recover`` rebuilds the index. SIGINT/SIGTERM close a complete bag (summary, footer, metadata.yaml).

Selection: ``record_topics`` ('' everything; ``state``: all but the per-tick topics derived from
the plant's state, the odometry, reference, commands and X_err; or a list of paths, /joint_states
always among them; youbot_bag.recorded.selected) records part of the graph with fewer subscriptions,
each one a reader the publishers wake every tick. Such a bag is for timing and state logs:
``youbot-analyze`` needs the topics left out.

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
from rclpy.qos import DurabilityPolicy
from rclpy.signals import SignalHandlerOptions
from youbot_bag import writer as bag_writer
from youbot_bag.bag_qos import graph_profile, to_bag_qos
from youbot_bag.cdr import header_stamp_ns, starts_with_stamp
from youbot_bag.live import LiveView
from youbot_bag.recorded import CELL_TOPICS, JOINT_STATES_PATH, LIFT_TOPICS, RECORDED_TOPICS, on_link, selected
from youbot_bag.scene import LIFT_CONFIG, SceneInputs, lift_config_cdr, write_scene
from youbot_bag.typestore import typestore as jazzy
from lift_hydraulics.lift_params import LiftParams
from youbot_core.cli_args import ArgumentParser
from youbot_core.errors import InputError
from youbot_ros import qos, topics
from youbot_ros.dds import ensure_profile
from youbot_ros.main import make_executor

#: Types whose CDR payload begins with a builtin_interfaces/Time (a Header or the Clock): of every topic
#: a recorder takes, read from the message definitions.
STAMPED_TYPES = frozenset(t for _, t in (*RECORDED_TOPICS, *CELL_TOPICS)
                          if starts_with_stamp(jazzy(), t))
#: The lift's node, whose parameters the recorder writes as /lift/config.
LIFT_NODE = "lift_node"
#: The recorder's console scripts (setup.py): ``recorder``, the graph node's executable (the launcher's, and
#: ``ros2 run youbot_bag recorder``), and ``youbot-record``, the user's command. Its messages name the one it was
#: started as.
CONSOLE_SCRIPTS = ("youbot-record", "recorder")


def prog_name(argv0: str) -> str:
    """The name the recorder's messages start with: the console script it was started as, else ``youbot-record``.

    >>> prog_name("/ws/install/youbot_bag/lib/youbot_bag/recorder"), prog_name(".venv/bin/youbot-record")
    ('recorder', 'youbot-record')
    >>> prog_name("-c")
    'youbot-record'
    """
    name = Path(argv0).name
    return name if name in CONSOLE_SCRIPTS else CONSOLE_SCRIPTS[0]


#: How long the recorder waits for a publisher on each awaited topic before it takes /joint_states anyway, s.
AWAIT_LIMIT_S = 10.0


def message_class(msgtype: str) -> type:
    """'sensor_msgs/msg/JointState' -> the rclpy message class."""
    pkg, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class Recorder(Node):
    """Subscribes to every recorded topic and writes what arrives."""

    def __init__(self, bag_dir: Path | None, recorded: Sequence[tuple[str, str]] = RECORDED_TOPICS, *,
                 unstamped_time: Callable[[], int] | None = None, lift_params: LiftParams | None = None,
                 live: str | None = None, **node_kwargs) -> None:
        """``unstamped_time`` (ns) logs a message without a stamp instead of the node's clock (youbot-replay: the
        tick it feeds). ``lift_params``: the lift's parameters of the run, written as /lift/config once the lift
        speaks. ``live``: serve the run to Foxglove at this ``[HOST:]PORT`` (:mod:`youbot_bag.live`); ``bag_dir``
        None: serve it without recording."""
        super().__init__("recorder", **node_kwargs)
        self.unstamped_time = unstamped_time or (lambda: self.get_clock().now().nanoseconds)
        self.bag_dir = None if bag_dir is None else Path(bag_dir)
        self.writer = None if bag_dir is None else bag_writer.open_writer(self.bag_dir)
        typestore = self.typestore = jazzy()
        self.scene = SceneInputs()
        self.scene_counts: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self.last_message = time.monotonic()
        self.log_receive_time = bool(self.declare_parameter("log_receive_time", False).value)
        lossy = bool(self.declare_parameter("link.joint_states_best_effort", False).value)
        stamped = bool(self.declare_parameter("link.cmd_vel_stamped", True).value)
        cell = bool(self.declare_parameter("cell.enabled", False).value)
        if recorded == RECORDED_TOPICS:
            if cell:
                recorded = (*recorded, *CELL_TOPICS)  # a workcell: its supervisor's and the lift's cell topics too
            recorded = on_link(recorded, cmd_vel_stamped=stamped)  # /cmd_vel as its publisher sends it
            # A selection (youbot_bag.recorded.selected): fewer subscriptions, for a 1 kHz realtime run.
            recorded = selected(recorded, str(self.declare_parameter("record_topics", "").value))
        self.started = time.monotonic()
        awaited = str(self.declare_parameter("await_publishers", "").value)
        self.awaited = [t for t in awaited.split(",") if t]
        self.deferred: list[tuple] = []
        self.first_ns: int | None = None  #: the log time of the first message: the latched /lift/config's
        self.lift_config = None if lift_params is None else lift_config_cdr(typestore, lift_params)
        self.lift_topics = {t for t, _ in LIFT_TOPICS}
        self.live = None if live is None else LiveView(
            live, [*recorded, (LIFT_CONFIG, topics.spec(LIFT_CONFIG).msgtype)], typestore, prog=prog_name(sys.argv[0]),
            transient=lambda t: graph_profile(t).durability == DurabilityPolicy.TRANSIENT_LOCAL)
        for topic, msgtype in recorded:
            profile = graph_profile(topic)
            if topic == JOINT_STATES_PATH:
                profile = qos.joint_states_qos(qos.LinkConfig(joint_states_best_effort=lossy))
            # The publishers offer what we subscribe with (the registry's profile): stored per topic, in the
            # MCAP channel and metadata.yaml, so `ros2 bag play` replays a latched topic latched (B10: ~60 ms of close).
            conn = None if self.writer is None else self.writer.add_connection(
                topic, msgtype, typestore=typestore, offered_qos_profiles=[to_bag_qos(profile)])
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
        lift = topic in self.lift_topics

        def on_message(raw: bytes) -> None:
            ts = header_stamp_ns(raw) if stamped else self.unstamped_time()
            if self.first_ns is None:
                self.first_ns = ts
            if lift and self.lift_config is not None:
                self._write_lift_config()
            if conn is not None:
                self.writer.write(conn, ts, raw)
            if keep is not None:
                keep.append((ts, raw))
            self.counts[topic] += 1
            self.last_message = time.monotonic()
            if conn is not None:
                # Every message closes its own chunk: what was taken is on disk. (A chunk per /clock tick
                # lost two ticks of /reference/current on SIGKILL: the executor may take /clock k+1 first.)
                self.flush_chunk()
            if self.live is not None:  # after the bag: the viewer never delays what is recorded
                self.live.feed(topic, ts, raw)

        return on_message

    def _write_lift_config(self) -> None:
        """/lift/config, latched: logged at the first message's time (the bag's start), once the lift runs."""
        raw, self.lift_config = self.lift_config, None
        if self.writer is not None:
            conn = self.writer.add_connection(LIFT_CONFIG, topics.spec(LIFT_CONFIG).msgtype, typestore=self.typestore,
                                              offered_qos_profiles=[to_bag_qos(graph_profile(LIFT_CONFIG))])
            self.writer.write(conn, self.first_ns, raw)
        self.scene.add(LIFT_CONFIG, self.first_ns, raw)
        self.scene_counts[LIFT_CONFIG] = 1
        if self.live is not None:
            self.live.feed(LIFT_CONFIG, self.first_ns, raw)

    def flush_chunk(self) -> None:
        """Close the pending MCAP chunk and flush it to disk (bounded loss on a crash)."""
        storage = None if self.writer is None else self.writer.storage
        if storage is not None and storage.chunk.bio.tell():
            storage.close_chunk()
            storage.bio.flush()

    def close(self) -> None:
        """Write the scene, then the summary, footer and metadata.yaml; then stop the live view."""
        if not self.closed and self.writer is None:
            self.closed = True
            if self.live is not None:
                self.live.close()
        if not self.closed:
            try:
                self.scene_counts.update(write_scene(self.writer, self.scene, self.typestore))
            except Exception as exc:  # noqa: BLE001 - the recorded data must be closed whatever the scene does
                print(f"recorder: the scene (tf, descriptions) was not written: {type(exc).__name__}: {exc}",
                      file=sys.stderr, flush=True)
            bag_writer.close(self.writer)
            self.closed = True
            if self.live is not None:  # after the bag: no viewer keeps it from being closed
                self.live.close()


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


def lift_params_of(params_files: Sequence[Path]) -> LiftParams | None:
    """The lift's parameters as these params files (in order) give them to lift_node: the ``/**`` section
    overlaid by its own, the lift's names only. None without a file; a one-line warning and None when they do
    not read (the lift node refuses them too)."""
    from youbot_core.declared_params import fields_of, from_mapping, node_params, read_params_file
    from youbot_core.errors import YoubotError

    if not params_files:
        return None
    section: dict = {}
    try:
        for path in params_files:
            section.update(node_params(read_params_file(path), LIFT_NODE))
        return from_mapping(LiftParams, {k: v for k, v in section.items() if k in fields_of(LiftParams)})
    except YoubotError as exc:
        print(f"recorder: the lift's parameters are not recorded: {exc}", file=sys.stderr, flush=True)
        return None


def params_files(ros_args: Sequence[str]) -> list[Path]:
    """The ``--params-file`` arguments of a ``--ros-args`` list, in order.

    >>> params_files(["--ros-args", "-p", "a:=1", "--params-file", "x.yaml", "--params-file", "y.yaml"])
    [PosixPath('x.yaml'), PosixPath('y.yaml')]
    """
    return [Path(ros_args[i + 1]) for i, arg in enumerate(ros_args[:-1]) if arg == "--params-file"]


def main(argv: Sequence[str] | None = None) -> int:
    from youbot_bag.live import add_foxglove_argument, check_address
    from youbot_core.cli_args import USER_ERRORS, ExitCode, error_line

    prog = prog_name(sys.argv[0])
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index("--ros-args"):] if "--ros-args" in argv else []
    own = argv[: argv.index("--ros-args")] if "--ros-args" in argv else argv
    parser = ArgumentParser(prog=prog, description="Record the youBot graph to an MCAP rosbag2 directory "
                            "(and serve it live to Foxglove with --foxglove). Exit codes: 0 closed the bag; 2 bad input.")
    parser.add_argument("--out", type=Path, default=None, help="bag directory to create (must not exist); "
                        "required unless --foxglove (then without it nothing is recorded)")
    add_foxglove_argument(parser, "serve the graph")
    args = parser.parse_args(own)
    try:
        if args.out is None and args.foxglove is None:
            raise InputError("give --out (a bag to record) or --foxglove (a live view), or both")
        if args.out is not None and args.out.exists():
            raise InputError(f"{str(args.out)!r} already exists; choose a new bag directory")
        if args.out is not None and not args.out.parent.is_dir():
            raise InputError(f"parent directory {str(args.out.parent)!r} does not exist")
        if args.foxglove is not None:
            check_address(args.foxglove)
    except USER_ERRORS as exc:
        print(error_line(prog, exc), file=sys.stderr)
        return ExitCode.BAD_INPUT
    # Our own handlers: on SIGINT/SIGTERM the context must stay up so the recorder can drain.
    ensure_profile()  # Fast DDS: peers found and lost samples repaired in 0.1 s (youbot_ros.dds)
    rclpy.init(args=["recorder", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    stop = {"now": False}

    def request_stop(*_: object) -> None:
        stop["now"] = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    try:
        recorder = Recorder(args.out, lift_params=lift_params_of(params_files(ros_args)), live=args.foxglove)
    except USER_ERRORS as exc:
        print(error_line(prog, exc), file=sys.stderr)
        rclpy.try_shutdown()
        return ExitCode.BAD_INPUT
    executor = make_executor()
    executor.add_node(recorder)
    if recorder.live is not None:
        print(f"{prog}: live view on {recorder.live.url} (Foxglove: Open connection, Foxglove WebSocket)", flush=True)
    print(f"{prog}: ready", flush=True)
    try:
        while not stop["now"] and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        drain(executor, recorder)
    except ExternalShutdownException:
        pass
    finally:
        recorder.close()
        counts = ", ".join(f"{t}={n}" for t, n in {**recorder.counts, **recorder.scene_counts}.items())
        print(f"{prog}: closed {args.out or 'the live view'} ({counts})", flush=True)
        recorder.destroy_node()
        rclpy.try_shutdown()
        gc.freeze()  # skip the interpreter's last full collections: the process is ending (see youbot_ros.main)
    return 0


if __name__ == "__main__":
    sys.exit(main())
