"""A recorded bag in memory: every message per topic with its log time, decoded on demand.

:func:`read_bag` takes the raw CDR payloads of every topic from :func:`youbot_bag.reader.open_bag`
(the one reader, with its fallbacks for compressed, truncated and other bags). A topic's messages
are deserialised (the bag's typestore) only when the analysis first asks for that topic, so the
per-tick topics nobody reads (``/tf``, the commands, ``/odom``) cost nothing, and header stamps
come straight from the payloads' first bytes in bulk (:meth:`Bag.stamps_ns`, for the latencies).
A bag a crash cut short is marked truncated, with the messages before the break.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from youbot_bag.cdr import header_stamp_ns, starts_with_stamp
from youbot_bag.errors import BagError
from youbot_bag.typestore import typestore
from youbot_core.stamps import stamp_to_ns

if TYPE_CHECKING:
    from youbot_analysis.cdr_columns import Columns


class TopicMessages(MutableMapping):
    """``topic -> [(log time ns, message), ...]`` in log-time order, each topic deserialised on first access.

    Behaves as the dict it replaces; :meth:`count` and :meth:`log_times_ns` never decode.
    """

    def __init__(self, store: Any = None) -> None:
        self._store = store
        self._raw: dict[str, list[tuple[int, bytes]]] = {}
        self._types: dict[str, str] = {}
        self._decoded: dict[str, list[tuple[int, Any]]] = {}

    def add_raw(self, topic: str, msgtype: str, items: list[tuple[int, bytes]]) -> None:
        """Payloads of ``topic`` (appended to what it has, kept in log-time order)."""
        if topic in self._decoded:
            self._decoded[topic].extend((t, self._store.deserialize_cdr(raw, msgtype)) for t, raw in items)
            self._decoded[topic].sort(key=lambda m: m[0])
            return
        have = self._raw.setdefault(topic, [])
        have.extend(items)
        have.sort(key=lambda m: m[0])
        self._types[topic] = msgtype

    def raw(self, topic: str) -> list[tuple[int, bytes]] | None:
        """(log time, CDR bytes) of a topic not yet decoded, else None."""
        return None if topic in self._decoded else self._raw.get(topic)

    def msgtype(self, topic: str) -> str:
        return self._types.get(topic, "")

    def count(self, topic: str) -> int:
        if topic in self._decoded:
            return len(self._decoded[topic])
        return len(self._raw.get(topic, ()))

    def log_times_ns(self, topic: str) -> NDArray[np.int64]:
        items = self._decoded.get(topic, self._raw.get(topic, ()))
        return np.fromiter((t for t, _ in items), dtype=np.int64, count=len(items))

    def __getitem__(self, topic: str) -> list[tuple[int, Any]]:
        if topic not in self._decoded:
            raw = self._raw.pop(topic)  # KeyError: not in the bag
            msgtype = self._types[topic]
            deserialize = self._store.deserialize_cdr
            self._decoded[topic] = [(t, deserialize(data, msgtype)) for t, data in raw]
        return self._decoded[topic]

    def __setitem__(self, topic: str, messages: list[tuple[int, Any]]) -> None:
        self._raw.pop(topic, None)
        self._decoded[topic] = messages

    def __delitem__(self, topic: str) -> None:
        if topic not in self._decoded and topic not in self._raw:
            raise KeyError(topic)
        self._decoded.pop(topic, None)
        self._raw.pop(topic, None)

    def __iter__(self) -> Iterator[str]:
        yield from self._decoded
        yield from (t for t in self._raw if t not in self._decoded)

    def __len__(self) -> int:
        return len(self._decoded) + sum(1 for t in self._raw if t not in self._decoded)

    def __contains__(self, topic: object) -> bool:
        return topic in self._decoded or topic in self._raw


@dataclass
class Bag:
    """Every message of a bag: ``topics[name]`` is a time-ordered list of (log time ns, message)."""

    path: Path
    topics: MutableMapping[str, list[tuple[int, Any]]] = field(default_factory=TopicMessages)
    msgtypes: dict[str, str] = field(default_factory=dict)
    truncated: bool = False
    truncation_reason: str = ""
    #: Non-empty when the bag was rebuilt by youbot-bag-recover: what was recovered from where.
    recovered: str = ""
    #: Decodes its payloads: the Jazzy typestore, with the bag's own definitions of types it lacks.
    typestore: Any = field(default_factory=typestore)

    def count(self, topic: str) -> int:
        """Messages recorded on ``topic`` (0 if absent); nothing is decoded."""
        if isinstance(self.topics, TopicMessages):
            return self.topics.count(topic)
        return len(self.topics.get(topic, ()))

    def messages(self, topic: str) -> list[Any]:
        """The messages of ``topic`` in log-time order (empty if absent)."""
        return [m for _, m in self.topics.get(topic, ())]

    def log_times_ns(self, topic: str) -> NDArray[np.int64]:
        """Log times of ``topic`` (ns), in order; nothing is decoded."""
        if isinstance(self.topics, TopicMessages):
            return self.topics.log_times_ns(topic)
        return np.array([t for t, _ in self.topics.get(topic, ())], dtype=np.int64)

    def stamps_ns(self, topic: str) -> NDArray[np.int64] | None:
        """Header stamps of ``topic`` (ns) in log-time order, or None if its messages carry none.

        Read from the payloads' first bytes while the topic is not decoded (4 bytes of CDR
        encapsulation, then int32 sec and uint32 nanosec), else from the messages.
        """
        raw = self.topics.raw(topic) if isinstance(self.topics, TopicMessages) else None
        if raw is not None:
            if not raw or not starts_with_stamp(self.typestore, self.msgtypes.get(topic, "")):
                return None
            try:
                return np.array([header_stamp_ns(data) for _, data in raw], dtype=np.int64)
            except (IndexError, struct.error):
                pass  # too short for a stamp: decode instead
        items = self.topics.get(topic, ())
        if not items or not hasattr(items[0][1], "header"):
            return None
        return np.array([stamp_to_ns(m.header.stamp.sec, m.header.stamp.nanosec) for _, m in items], dtype=np.int64)

    def columns(self, topic: str) -> Columns | None:
        """Every message of ``topic`` as numpy columns, decoded in bulk from the payloads
        (:mod:`~youbot_analysis.cdr_columns`); None when the topic is absent, already
        decoded, or its messages do not share one layout (then use :attr:`topics`)."""
        raw = self.topics.raw(topic) if isinstance(self.topics, TopicMessages) else None
        if not raw:
            return None
        from youbot_analysis.cdr_columns import columns

        return columns(self.typestore, self.msgtypes.get(topic, ""), [data for _, data in raw])

    def require(self, *topics: str) -> None:
        """BagError naming the first topic that has no messages."""
        for t in topics:
            if not self.count(t):
                have = ", ".join(sorted(self.topics)) or "none"
                raise BagError(f"{self.path}: required topic {t} has no messages (topics in the bag: {have})")


def read_bag(path: str | Path) -> Bag:
    """All messages of a rosbag2 directory or a bag file; BagError if it cannot be read at all or holds none."""
    from youbot_bag.reader import open_bag

    path = Path(path)
    with open_bag(path) as reader:
        bag = Bag(path, topics=TopicMessages(reader.typestore), truncated=not reader.complete,
                  truncation_reason="" if reader.complete else reader.reason, recovered=reader.recovered,
                  typestore=reader.typestore)
        per_topic: dict[str, list[tuple[int, bytes]]] = {name: [] for name in reader.topics}
        for topic, t_ns, raw in reader:
            per_topic[topic].append((t_ns, raw))
    for name, topic in reader.topics.items():
        bag.msgtypes[name] = topic.msgtype
        bag.topics.add_raw(name, topic.msgtype, per_topic[name])
    if not any(bag.count(t) for t in bag.topics):
        raise BagError(f"{path}: the bag is empty (no messages{', truncated' if bag.truncated else ''})")
    return bag
