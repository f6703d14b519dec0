"""youbot-bag-play: publish a recorded bag again, with its QoS, its timing and /clock.

  youbot-bag-play BAG [--topics T ...] [--rate R] [--clock [HZ]] [--start S] [--duration D] [--loop]
                      [--wait-for-subscribers] [--foxglove [HOST:]PORT] [--network] [--ros-args -r old:=new ...]

The job of ``ros2 bag play`` for the graph's bags (rosbag2 is not on pip). Each message is
published as the raw CDR bytes the recorder stored, never deserialised, with the QoS the
bag records for its topic (reliable, transient-local; depth 1 for latched topics), or the
graph's QoS for that topic when the bag carries none. Messages go out in log-time order at
their recorded spacing divided by ``--rate``; messages with the same log time (a lockstep
tick stamps several topics alike) go out in the order they were recorded.

- ``--clock`` publishes ``/clock`` from the recorded timeline: before a message whose log
  time is later than the last clock sent, the clock is set to that log time (on a lockstep
  bag: exactly the plant's clock, one per tick). ``--clock HZ`` sends it at most HZ times per
  second of recorded time. The bag's own ``/clock`` is then not played (one time source).
- ``--start S`` / ``--duration D`` play the window [S, S + D) s from the bag's first message.
  A latched topic's newest message before the window is published first, as a late joiner
  to the live graph would have received it.
- ``--loop`` starts again at the beginning of the window, until Ctrl-C.
- ``--foxglove [HOST:]PORT`` (default 127.0.0.1:8765, this machine only) serves what is played to
  Foxglove over WebSocket as well, at the same pace (:mod:`youbot_bag.live`): every topic, with the
  bag's message definitions, and /clock as the viewer's time. A bag without /tf gets the scene computed
  from its joint states, as the recorder serves it live.
- A topic whose message type this Python does not have cannot be published over DDS (a publisher
  needs the type's package even for raw bytes): pip's ROS has no tf2_msgs, so here ``/tf`` and
  ``/tf_static`` are not played, and one line at the start says so. On a ROS 2 Jazzy install (the
  docker image) they are. ``--foxglove`` serves them all the same (it needs no type package).
- ``--wait-for-subscribers [TOPIC ...]`` holds playback until each of those topics has a
  subscriber matched (scripts and tests: nothing is played before the listener is there). A bag
  may hold topics nobody subscribes to, so the bare flag waits only for the played topics a node
  of the graph subscribes to: those of the topic registry (``youbot_ros.topics.TOPICS``, and
  ``/clock`` with ``--clock``), not the scene topics (``/robot_description``, ``/tf``, ...: their
  users, Foxglove and RViz, are optional viewers) nor topics the registry does not know (a
  user's own). Name the topics to wait for others; with nothing to wait for it refuses (exit 2).
  The flag takes names, so put it after BAG.

Like ``ros2 bag play`` it keeps the recorded pace, not the subscribers': a subscriber that
takes messages more slowly than they are played (the recorder at a high ``--rate``) falls
behind, and once it is a whole history (1000 messages of a stream topic) behind it loses the
oldest. At the end the player waits up to 5 s for every subscriber to acknowledge what it sent.

DDS stays on loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) unless ``--network``.
Exit codes: 0 played to the end; 130 stopped by Ctrl-C (SIGINT) or SIGTERM; 2 bad input (an
unreadable bag, a topic not in the bag, a rate <= 0, --clock 0, an empty window, nothing to wait for, a
--foxglove port in use), with one line saying which.
"""

from __future__ import annotations

import argparse
import importlib
import math
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

from youbot_bag.errors import PlayError
from youbot_core.cli_args import ExitCode
from youbot_core.errors import YoubotError
from youbot_core.stamps import NS_PER_S, ns_to_stamp, seconds_to_ns
from youbot_ros.dds import add_network_argument, ensure_profile, keep_on_loopback
from youbot_ros.topics import CLOCK as CLOCK_TOPIC

if TYPE_CHECKING:
    from rclpy.qos import QoSProfile

PROG = "youbot-bag-play"
#: After the last message, how long the player waits for subscribers to acknowledge everything (s).
FLUSH_S = 5.0
QOS_SOURCES = {"bag": "the bag", "graph": "the graph's topic registry"}


