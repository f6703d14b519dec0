"""The run live in Foxglove: a Foxglove WebSocket server (``youbot-launch --foxglove``, ``youbot-bag-play --foxglove``).

The server is the Foxglove SDK's (``foxglove-sdk``, subprotocol ``foxglove.sdk.v1``), the protocol
Foxglove's "Open connection -> Foxglove WebSocket" speaks, as ``foxglove_bridge`` serves a ROS 2
graph. Every topic is a channel with its ROS 2 message definition (schema encoding ``ros2msg``, the
definition with its dependencies, as the bag's MCAP schemas) and its messages are the raw CDR bytes
the recorder takes, never decoded. :class:`LiveView` adds the scene (``/tf``, ``/tf_static``, the
descriptions, the markers) from :class:`youbot_bag.scene.LiveScene`, so the 3-D panel shows the
robot, the cube and the lift as they move; ``/clock`` is the server's time (Foxglove follows sim
time), sent at most every :data:`TIME_PERIOD_S` of wall time.

The viewer never slows the run. The SDK queues at most :data:`BACKLOG` messages per client and,
when a client reads too slowly, drops its oldest: the server's caller (the recorder) never waits on a
socket. Such a client is told so (a warning status, which Foxglove shows in its problems list, and
one line on stderr), at most once in 30 s (the SDK's throttle of its "outbox full" event, which is
how the server learns of it). A client that stops reading for good is disconnected once its control
queue (time, statuses) is full too: after about ``BACKLOG * TIME_PERIOD_S`` s (~100 s).

A transient-local topic's newest message (the descriptions, /tf_static, /task/config, the states)
is sent again to each client that subscribes to it later, as a latched ROS topic is (the other
clients get it again too: the SDK addresses a log to all of a channel's subscribers).

The address is ``[HOST:]PORT``, by default :data:`DEFAULT_ADDRESS` (this machine only). Any other
host needs an explicit ``0.0.0.0:PORT`` (or an interface's address): then anyone who can reach the
port sees every topic of the run, unauthenticated and unencrypted (the protocol has neither), and
nothing more: the server offers no publishing, services or parameters. PORT 0 takes a free port
(the server says which).
"""

from __future__ import annotations

import ipaddress
import logging
import re
import socket
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

from youbot_bag.cdr import header_stamp_ns
from youbot_core.errors import InputError
from youbot_ros import topics

DEFAULT_HOST, DEFAULT_PORT = "127.0.0.1", 8765
DEFAULT_ADDRESS = f"{DEFAULT_HOST}:{DEFAULT_PORT}"
#: Messages the SDK queues per client (data and control queues each) before it drops (data) or disconnects.
BACKLOG = 2048
#: How long closing waits for the SDK's server to stop, s.
STOP_S = 1.0
#: Messages the live view queues for its thread; when it falls further behind the run, the oldest go.
QUEUE = 100_000
#: The server's time goes out at most this often (wall time, s): each is a control message to every client.
TIME_PERIOD_S = 0.05
CLOCK, TF = topics.spec(topics.CLOCK).path, topics.spec(topics.TF).path
#: The SDK's event when a client's queue is full and its oldest message was dropped (foxglove-sdk 0.30).
_OUTBOX_FULL = re.compile(r"outbox for client (\S+) full")


class LiveError(InputError):
    """The live view cannot be served as asked: a bad address, a port in use."""


def parse_address(text: str) -> tuple[str, int]:
    """``[HOST:]PORT`` -> (host, port); HOST defaults to loopback, ``[::1]:PORT`` for IPv6.

    >>> parse_address("8765"), parse_address("0.0.0.0:9000"), parse_address("[::1]:0")
    (('127.0.0.1', 8765), ('0.0.0.0', 9000), ('::1', 0))
    >>> parse_address("localhost:70000")
    Traceback (most recent call last):
    ...
    youbot_bag.live.LiveError: --foxglove 'localhost:70000': the port must be an integer 0..65535 (0: any free port)
    """
    host, sep, port = text.rpartition(":")
    host = host.strip("[]") if sep else DEFAULT_HOST
    if not host:
        raise LiveError(f"--foxglove {text!r}: give HOST:PORT or PORT")
    if not (port.isdigit() and 0 <= int(port) <= 65535):
        raise LiveError(f"--foxglove {text!r}: the port must be an integer 0..65535 (0: any free port)")
    return host, int(port)


