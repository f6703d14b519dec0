"""One reader for every bag: ``with open_bag(path) as bag: for topic, t_ns, raw in bag: ...``.

As rosbags' AnyReader: a context manager over a rosbag2 directory or a bare file that yields
``(topic, log time ns, raw CDR payload)`` in log-time order (messages of one log time in the order
they were recorded), with keyword-only filters ``start_ns <= t < stop_ns``. Times are integer
nanoseconds. Besides the messages it tells each topic's type, message count and the QoS its
publishers offered (:class:`Topic`), whether the bag was complete, youbot-bag-recover's note, and
the typestore that decodes its payloads.

Each file of the bag (a directory's ``*.mcap`` in name order, or the file given) is read by the
first of these that can:

1. An MCAP (it starts with the MCAP magic) is walked with :func:`~youbot_bag.mcap_scan.scan_mcap`,
   ten times faster than a reader that decodes every record (the recorder closes a chunk per
   message). The scan keeps every message before the first record a crash cut short: a killed
   recorder's file, without summary, footer or metadata.yaml, reads as a truncated bag.
2. An MCAP with compressed chunks (``ros2 bag record``'s default) is left by the scan to rosbags'
   AnyReader, which needs the file's summary and index ...
3. ... and if AnyReader refuses it (compressed, and cut short by a crash), it is streamed record by
   record with the mcap package (:func:`~youbot_bag.mcap_scan.read_surviving`) up to the break.
4. Anything else goes to AnyReader: a directory without ``.mcap`` files whose metadata.yaml names
   another storage (sqlite3), a rosbag1 ``.bag`` file (its payloads converted to CDR).

Whatever the path, the payloads are the bytes the bag holds; types the Jazzy typestore lacks are
decoded with the bag's own definitions (its MCAP schemas, or AnyReader's types).

>>> bag = BagReader(Path("b"), {"/a": Topic("/a", "std_msgs/msg/String", 3)},
...                 [("/a", 10, b"x"), ("/a", 20, b"y"), ("/a", 30, b"z")], start_ns=20)
>>> [(t, raw) for _, t, raw in bag]
[(20, b'y'), (30, b'z')]
"""

from __future__ import annotations

import bisect
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from youbot_bag.errors import BagError
from youbot_bag.mcap_scan import Recovered

#: The metadata.yaml custom_data key youbot-bag-recover writes, and the reader reports.
RECOVERED_KEY = "youbot.recovered"
COMPLETE = "the file was complete"

Message = tuple[str, int, bytes]  #: (topic, log time ns, raw CDR)


@dataclass(frozen=True)
class Topic:
    """A topic of the bag: its type, how many messages it has, the QoS profiles its publishers offered."""

    name: str
    msgtype: str  #: 'pkg/msg/Type'
    count: int
    offered_qos: tuple = ()  #: rosbags Qos of its first channel, as recorded (``offered_qos_profiles``); () if none


@dataclass
class BagReader:
    """An open bag: its :attr:`topics`; iterating it gives its messages in the window, in log-time order."""

    path: Path
    topics: dict[str, Topic]
    messages: list[Message] = field(repr=False)  #: every message of the bag, in log-time order
    complete: bool = True  #: False: a file was cut short (a crash); the messages are those before the break
    reason: str = COMPLETE  #: why reading stopped: "the file was complete", else which file broke and how
    recovered: str = ""  #: youbot-bag-recover's note (what was recovered from where), '' for a recorded bag
    typestore: Any = None  #: decodes the payloads (:meth:`deserialize`)
    start_ns: int | None = None  #: the window: start_ns <= log time < stop_ns (None: unbounded)
    stop_ns: int | None = None
    closed: bool = False

    def __iter__(self) -> Iterator[Message]:
        if self.closed:
            raise ValueError(f"{str(self.path)!r}: the bag is closed (read it inside the with block)")
        messages, log_time = self.messages, lambda m: m[1]
        lo = 0 if self.start_ns is None else bisect.bisect_left(messages, self.start_ns, key=log_time)
        hi = len(messages) if self.stop_ns is None else max(lo, bisect.bisect_left(messages, self.stop_ns, key=log_time))
        return (messages[i] for i in range(lo, hi))

    def deserialize(self, raw: bytes, msgtype: str) -> Any:
        """The message object of one of this bag's payloads."""
        return self.typestore.deserialize_cdr(raw, msgtype)


