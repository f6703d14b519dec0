"""A Foxglove WebSocket client for the tests: the ``websockets`` package speaking ``foxglove.sdk.v1``.

What Foxglove does when it opens a live connection: read the server info and the channels it
advertises, subscribe to some, then take binary message data (opcode 1: subscription id, log time,
payload), time (opcode 2) and JSON statuses. :meth:`FoxgloveClient.decode` decodes a payload with the
schema the server advertised for its channel (parsed by rosbags, as a reader of the MCAP schemas),
never with the product's own types. :func:`stalled_socket` is a client that subscribes and then never
reads a byte.
"""

from __future__ import annotations

import base64
import json
import os
import socket
import struct
import threading
import time
from dataclasses import dataclass, field
from typing import Any

SUBPROTOCOL = "foxglove.sdk.v1"
OP_MESSAGE_DATA, OP_TIME = 1, 2


@dataclass
class Received:
    """Everything a client took, by kind."""

    messages: dict[str, list[tuple[int, bytes]]] = field(default_factory=dict)  #: topic -> (log time, payload)
    times: list[int] = field(default_factory=list)
    statuses: list[dict] = field(default_factory=list)


class FoxgloveClient:
    """Connects, learns the channels; :meth:`subscribe` then receives in a thread until :meth:`close`."""

    def __init__(self, url: str, *, timeout_s: float = 30.0) -> None:
        from websockets.sync.client import connect

        deadline = time.monotonic() + timeout_s
        while True:
            try:
                self.ws = connect(url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=5)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        self.info = json.loads(self.ws.recv(timeout=10))
        self.channels: dict[str, dict] = {}
        self.received = Received()
        self._subs: dict[int, str] = {}
        self._types: dict[str, Any] = {}
        self._thread: threading.Thread | None = None

    def wait_for_channels(self, topics: list[str], timeout_s: float = 30.0) -> None:
        """Read advertisements until every topic of ``topics`` is advertised."""
        deadline = time.monotonic() + timeout_s
        while not set(topics) <= set(self.channels):
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"not advertised: {sorted(set(topics) - set(self.channels))}")
            self._take(self.ws.recv(timeout=left))

    def subscribe(self, topics: list[str]) -> None:
        self.wait_for_channels(topics)
        subs = [{"id": i, "channelId": self.channels[t]["id"]} for i, t in enumerate(topics, start=len(self._subs))]
        self._subs.update({s["id"]: t for s, t in zip(subs, topics)})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()

    def _run(self) -> None:
        from websockets.exceptions import ConnectionClosed

        try:
            for frame in self.ws:
                self._take(frame)
        except ConnectionClosed:
            pass

    def _take(self, frame: str | bytes) -> None:
        if isinstance(frame, str):
            msg = json.loads(frame)
            if msg["op"] == "advertise":
                self.channels.update({c["topic"]: c for c in msg["channels"]})
            elif msg["op"] == "status":
                self.received.statuses.append(msg)
            return
        if frame[0] == OP_MESSAGE_DATA:
            sub, log_ns = struct.unpack_from("<IQ", frame, 1)
            self.received.messages.setdefault(self._subs[sub], []).append((log_ns, bytes(frame[13:])))
        elif frame[0] == OP_TIME:
            self.received.times.append(struct.unpack_from("<Q", frame, 1)[0])

    def decode(self, topic: str, payload: bytes) -> Any:
        """A payload decoded with the schema advertised for ``topic`` (encoding ros2msg, raw CDR)."""
        channel = self.channels[topic]
        assert (channel["encoding"], channel["schemaEncoding"]) == ("cdr", "ros2msg"), channel
        name = channel["schemaName"]
        if name not in self._types:
            from rosbags.typesys import Stores, get_typestore, get_types_from_msg

            store = get_typestore(Stores.EMPTY)
            store.register(get_types_from_msg(channel["schema"], name))
            self._types[name] = store
        return self._types[name].deserialize_cdr(payload, name)

    def close(self) -> None:
        self.ws.close()
        if self._thread is not None:
            self._thread.join(timeout=10)


def _frame(text: str) -> bytes:
    """A masked WebSocket text frame (what a client sends)."""
    data, mask = text.encode(), os.urandom(4)
    size = bytes([0x80 | len(data)]) if len(data) < 126 else bytes([0x80 | 126]) + len(data).to_bytes(2, "big")
    return bytes([0x81]) + size + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data))


def stalled_socket(host: str, port: int, channel_ids: list[int], *, timeout_s: float = 30.0) -> socket.socket:
    """A client that opens the WebSocket, takes what the server sends first (its info and channels: the
    server gives up on a client that does not take those), subscribes to ``channel_ids`` and from then on
    never reads a byte, its receive buffer as small as the kernel allows: a viewer that froze."""
    deadline = time.monotonic() + timeout_s
    while True:
        sock = socket.socket()
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1024)  # before connecting: the window it offers
        try:
            sock.connect((host, port))
            break
        except OSError:
            sock.close()
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(f"GET / HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                 f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {SUBPROTOCOL}"
                 "\r\n\r\n".encode())
    sock.settimeout(0.5)
    try:
        while sock.recv(65536):
            pass
    except TimeoutError:
        pass
    sock.sendall(_frame(json.dumps({"op": "subscribe",
                                    "subscriptions": [{"id": i, "channelId": c} for i, c in enumerate(channel_ids)]})))
    return sock


def free_port() -> int:
    """A TCP port nobody listens on now (the kernel's pick), for a server the test starts next."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
