"""An MCAP file record by record: every schema, channel and message, raw, in file order, up to a break.

Two readers give the same :class:`Recovered`. :func:`read_surviving` is the reference: the ``mcap``
package's StreamReader, which decodes every record field by field. The recorder closes one chunk
per message (crash safety), so a default run's bag holds about 40,000 chunks and that takes
seconds; :func:`scan_mcap` walks the same records with ``struct`` over one buffer, ten times
faster. The scan only handles uncompressed chunks (what the recorder writes); for anything else it
returns None and the caller uses the reference. Both stop at the first record that does not fit
in the file (a crash cut it), keeping the messages before it.

Record layout (MCAP spec): opcode u8, length u64, body; strings are u32 length + UTF-8, byte
arrays u32 length + bytes.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

MCAP_MAGIC = b"\x89MCAP0\r\n"
#: Schema encodings of ROS 2 message definitions (rosbag2's MCAP storage writes ros2msg).
ROS2_SCHEMAS = ("ros2msg", "ros2idl")

OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_FOOTER = 0x03, 0x04, 0x05, 0x06, 0x02
_RECORD = struct.Struct("<BQ")
_MESSAGE = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK = struct.Struct("<QQQI")  # start time, end time, uncompressed size, uncompressed crc
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")


@dataclass
class Recovered:
    """What the stream held up to its break."""

    source: Path
    connections: dict[int, tuple[str, str]] = field(default_factory=dict)  #: channel id -> (topic, type)
    channel_metadata: dict[int, dict[str, str]] = field(default_factory=dict)  #: channel id -> its metadata (QoS)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)  #: (channel id, log time ns, CDR)
    reason: str = "the file ends without an MCAP footer"
    complete: bool = False  #: the stream reached the footer (the bag was not truncated)
    #: message type -> (schema encoding, its text): the bag's own definitions, of ROS 2 schemas
    definitions: dict[str, tuple[str, str]] = field(default_factory=dict)

    def counts(self) -> dict[str, int]:
        """Messages per topic."""
        out = {topic: 0 for topic, _ in self.connections.values()}
        for cid, _, _ in self.messages:
            out[self.connections[cid][0]] += 1
        return out


def _define(rec: Recovered, msgtype: str, encoding: str, data: bytes) -> None:
    """Keep a ROS 2 schema's text (the type's definition); other encodings (protobuf, ...) are not ours to parse."""
    if encoding in ROS2_SCHEMAS:
        rec.definitions[msgtype] = (encoding, data.decode("utf-8", "replace"))


class _Unsupported(Exception):
    """A record only the reference reader handles."""


def _string(buf: memoryview, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(buf, pos)
    return bytes(buf[pos + 4:pos + 4 + n]).decode("utf-8"), pos + 4 + n


def _channel(buf: memoryview, pos: int, rec: Recovered, schemas: dict[int, str]) -> None:
    cid, schema_id = struct.unpack_from("<HH", buf, pos)
    topic, pos = _string(buf, pos + 4)
    _encoding, pos = _string(buf, pos)
    (size,) = _U32.unpack_from(buf, pos)
    pos, end = pos + 4, pos + 4 + size
    metadata = {}
    while pos < end:
        key, pos = _string(buf, pos)
        metadata[key], pos = _string(buf, pos)
    rec.connections[cid] = (topic, schemas.get(schema_id, ""))
    rec.channel_metadata[cid] = metadata


def _records(buf: memoryview, pos: int, end: int, rec: Recovered, schemas: dict[int, str]) -> int:
    """Scan records in [pos, end); returns where it stopped (``end`` unless a record is cut short)."""
    while pos + _RECORD.size <= end:
        op, length = _RECORD.unpack_from(buf, pos)
        body, nxt = pos + _RECORD.size, pos + _RECORD.size + length
        if nxt > end:
            return pos
        if op == OP_MESSAGE:
            cid, _seq, log_time, _pub = _MESSAGE.unpack_from(buf, body)
            if cid in rec.connections:
                rec.messages.append((cid, log_time, bytes(buf[body + _MESSAGE.size:nxt])))
        elif op == OP_CHUNK:
            compression, at = _string(buf, body + _CHUNK.size)
            if compression:
                raise _Unsupported(compression)
            (size,) = _U64.unpack_from(buf, at)
            if _records(buf, at + 8, at + 8 + size, rec, schemas) != at + 8 + size:
                return pos  # a chunk cut short: the reference reader drops it whole too
        elif op == OP_CHANNEL:
            _channel(buf, body, rec, schemas)
        elif op == OP_SCHEMA:
            (sid,) = _U16.unpack_from(buf, body)
            schemas[sid], at = _string(buf, body + 2)
            encoding, at = _string(buf, at)
            (size,) = _U32.unpack_from(buf, at)
            _define(rec, schemas[sid], encoding, bytes(buf[at + 4:at + 4 + size]))
        elif op == OP_FOOTER:
            rec.complete, rec.reason = True, "the file was complete"
        pos = nxt
    return pos


def is_mcap(path: Path) -> bool:
    """Whether the file begins with the MCAP magic (a truncated MCAP still does; OSError if unreadable)."""
    with Path(path).open("rb") as fh:
        return fh.read(len(MCAP_MAGIC)) == MCAP_MAGIC


def scan_mcap(path: Path) -> Recovered | None:
    """What :func:`read_surviving` returns for ``path``, or None if the file has compressed chunks."""
    data = Path(path).read_bytes()
    if not data.startswith(MCAP_MAGIC):
        return None
    rec = Recovered(Path(path))
    buf = memoryview(data)
    try:
        stop = _records(buf, len(MCAP_MAGIC), len(buf), rec, {})
    except _Unsupported:
        return None
    except (struct.error, UnicodeDecodeError):
        stop = -1
    if not rec.complete:
        at = "" if stop < 0 else f" at byte {stop}"
        rec.reason = f"unreadable after {len(rec.messages)} messages (a record is cut short{at})"
    return rec


def read_surviving(path: Path) -> Recovered:
    """Every Schema/Channel/Message record of ``path`` up to the first one that cannot be read."""
    from mcap.records import Channel, Footer, Message, Schema
    from mcap.stream_reader import StreamReader

    rec = Recovered(path)
    schemas: dict[int, str] = {}
    with path.open("rb") as fh:
        try:
            for record in StreamReader(fh, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                    _define(rec, record.name, record.encoding, bytes(record.data))
                elif isinstance(record, Channel):
                    rec.connections[record.id] = (record.topic, schemas.get(record.schema_id, ""))
                    rec.channel_metadata[record.id] = dict(record.metadata)
                elif isinstance(record, Message) and record.channel_id in rec.connections:
                    rec.messages.append((record.channel_id, int(record.log_time), bytes(record.data)))
                elif isinstance(record, Footer):
                    rec.complete, rec.reason = True, "the file was complete"
        except Exception as exc:  # noqa: BLE001 - any decoding error is where the crash cut the file
            rec.reason = f"unreadable after {len(rec.messages)} messages ({type(exc).__name__}{': ' + str(exc) if str(exc) else ''})"
    return rec


def offered_qos(channel_metadata: Mapping[str, str]) -> list:
    """The rosbags Qos profiles in an MCAP channel's ``offered_qos_profiles`` (empty when it has none)."""
    from rosbags.rosbag2.metadata import parse_qos

    text = channel_metadata.get("offered_qos_profiles", "")
    try:
        return parse_qos(text) if text else []
    except Exception:  # noqa: BLE001 - a damaged QoS entry is no reason not to read the bag: the graph's QoS serves
        return []