@contextmanager
def open_bag(path: str | Path, *, start_ns: int | None = None, stop_ns: int | None = None) -> Iterator[BagReader]:
    """Open a rosbag2 directory or a bag file: a :class:`BagReader` of its messages in ``[start_ns, stop_ns)``.

    BagError (one line, naming the path) when it cannot be read at all: missing, not a bag,
    unreadable, nothing readable in it, a topic recorded with two types or with none.
    """
    reader = read(Path(path))
    reader.start_ns, reader.stop_ns = start_ns, stop_ns
    try:
        yield reader
    finally:
        reader.closed = True
        reader.messages = []


# --- the fallback chain ---------------------------------------------------------------------------

@dataclass
class _File:
    """What one file gave: its channels, messages in its own order, and the types to decode them."""

    connections: dict[int, tuple[str, str]]  #: channel id -> (topic, type)
    qos: dict[int, tuple]  #: channel id -> offered Qos profiles
    messages: list[tuple[int, int, bytes]]  #: (channel id, log time ns, raw)
    complete: bool
    reason: str
    definitions: dict[str, tuple[str, str]] = field(default_factory=dict)  #: type -> (encoding, text)
    store: Any = None  #: AnyReader's typestore, when AnyReader read the file


def read(path: Path) -> BagReader:
    """Every message of the bag at ``path``, each file read by the first reader of the chain that can."""
    where = repr(str(path))
    if not path.exists():
        raise BagError(f"{where}: no such file or directory")
    files = _files(path)
    parts = [_read_file(f, where) for f in files]
    types: dict[str, str] = {}
    qos: dict[str, tuple] = {}
    counts: dict[str, int] = {}
    messages: list[Message] = []
    for part in parts:
        for cid, (topic, msgtype) in part.connections.items():
            if types.setdefault(topic, msgtype) != msgtype:
                raise BagError(f"{where}: topic {topic} is recorded with two types, {types[topic]} and {msgtype}")
            qos.setdefault(topic, part.qos.get(cid, ()))  # a topic's first channel, as youbot-bag-play offers it
            counts.setdefault(topic, 0)
        for cid, t_ns, raw in part.messages:
            topic = part.connections[cid][0]
            counts[topic] += 1
            messages.append((topic, t_ns, raw))
    messages.sort(key=lambda m: m[1])  # stable: recorded order within one log time, the files in name order
    topics = {t: Topic(t, types[t], counts[t], qos[t]) for t in types}
    broken = [(f, p) for f, p in zip(files, parts) if not p.complete]
    reason = "; ".join(f"{f.name}: {p.reason}" for f, p in broken) or COMPLETE
    if not messages and broken:
        raise BagError(f"{where}: not a readable bag: no message could be read ({reason})")
    if untyped := sorted(t.name for t in topics.values() if t.count and not t.msgtype):
        raise BagError(f"{where}: topic {untyped[0]} has no message type")
    store = parts[0].store if len(parts) == 1 and parts[0].store is not None else _typestore(parts, topics)
    return BagReader(path, topics, messages, not broken, reason, _recovered(path), store)


def _files(path: Path) -> list[Path]:
    """The files to read: ``path`` itself, or a bag directory's .mcap files (the directory itself when its
    metadata.yaml names another storage, for AnyReader)."""
    if not path.is_dir():
        return [path]
    files = sorted(path.glob("*.mcap"))
    if files:
        return files
    if (path / "metadata.yaml").exists():
        return [path]
    raise BagError(f"{str(path)!r}: not a bag: no .mcap file and no metadata.yaml in the directory")