def is_loopback(host: str) -> bool:
    """Whether ``host`` is this machine only.

    >>> [is_loopback(h) for h in ("127.0.0.1", "localhost", "::1", "0.0.0.0", "192.168.1.5")]
    [True, True, True, False, False]
    """
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def add_foxglove_argument(parser: Any, what: str) -> None:
    """``--foxglove [[HOST:]PORT]``: serve ``what`` to Foxglove over WebSocket (one wording in every command)."""
    parser.add_argument(
        "--foxglove", nargs="?", const=DEFAULT_ADDRESS, default=None, metavar="[HOST:]PORT",
        help=f"{what} to Foxglove over WebSocket (default {DEFAULT_ADDRESS}: this machine only; 0.0.0.0:PORT lets "
             "other hosts in, unauthenticated)")


def check_address(text: str) -> tuple[str, int]:
    """:func:`parse_address`, and the port must be free there now (LiveError names what is wrong)."""
    host, port = parse_address(text)
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as exc:
            raise LiveError(f"--foxglove {text!r}: cannot listen on {host}:{port}: {exc.strerror}") from None
    return host, port


class _DropEvents(logging.Handler):
    """Takes the SDK's log (Python logging, through pyo3): keeps its "outbox full" events for the server,
    prints the connections (one line each)."""

    def __init__(self, prog: str) -> None:
        super().__init__(logging.INFO)
        self.prog = prog
        self.slow: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        text = record.getMessage()
        if (full := _OUTBOX_FULL.search(text)) is not None:
            self.slow.append(full.group(1))
        elif record.levelno >= logging.WARNING or "client" in text:
            print(f"{self.prog}: live view: {text}", file=sys.stderr, flush=True)


_EVENTS: _DropEvents | None = None


def _sdk_events(prog: str) -> _DropEvents:
    """The one handler of the SDK's log in this process (the SDK takes its log level once)."""
    global _EVENTS
    if _EVENTS is None:
        import foxglove

        _EVENTS = _DropEvents(prog)
        for name in ("foxglove", "foxglove_py"):  # the SDK's Rust modules, then its Python binding's
            sdk = logging.getLogger(name)
            sdk.addHandler(_EVENTS)
            sdk.setLevel(logging.INFO)
            sdk.propagate = False
        foxglove.set_log_level(logging.INFO)
    return _EVENTS


class LiveServer:
    """A Foxglove WebSocket server with one channel per topic; :meth:`log` sends a message to its subscribers."""

    def __init__(self, address: str, channels: Sequence[tuple[str, str]], typestore: Any, *,
                 transient: Callable[[str], bool], prog: str, name: str = "youbot") -> None:
        """``channels``: (topic, 'pkg/msg/Type'), each defined by ``typestore``; ``transient(topic)``: whether a
        late subscriber gets the topic's newest message."""
        import foxglove
        from foxglove.websocket import Capability

        host, port = parse_address(address)
        self.prog = prog
        self.events = _sdk_events(prog)
        self.context = foxglove.Context()
        self.transient = {t for t, _ in channels if transient(t)}
        self.newest: dict[str, tuple[int, bytes]] = {}
        self.channels: dict[str, Any] = {}
        self.typestore = typestore
        for topic, msgtype in channels:
            self.add_channel(topic, msgtype)
        try:
            self.server = foxglove.start_server(
                name=name, host=host, port=port, capabilities=[Capability.Time], context=self.context,
                server_listener=_listener(self), message_backlog_size=BACKLOG)
        except RuntimeError as exc:
            raise LiveError(f"--foxglove {address!r}: cannot serve on {host}:{port}: {exc}") from None
        self.host = host
        self.port = self.server.port
        self.told: set[str] = set()
        self._time_due = 0.0

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"ws://{host}:{self.port}"

    def add_channel(self, topic: str, msgtype: str) -> None:
        """A channel for ``topic`` with ``msgtype``'s ROS 2 definition (its dependencies included)."""
        from foxglove import Channel, Schema

        definition, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
        self.channels[topic] = Channel(topic, schema=Schema(name=msgtype, encoding="ros2msg", data=definition.encode()),
                                       message_encoding="cdr", context=self.context)

    def wanted(self, topic: str) -> bool:
        """Whether some client subscribes to ``topic`` now."""
        channel = self.channels.get(topic)
        return channel is not None and channel.has_sinks()

    def log(self, topic: str, log_ns: int, raw: bytes) -> None:
        """Send ``raw`` (``topic``'s CDR, logged at ``log_ns``) to its subscribers; /clock also sets the time."""
        channel = self.channels.get(topic)
        if channel is None:
            return
        if topic in self.transient:
            self.newest[topic] = (log_ns, raw)
        channel.log(raw, log_time=log_ns)
        if topic == CLOCK:
            self.time(header_stamp_ns(raw))
        if self.events.slow:
            self._tell_slow()

    def time(self, now_ns: int) -> None:
        """The server's time (ns), sent at most every TIME_PERIOD_S of wall time."""
        wall = time.monotonic()
        if wall >= self._time_due:
            self._time_due = wall + TIME_PERIOD_S
            self.server.broadcast_time(max(0, now_ns))

    def _tell_slow(self) -> None:
        from foxglove import StatusLevel

        slow, self.events.slow[:] = list(self.events.slow), []
        for client in slow:
            message = (f"live view: the client at {client} reads too slowly; the server drops its oldest messages "
                       f"(it queues at most {BACKLOG} per client), so what it shows has gaps")
            self.server.publish_status(message, StatusLevel.Warning, f"slow-client {client}")
            if client not in self.told:
                self.told.add(client)
                print(f"{self.prog}: {message}", file=sys.stderr, flush=True)

    def resend(self, topic: str) -> None:
        """A transient-local topic's newest message again (a client just subscribed)."""
        newest = self.newest.get(topic)
        if newest is not None:
            self.channels[topic].log(newest[1], log_time=newest[0])

    def close(self) -> None:
        """Stop serving. The SDK's stop waits to say goodbye to every client, forever to one that stopped
        reading: it gets :data:`STOP_S`, then the process goes on (and ends) without it."""
        stopping = threading.Thread(target=self.server.stop, name="live-stop", daemon=True)
        stopping.start()
        stopping.join(STOP_S)