class RawMessage(NamedTuple):
    """One recorded message: log time (ns), topic, and its serialized CDR bytes."""

    time_ns: int
    topic: str
    data: bytes


@dataclass(frozen=True)
class Channel:
    """A topic of the bag and how to publish it."""

    topic: str
    msgtype: str  #: 'pkg/msg/Type'
    profile: QoSProfile
    qos_source: str  #: 'bag' (offered_qos_profiles) or 'graph' (youbot_ros.topics)


@dataclass(frozen=True)
class RawBag:
    """Every message of a bag as bytes, in log-time order (recorded order within one log time)."""

    path: Path
    channels: dict[str, Channel]
    messages: list[RawMessage]
    complete: bool  #: False: the file was cut short (a crash); these are the messages before the break
    reason: str
    typestore: Any = None  #: decodes the bag's payloads (see :meth:`deserialize`)

    @property
    def start_ns(self) -> int:
        return self.messages[0].time_ns

    @property
    def duration_s(self) -> float:
        return (self.messages[-1].time_ns - self.messages[0].time_ns) * 1e-9

    def deserialize(self, data: bytes, msgtype: str) -> Any:
        """A payload of this bag as a message object (rosbags'), with the bag's types."""
        return self.typestore.deserialize_cdr(data, msgtype)


def read_raw(path: str | Path) -> RawBag:
    """The messages of a bag (:func:`youbot_bag.reader.open_bag`) and how to publish each topic; PlayError
    (or the reader's BagError) if it cannot be read or holds no message."""
    from youbot_bag.bag_qos import from_bag_qos, graph_profile
    from youbot_bag.reader import open_bag

    path = Path(path)
    with open_bag(path) as bag:
        messages = [RawMessage(t_ns, topic, raw) for topic, t_ns, raw in bag]
    if not messages:
        raise PlayError(f"{str(path)!r}: not a readable bag: no message ({bag.reason})")
    channels = {}
    for name, topic in bag.topics.items():
        profile, source = (from_bag_qos(topic.offered_qos[0]), "bag") if topic.offered_qos else (graph_profile(name), "graph")
        channels[name] = Channel(name, topic.msgtype, profile, source)
    return RawBag(path, channels, messages, bag.complete, bag.reason, bag.typestore)


def normalise_topics(names: Iterable[str]) -> list[str]:
    """'odom' -> '/odom' (names on the command line may be relative, as in the graph)."""
    return [n if n.startswith("/") else "/" + n for n in names]


def type_installed(msgtype: str) -> bool:
    """Can this Python publish ``msgtype`` ('tf2_msgs/msg/TFMessage')? A publisher needs the type's
    package even for raw bytes; pip's ROS has no tf2_msgs, a Jazzy install has.

    >>> type_installed("std_msgs/msg/String"), type_installed("no_such_msgs/msg/Thing")
    (True, False)
    """
    pkg, _, name = msgtype.partition("/msg/")
    try:
        return hasattr(importlib.import_module(f"{pkg}.msg"), name)
    except ImportError:
        return False


def select_topics(bag: RawBag, topics: Sequence[str] | None, *, clock: bool, live: bool = False) -> list[str]:
    """The topics to play: all by default (over DDS less those whose type is not installed here, which
    :func:`unplayable` names; ``live``: the live view serves those too); each asked-for one must be in the
    bag, and installed unless ``live``. ``--clock`` replaces /clock."""
    if topics is None:
        chosen = [t for t in sorted(bag.channels) if live or type_installed(bag.channels[t].msgtype)]
    else:
        chosen = normalise_topics(topics)
        missing = [t for t in chosen if t not in bag.channels]
        if missing:
            raise PlayError(f"topic {missing[0]} is not in the bag {str(bag.path)!r} "
                            f"(its topics: {', '.join(sorted(bag.channels))})")
        absent = [t for t in chosen if not type_installed(bag.channels[t].msgtype)]
        if absent and not live:
            raise PlayError(f"topic {absent[0]} has the type {bag.channels[absent[0]].msgtype}, which is not "
                            "installed here (source a ROS install that has it, or serve it with --foxglove)")
    return [t for t in chosen if not (clock and t == CLOCK_TOPIC)]


def unplayable(bag: RawBag) -> list[str]:
    """The bag's topics whose message type this Python cannot publish."""
    return [t for t in sorted(bag.channels) if not type_installed(bag.channels[t].msgtype)]