def _read_file(path: Path, where: str) -> _File:
    from youbot_bag.mcap_scan import is_mcap, read_surviving, scan_mcap

    try:
        if path.is_file() and path.stat().st_size == 0:  # a recorder killed before it wrote its header
            raise BagError(f"{where}: not a readable bag: {path.name} is empty")
        mcap = path.is_file() and is_mcap(path)
        rec = scan_mcap(path) if mcap else None
    except OSError as exc:
        raise BagError(f"{where}: cannot read: {exc.strerror}") from None
    if rec is not None:
        return _from_recovered(rec)
    from rosbags.highlevel import AnyReaderError

    try:
        return _read_anyreader(path)
    except Exception as exc:  # noqa: BLE001 - rosbags raises plain errors on damaged files too
        error = str(exc) if isinstance(exc, AnyReaderError) else f"{type(exc).__name__}: {exc}"
    if not mcap:
        why = "it is not an MCAP file (no MCAP magic at its start) and rosbags cannot read it" if path.is_file() \
            else "rosbags cannot read it"
        raise BagError(f"{where}: not a readable bag: {why} ({error})")
    rec = read_surviving(path)
    part = _from_recovered(rec)
    part.complete, part.reason = False, f"{error}; {rec.reason}"
    return part


def _from_recovered(rec: Recovered) -> _File:
    from youbot_bag.mcap_scan import offered_qos

    return _File(rec.connections, {cid: tuple(offered_qos(m)) for cid, m in rec.channel_metadata.items()},
                 rec.messages, rec.complete, rec.reason, rec.definitions)


def _read_anyreader(path: Path) -> _File:
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import ConnectionExtRosbag2

    from youbot_bag.typestore import typestore

    with AnyReader([path], default_typestore=typestore()) as reader:
        store = reader.typestore  # the reader swaps in an empty one when it closes; this one stays usable
        ids = {id(c): i for i, c in enumerate(reader.connections)}
        connections = {i: (c.topic, c.msgtype) for i, c in enumerate(reader.connections)}
        qos = {i: tuple(c.ext.offered_qos_profiles) for i, c in enumerate(reader.connections)
               if isinstance(c.ext, ConnectionExtRosbag2)}
        if reader.is2:
            messages = [(ids[id(c)], int(t), bytes(raw)) for c, t, raw in reader.messages()]
        else:  # rosbag1: its own serialisation; CDR like every other bag's
            messages = [(ids[id(c)], int(t), bytes(store.ros1_to_cdr(raw, c.msgtype))) for c, t, raw in reader.messages()]
    return _File(connections, qos, messages, True, COMPLETE, store=store)


def _typestore(parts: list[_File], topics: dict[str, Topic]) -> Any:
    """The Jazzy typestore, or (when the bag has types it lacks) a copy extended with the bag's own definitions."""
    from youbot_bag.typestore import extended, typestore

    base = typestore()
    missing = {t.msgtype for t in topics.values() if t.msgtype and t.msgtype not in base.fielddefs}
    if not missing:
        return base
    types: dict[str, Any] = {}
    for part in parts:
        if part.store is not None:
            types.update(part.store.fielddefs)
        types.update(_parse(part.definitions, missing))
    return extended({k: v for k, v in types.items() if k not in base.fielddefs})


def _parse(definitions: dict[str, tuple[str, str]], wanted: set[str]) -> dict[str, Any]:
    """The types of the MCAP schemas (ros2msg or ros2idl text) of ``wanted``, parsed as AnyReader parses them."""
    from rosbags.typesys import get_types_from_idl, get_types_from_msg

    types: dict[str, Any] = {}
    for name in sorted(wanted & definitions.keys()):
        encoding, text = definitions[name]
        try:
            if encoding == "ros2msg":
                types.update(get_types_from_msg(text, name))
                continue
            sep = "=" * 80 + "\n"  # ros2idl: one IDL, or several, each after a separator and an 'IDL: ' line
            idls = [part.split("\n", 1)[1] for part in text.split(sep)[1:]] if text.startswith(f"{sep}IDL: ") else [text]
            for idl in idls:
                types.update(get_types_from_idl(idl))
        except Exception:  # noqa: BLE001 - a definition rosbags cannot parse: that type stays undecodable
            continue
    return types


def _recovered(path: Path) -> str:
    """The youbot-bag-recover note in the bag's metadata.yaml custom_data ('' if none)."""
    import yaml

    meta = path / "metadata.yaml" if path.is_dir() else path.with_name("metadata.yaml")
    try:
        doc = yaml.safe_load(meta.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return ""
    custom = ((doc or {}).get("rosbag2_bagfile_information") or {}).get("custom_data") or {}
    return str(custom.get(RECOVERED_KEY, ""))
