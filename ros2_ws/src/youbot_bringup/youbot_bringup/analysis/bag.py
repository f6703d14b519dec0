"""Reading a recorded bag into memory: every message deserialised, per topic, with its log time.

Bags are read with ``rosbags.highlevel.AnyReader`` (a rosbag2 directory or a bare ``.mcap``).
A recorder that was killed leaves an MCAP without its summary and footer, which AnyReader
refuses ("File end magic is invalid"). Then the file is streamed record by record with the
``mcap`` package's StreamReader up to the break, and the bag is marked truncated; the
messages are still deserialised by rosbags' typestore, so both paths give the same objects.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from youbot_core.errors import InputError

#: Raw payloads are deserialised with this store when the bag carries no definitions of its own.
TYPESTORE = "ROS2_JAZZY"


class BagError(InputError):
    """The bag cannot be analysed: missing, empty, corrupt, or lacking a required topic."""


@dataclass
class Bag:
    """Every message of a bag: ``topics[name]`` is a time-ordered list of (log time ns, message)."""

    path: Path
    topics: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)
    msgtypes: dict[str, str] = field(default_factory=dict)
    truncated: bool = False
    truncation_reason: str = ""
    #: Non-empty when the bag was rebuilt by youbot-bag-recover: what was recovered from where.
    recovered: str = ""

    def count(self, topic: str) -> int:
        """Messages recorded on ``topic`` (0 if absent)."""
        return len(self.topics.get(topic, ()))

    def messages(self, topic: str) -> list[Any]:
        """The messages of ``topic`` in log-time order (empty if absent)."""
        return [m for _, m in self.topics.get(topic, ())]

    def require(self, *topics: str) -> None:
        """BagError naming the first topic that has no messages."""
        for t in topics:
            if not self.topics.get(t):
                have = ", ".join(sorted(self.topics)) or "none"
                raise BagError(f"{self.path}: required topic {t} has no messages (topics in the bag: {have})")


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(getattr(Stores, TYPESTORE))


def _mcap_files(path: Path) -> list[Path]:
    """The files to read: the bag directory itself if it has metadata.yaml, else its .mcap files."""
    if path.is_dir() and not (path / "metadata.yaml").exists():
        files = sorted(path.glob("*.mcap"))
        if not files:
            raise BagError(f"{path}: not a bag: no metadata.yaml and no .mcap file in the directory")
        return files
    return [path]


def _read_anyreader(path: Path, bag: Bag) -> None:
    from rosbags.highlevel import AnyReader

    store = _typestore()
    with AnyReader([path], default_typestore=store) as reader:
        for conn in reader.connections:
            bag.msgtypes[conn.topic] = conn.msgtype
            bag.topics.setdefault(conn.topic, [])
        for conn, t_ns, raw in reader.messages():
            bag.topics[conn.topic].append((int(t_ns), reader.deserialize(raw, conn.msgtype)))


def _read_stream(path: Path, bag: Bag) -> str:
    """Messages of a footerless MCAP up to the first unreadable record; returns why it stopped."""
    from youbot_bringup.recover import read_surviving

    store = _typestore()
    rec = read_surviving(path)
    for topic, msgtype in rec.connections.values():
        bag.msgtypes[topic] = msgtype
        bag.topics.setdefault(topic, [])
    for cid, t_ns, raw in rec.messages:
        topic, msgtype = rec.connections[cid]
        bag.topics[topic].append((t_ns, store.deserialize_cdr(raw, msgtype)))
    return rec.reason


def _recovered_marker(path: Path) -> str:
    """The youbot-bag-recover note in a bag directory's metadata.yaml custom_data ('' if none)."""
    import yaml

    from youbot_bringup.recover import RECOVERED_KEY

    meta = path / "metadata.yaml" if path.is_dir() else path.with_name("metadata.yaml")
    try:
        doc = yaml.safe_load(meta.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return ""
    custom = ((doc or {}).get("rosbag2_bagfile_information") or {}).get("custom_data") or {}
    return str(custom.get(RECOVERED_KEY, ""))


def read_bag(path: str | Path) -> Bag:
    """All messages of a rosbag2 directory or an ``.mcap`` file; BagError if it cannot be read at all."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such file or directory")
    bag = Bag(path, recovered=_recovered_marker(path))
    from rosbags.highlevel import AnyReaderError

    for file in _mcap_files(path):
        try:
            _read_anyreader(file, bag)
            continue
        except AnyReaderError as exc:
            error = str(exc)
        except Exception as exc:  # noqa: BLE001 - rosbags raises plain errors on damaged files too
            error = f"{type(exc).__name__}: {exc}"
        mcap = file if file.is_file() else next(iter(sorted(file.glob("*.mcap"))), None)
        if mcap is None or not _starts_as_mcap(mcap):
            raise BagError(f"{path}: not a readable bag ({error})")
        reason = _read_stream(mcap, bag)
        bag.truncated = True
        bag.truncation_reason = f"{mcap.name}: {error}; {reason}"
    for msgs in bag.topics.values():
        msgs.sort(key=lambda m: m[0])
    if not any(bag.topics.values()):
        raise BagError(f"{path}: the bag is empty (no messages{', truncated' if bag.truncated else ''})")
    return bag


def _starts_as_mcap(path: Path) -> bool:
    """Whether the file begins with the MCAP magic (else it is not a truncated MCAP but something else)."""
    with path.open("rb") as fh:
        return fh.read(8) == b"\x89MCAP0\r\n"