def graph_subscribed(topic: str) -> bool:
    """Whether a node of the graph subscribes to ``topic``: it is in the topic registry and not a scene topic.

    >>> [graph_subscribed(t) for t in ("/odom", "/clock", "/tf", "/robot_description", "/camera/image")]
    [True, True, False, False, False]
    """
    from youbot_ros import topics

    return topic in {t.path for t in topics.TOPICS}


def wait_topics(played: Sequence[str], asked: Sequence[str] | None, *, clock: bool) -> tuple[list[str], list[str]]:
    """(topics ``--wait-for-subscribers`` waits for, played topics it does not wait for).

    ``asked``: None without the flag, [] for the bare flag (the graph's topics among the played,
    :func:`graph_subscribed`), else the named topics, each of which must be played.

    >>> wait_topics(["/odom", "/robot_description", "/camera/image"], [], clock=True)
    (['/clock', '/odom'], ['/camera/image', '/robot_description'])
    >>> wait_topics(["/odom", "/camera/image"], ["camera/image"], clock=False)
    (['/camera/image'], ['/odom'])
    """
    sent = sorted({*played, *([CLOCK_TOPIC] if clock else [])})
    if asked is None:
        return [], []
    if asked:
        chosen = normalise_topics(asked)
        if stray := [t for t in chosen if t not in sent]:
            raise PlayError(f"--wait-for-subscribers {stray[0]}: that topic is not played "
                            f"(played: {', '.join(sent)})")
    else:
        chosen = [t for t in sent if graph_subscribed(t)]
        if not chosen:
            raise PlayError("--wait-for-subscribers: none of the played topics is one the graph subscribes to "
                            f"({', '.join(sent)}); name the topics to wait for: --wait-for-subscribers TOPIC ...")
    wanted = set(chosen)
    return sorted(wanted), [t for t in sent if t not in wanted]


def window(bag: RawBag, topics: Sequence[str], *, start_s: float = 0.0, duration_s: float | None = None,
           latched: Callable[[str], bool] = lambda _t: False) -> list[RawMessage]:
    """The messages of ``topics`` in [start, start + duration) s from the bag's first message.

    A latched topic's newest message before the window comes first, at the window's start time.

    >>> bag = RawBag(Path("b"), {}, [RawMessage(t, "/a" if t else "/plan", b"") for t in (0, 10, 20, 30)], True, "")
    >>> [(m.time_ns, m.topic) for m in window(bag, ["/a", "/plan"], start_s=15e-9, duration_s=10e-9,
    ...                                        latched=lambda t: t == "/plan")]
    [(15, '/plan'), (20, '/a')]
    """
    if not (math.isfinite(start_s) and start_s >= 0.0):
        raise PlayError(f"--start must be a finite number of seconds >= 0, got {start_s}")
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0.0):
        raise PlayError(f"--duration must be a finite number of seconds > 0, got {duration_s}")
    wanted = set(topics)
    begin = bag.start_ns + seconds_to_ns(start_s)
    end = math.inf if duration_s is None else begin + seconds_to_ns(duration_s)
    before: dict[str, tuple[int, RawMessage]] = {}  # topic -> (position in the bag, its newest message)
    inside: list[RawMessage] = []
    for i, m in enumerate(bag.messages):
        if m.topic not in wanted:
            continue
        if m.time_ns < begin:
            if latched(m.topic):
                before[m.topic] = (i, m)
        elif m.time_ns < end:
            inside.append(m)
    if not inside:
        raise PlayError(f"no message of the selected topics in the window [{start_s:g}, "
                        f"{'end' if duration_s is None else f'{start_s + duration_s:g}'}) s "
                        f"(the bag spans 0 to {bag.duration_s:.3f} s)")
    head = [RawMessage(begin, m.topic, m.data) for _, m in sorted(before.values(), key=lambda im: im[0])]
    return head + inside


def due_s(time_ns: int, first_ns: int, rate: float) -> float:
    """Wall-clock offset (s) at which a message recorded at ``time_ns`` is published.

    >>> due_s(2_500_000_000, 500_000_000, 2.0)
    1.0
    """
    return (time_ns - first_ns) * 1e-9 / rate