def _listener(live: LiveServer) -> Any:
    """The SDK's server listener: a late subscriber to a transient-local topic gets its newest message."""
    from foxglove.websocket import ServerListener

    class Listener(ServerListener):
        def on_subscribe(self, _client: Any, channel: Any) -> None:
            if channel.topic in live.transient:
                live.resend(channel.topic)

    return Listener()


class LiveView:
    """What the live view serves: every topic given, and the scene computed live (unless ``scene`` is False:
    a bag that has its /tf already).

    :meth:`feed` only queues the message (a deque append, bounded: the oldest goes when it is full); a
    thread of its own serves what is queued every :data:`TIME_PERIOD_S`, so the caller (the recorder's
    callback) never waits for the server nor the scene, and the scene's kinematics run on batches.
    """

    def __init__(self, address: str, recorded: Sequence[tuple[str, str]], typestore: Any, *, prog: str,
                 transient: Callable[[str], bool], scene: bool = True) -> None:
        from youbot_bag.scene import SCENE_PATHS, LiveScene

        extra = [(t, topics.spec(t).msgtype) for t in SCENE_PATHS] if scene else []
        given = {t for t, _ in recorded}
        self.server = LiveServer(address, [*recorded, *(c for c in extra if c[0] not in given)], typestore,
                                 transient=transient, prog=prog)
        self.scene = LiveScene(typestore) if scene else None
        self.prog = prog
        self.queue: deque[tuple[str, int, bytes]] = deque(maxlen=QUEUE)
        self.behind = 0  #: messages the view dropped because it fell behind the run
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="live-view", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        return self.server.url

    def feed(self, topic: str, log_ns: int, raw: bytes) -> None:
        """One message of the run, to be served as it is, with what it brings to the scene."""
        if len(self.queue) == QUEUE:
            self.behind += 1
        self.queue.append((topic, log_ns, raw))

    def _run(self) -> None:
        while not self._stop.wait(TIME_PERIOD_S):
            self.serve()
        self.serve()

    def serve(self) -> None:
        """Serve what is queued: the messages, then the scene they bring."""
        batch = []
        while self.queue:
            batch.append(self.queue.popleft())
        for topic, log_ns, raw in batch:
            self.server.log(topic, log_ns, raw)
        if self.scene is not None and batch:
            for topic, log_ns, raw in self.scene.feed(batch, tf=self.server.wanted(TF)):
                self.server.log(topic, log_ns, raw)

    def close(self) -> None:
        """Serve what is left, then stop the server."""
        self._stop.set()
        self._thread.join()
        if self.behind:
            print(f"{self.prog}: live view: {self.behind} messages were not served (the view fell behind the run)",
                  file=sys.stderr, flush=True)
        self.server.close()