def clock_due(time_ns: int, last_clock_ns: int | None, step_ns: int) -> bool:
    """Whether /clock is sent before a message at ``time_ns``: the clock must move on by ``step_ns`` (>= 1).

    >>> [clock_due(t, last, 1) for t, last in ((0, None), (0, 0), (10, 0))]
    [True, False, True]
    """
    return last_clock_ns is None or time_ns - last_clock_ns >= step_ns


class Player:
    """Publishers for the chosen topics (and /clock), and one pass over a list of messages."""

    def __init__(self, node, channels: Sequence[Channel], *, clock_step_ns: int | None, rate: float,
                 stop: threading.Event, live: Any = None) -> None:
        """``channels``: the topics published over DDS; ``live``: a :class:`youbot_bag.live.LiveView` that
        is fed every message played (those of topics not published over DDS too)."""
        from rosgraph_msgs.msg import Clock

        from youbot_bag.recorder import message_class
        from youbot_ros import qos

        self.node, self.rate, self.stop, self.live = node, rate, stop, live
        self.pubs = {c.topic: node.create_publisher(message_class(c.msgtype), c.topic, c.profile) for c in channels}
        self.clock_step_ns = clock_step_ns
        self.clock_pub = node.create_publisher(Clock, CLOCK_TOPIC, qos.STREAM) if clock_step_ns else None
        self._clock_msg = Clock
        self.published = 0

    def _publish_clock(self, time_ns: int) -> None:
        msg = self._clock_msg()
        msg.clock.sec, msg.clock.nanosec = ns_to_stamp(time_ns)
        self.clock_pub.publish(msg)
        if self.live is not None:
            from rclpy.serialization import serialize_message

            self.live.feed(CLOCK_TOPIC, time_ns, serialize_message(msg))

    def wait_for_subscribers(self, topics: Sequence[str]) -> bool:
        """Block until the publisher of each of ``topics`` has a matched subscriber; False when stopped first."""
        every = {**self.pubs, **({CLOCK_TOPIC: self.clock_pub} if self.clock_pub else {})}
        pubs = [every[t] for t in topics]
        told = False
        while not self.stop.is_set():
            missing = [p.topic_name for p in pubs if p.get_subscription_count() < 1]
            if not missing:
                return True
            if not told:
                print(f"{PROG}: waiting for subscribers on {', '.join(missing)}", flush=True)
                told = True
            self.stop.wait(0.05)
        return False

    def play(self, messages: Sequence[RawMessage]) -> bool:
        """One pass; False when stopped before the end."""
        first = messages[0].time_ns
        wall0 = time.monotonic()
        last_clock: int | None = None
        for m in messages:
            delay = wall0 + due_s(m.time_ns, first, self.rate) - time.monotonic()
            if (delay > 0 and self.stop.wait(delay)) or self.stop.is_set():
                return False
            if self.clock_pub is not None and clock_due(m.time_ns, last_clock, self.clock_step_ns):
                self._publish_clock(m.time_ns)
                last_clock = m.time_ns
            pub = self.pubs.get(m.topic)
            if pub is not None:
                pub.publish(m.data)
                self.published += 1
            if self.live is not None:
                self.live.feed(m.topic, m.time_ns, m.data)
        return True

    def flush(self, budget_s: float) -> None:
        """Wait (at most ``budget_s`` in all) until every subscriber acknowledged everything published."""
        from rclpy.duration import Duration

        deadline = time.monotonic() + budget_s
        for pub in [*self.pubs.values(), *([self.clock_pub] if self.clock_pub else [])]:
            left = deadline - time.monotonic()
            if left <= 0:
                return
            pub.wait_for_all_acked(Duration(seconds=left))


#: ``--clock`` without HZ: a /clock before every message with a new log time.
EVERY_LOG_TIME = object()


def build_parser() -> argparse.ArgumentParser:
    from youbot_bag.live import add_foxglove_argument
    from youbot_core.cli_args import ArgumentParser

    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0],
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="\n".join(__doc__.splitlines()[1:]))
    p.add_argument("bag", type=Path, help="rosbag2 directory (one .mcap) or .mcap file")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", default=None, help="topics to play (default: all)")
    p.add_argument("--rate", type=float, default=1.0, help=f"playback speed factor, >= {MIN_RATE:g} (default 1)")
    p.add_argument("--clock", type=float, nargs="?", const=EVERY_LOG_TIME, default=None, metavar="HZ",
                   help="publish /clock from the recorded timeline (at most HZ > 0 per recorded second if given)")
    p.add_argument("--start", type=float, default=0.0, metavar="S", help="start S seconds after the bag's first message")
    p.add_argument("--duration", type=float, default=None, metavar="D", help="play D seconds of the bag")
    p.add_argument("--loop", action="store_true", help="play the window again and again until Ctrl-C")
    p.add_argument("--wait-for-subscribers", nargs="*", default=None, metavar="TOPIC",
                   help="start playing once each TOPIC has a subscriber; bare: each played topic of the graph's "
                        "registry (not the scene topics, not topics the registry does not know)")
    add_foxglove_argument(p, "also serve what is played")
    add_network_argument(p)
    return p


def split_ros_args(argv: Sequence[str]) -> tuple[list[str], list[str]]:
    """(our arguments, ['--ros-args', ...])."""
    argv = list(argv)
    if "--ros-args" not in argv:
        return argv, []
    i = argv.index("--ros-args")
    return argv[:i], argv[i:]


#: The slowest --rate: a thousandth of the recorded pace (a slower one would wait past what a thread's wait takes).
MIN_RATE = 1e-3


def check_rate(rate: float) -> None:
    """``--rate`` is finite and at least :data:`MIN_RATE`.

    >>> check_rate(1e-15)
    Traceback (most recent call last):
    ...
    youbot_bag.errors.PlayError: --rate must be a finite number >= 0.001 (a thousandth of the recorded pace), got 1e-15
    """
    if not (math.isfinite(rate) and rate >= MIN_RATE):
        raise PlayError(f"--rate must be a finite number >= {MIN_RATE:g} (a thousandth of the recorded pace), got {rate}")


def clock_step(hz: object) -> int | None:
    """None without --clock; 1 ns (every new log time) for a bare --clock; 1/HZ s of recorded time.

    >>> clock_step(None), clock_step(EVERY_LOG_TIME), clock_step(100.0)
    (None, 1, 10000000)
    >>> clock_step(0.0)
    Traceback (most recent call last):
    ...
    youbot_bag.errors.PlayError: --clock HZ must be a finite number > 0 (or no HZ: every new log time), got 0.0
    """
    if hz is None:
        return None
    if hz is EVERY_LOG_TIME:
        return 1
    if not (math.isfinite(hz) and hz > 0.0):
        raise PlayError(f"--clock HZ must be a finite number > 0 (or no HZ: every new log time), got {hz}")
    return max(1, round(NS_PER_S / hz))


def refuse(prog: str, exc: Exception) -> int:
    """Print the one line of a bad-input error (ours, or an OSError on a user's path); the exit code 2."""
    detail = f"{exc.filename or ''}: {exc.strerror}" if isinstance(exc, OSError) else str(exc)
    print(f"{prog}: error: {detail}", file=sys.stderr)
    return ExitCode.BAD_INPUT


def main(argv: Sequence[str] | None = None) -> int:
    own, ros_args = split_ros_args(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(own)
    keep_on_loopback(args.network)
    live_address = args.foxglove
    try:
        check_rate(args.rate)
        step = clock_step(args.clock)
        if live_address is not None:
            from youbot_bag.live import check_address

            check_address(live_address)
        bag = read_raw(args.bag)
        topics = select_topics(bag, args.topics, clock=step is not None, live=live_address is not None)
        if not topics:
            raise PlayError("nothing to play: --clock replaces the bag's /clock, and no other topic is selected")
        over_dds = [t for t in topics if type_installed(bag.channels[t].msgtype)]
        channels = [bag.channels[t] for t in over_dds]
        from youbot_bag.bag_qos import is_latched

        messages = window(bag, topics, start_s=args.start, duration_s=args.duration,
                          latched=lambda t: is_latched(bag.channels[t].profile))
        waited, unwaited = wait_topics(over_dds, args.wait_for_subscribers, clock=step is not None)
    except (YoubotError, OSError) as exc:
        return refuse(PROG, exc)
    if skipped := [t for t in (sorted(bag.channels) if args.topics is None else topics)
                   if not type_installed(bag.channels[t].msgtype)]:
        served = "; --foxglove serves them" if live_address is not None else "; --foxglove would serve them"
        print(f"{PROG}: not playing {', '.join(skipped)} over DDS: "
              f"{', '.join(sorted({bag.channels[t].msgtype for t in skipped}))} not installed here (pip's ROS has no "
              f"tf2_msgs; a ROS 2 Jazzy install has){served}", file=sys.stderr)
    if not bag.complete:
        print(f"{PROG}: warning: the bag is truncated ({bag.reason}); playing what precedes the break "
              "(youbot-bag-recover rebuilds it)", file=sys.stderr)
    if waited and unwaited:
        print(f"{PROG}: not waiting for subscribers on {', '.join(unwaited)}", flush=True)
    live = None
    if live_address is not None:
        try:
            live = live_view(bag, topics, live_address, clock=step is not None)
        except YoubotError as exc:
            return refuse(PROG, exc)
        print(f"{PROG}: live view on {live.url} (Foxglove: Open connection, Foxglove WebSocket)", flush=True)
    try:
        return play(channels, messages, rate=args.rate, clock_step_ns=step, loop=args.loop,
                    wait_for=waited, ros_args=ros_args, live=live)
    finally:
        if live is not None:
            live.close()


def live_view(bag: RawBag, topics: Sequence[str], address: str, *, clock: bool) -> Any:
    """A :class:`youbot_bag.live.LiveView` of ``topics`` of ``bag`` (and /clock with ``--clock``), with the
    scene computed live when the bag has no /tf of its own."""
    from rclpy.qos import DurabilityPolicy

    from youbot_bag.bag_qos import graph_profile
    from youbot_bag.live import TF, LiveView

    served = [(t, bag.channels[t].msgtype) for t in topics]
    if clock:
        served.append((CLOCK_TOPIC, "rosgraph_msgs/msg/Clock"))

    def transient(topic: str) -> bool:
        profile = bag.channels[topic].profile if topic in bag.channels else graph_profile(topic)
        return profile.durability == DurabilityPolicy.TRANSIENT_LOCAL

    return LiveView(address, served, bag.typestore, prog=PROG, transient=transient, scene=TF not in bag.channels)


def play(channels: Sequence[Channel], messages: Sequence[RawMessage], *, rate: float, clock_step_ns: int | None,
         loop: bool, wait_for: Sequence[str] = (), ros_args: Sequence[str] = (), live: Any = None) -> int:
    """Publish ``messages`` (once, or until stopped with ``loop``), once ``wait_for`` have subscribers; the exit
    code. ``channels``: the topics published over DDS; ``live`` is fed every message."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    stop = threading.Event()
    received: list[str] = []

    def request_stop(signum: int, _frame: object) -> None:
        received.append(signal.Signals(signum).name)
        stop.set()

    # Our own handlers: a signal sets `stop`, and the player shuts down in order (without the end's flush).
    ensure_profile()  # Fast DDS: peers found and lost samples repaired in 0.1 s (youbot_ros.dds)
    rclpy.init(args=[PROG, *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    previous = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    node = None
    try:
        node = rclpy.create_node("bag_player")
        player = Player(node, channels, clock_step_ns=clock_step_ns, rate=rate, stop=stop, live=live)
        sources = sorted({QOS_SOURCES[c.qos_source] for c in channels})
        span = (messages[-1].time_ns - messages[0].time_ns) * 1e-9
        print(f"{PROG}: playing {len(messages)} messages on {len({m.topic for m in messages})} topics, {span:.2f} s of "
              f"the bag at rate "
              f"{rate:g}{', with /clock' if clock_step_ns else ''}{', looping' if loop else ''} "
              f"(QoS from {' and '.join(sources)})", flush=True)
        if wait_for:
            player.wait_for_subscribers(wait_for)
        t0 = time.monotonic()
        passes = 0
        while not stop.is_set():
            finished = player.play(messages)
            passes += finished
            if not finished or not loop:
                break
        if not stop.is_set():  # a stop request stops now: no wait inside DDS for acknowledgements, whose
            player.flush(FLUSH_S)  # call keeps the GIL, so no signal handler could run while it blocks
        wall = time.monotonic() - t0
        if received:
            print(f"{PROG}: stopped by {received[0]} after {player.published} messages ({wall:.2f} s)", flush=True)
            return ExitCode.INTERRUPTED
        print(f"{PROG}: played {player.published} messages in {wall:.2f} s"
              f"{f' ({passes} passes)' if passes > 1 else ''}", flush=True)
        return ExitCode.OK
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for s, handler in previous.items():
            signal.signal(s, handler)


if __name__ == "__main__":
    sys.exit(main())
