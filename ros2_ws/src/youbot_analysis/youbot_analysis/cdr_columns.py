"""Bulk CDR decoding: all messages of a topic into numpy columns at once, when they share one layout.

A topic the graph publishes every tick has the same layout in every message: the same joint
names, frame ids and sequence lengths, so every number sits at the same byte offset. One
message is walked field by field with the type's definition (rosbags' typestore); then the
payloads are stacked into an (n, L) byte matrix, the bytes that fix the layout (sequence
counts, strings) are checked equal in every row, and each numeric field is one strided view.
No message object is built. When the layout differs between messages (another writer, changing
names) :func:`columns` returns None and the caller decodes message by message.

CDR (XCDR1, what ROS 2 writes): a 4-byte encapsulation header (byte 1 is 1 for little-endian),
then the fields in order, each primitive aligned to its size counted from after the header;
strings and sequences are a uint32 count, then the elements.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

_ORIGIN = 4  #: alignment counts from the end of the encapsulation header
_PRIMITIVES = {
    "bool": "u1", "byte": "u1", "char": "u1", "uint8": "u1", "int8": "i1",
    "uint16": "<u2", "int16": "<i2", "uint32": "<u4", "int32": "<i4", "float32": "<f4",
    "uint64": "<u8", "int64": "<i8", "float64": "<f8",
}
_U32 = struct.Struct("<I")


@dataclass
class Layout:
    """Where one message's fields are: numbers (path -> offset, dtype, count), strings, fixed bytes."""

    numbers: dict[str, tuple[int, str, int, bool]] = field(default_factory=dict)  # offset, dtype, count, vector
    strings: dict[str, str | list[str]] = field(default_factory=dict)
    fixed: list[tuple[int, int]] = field(default_factory=list)  #: (offset, size): equal in every message
    end: int = 0


@dataclass
class Columns:
    """Every message of a topic as arrays: ``numbers[path]`` is (n,) for a scalar, (n, k) for a sequence."""

    n: int
    numbers: dict[str, NDArray]
    strings: dict[str, str | list[str]]

    def stacked(self, *paths: str) -> NDArray[np.float64]:
        """(n, len(paths)) of scalar fields as float64.

        >>> c = Columns(2, {"a": np.array([1, 2]), "b": np.array([0.5, 0.25])}, {})
        >>> c.stacked("b", "a").tolist()
        [[0.5, 1.0], [0.25, 2.0]]
        """
        return np.column_stack([self.numbers[p].astype(np.float64) for p in paths]).reshape(self.n, len(paths))


def _align(pos: int, size: int) -> int:
    """The next offset at which a ``size``-byte primitive may start.

    >>> _align(5, 4), _align(8, 8), _align(13, 8)
    (8, 12, 20)
    """
    return _ORIGIN + -(-(pos - _ORIGIN) // size) * size


class _Walk:
    def __init__(self, store: Any, buf: bytes) -> None:
        self.store, self.buf, self.out = store, bytes(buf), Layout()

    def count(self, pos: int) -> tuple[int, int]:
        pos = _align(pos, 4)
        self.out.fixed.append((pos, 4))
        return _U32.unpack_from(self.buf, pos)[0], pos + 4

    def string(self, pos: int) -> tuple[str, int]:
        n, pos = self.count(pos)
        self.out.fixed.append((pos, n))
        return self.buf[pos:pos + max(n - 1, 0)].decode("utf-8"), pos + n

    def message(self, msgtype: str, pos: int, prefix: str) -> int:
        for name, (kind, desc) in self.store.fielddefs[msgtype][1]:
            pos = self.node(getattr(kind, "name", ""), desc, pos, prefix + name)
        return pos

    def node(self, kind: str, desc: Any, pos: int, path: str) -> int:
        if kind == "NAME":
            return self.message(desc, pos, path + ".")
        if kind == "BASE":
            return self.elements(("BASE", desc), 1, pos, path, scalar=True)
        sub, length = desc
        sub = (getattr(sub[0], "name", ""), sub[1])
        if kind == "SEQUENCE":
            length, pos = self.count(pos)
        return self.elements(sub, length, pos, path, scalar=False)

    def elements(self, sub: tuple[str, Any], n: int, pos: int, path: str, *, scalar: bool) -> int:
        kind, desc = sub
        if kind == "BASE" and desc[0] in _PRIMITIVES:
            dtype = _PRIMITIVES[desc[0]]
            size = np.dtype(dtype).itemsize
            pos = _align(pos, size) if n else pos
            self.out.numbers[path] = (pos, dtype, n, not scalar)
            return pos + n * size
        if kind == "BASE" and desc[0] == "string":
            texts = []
            for _ in range(n):
                text, pos = self.string(pos)
                texts.append(text)
            self.out.strings[path] = texts[0] if scalar else texts
            return pos
        if kind == "NAME":
            for i in range(n):
                pos = self.message(desc, pos, f"{path}[{i}].")
            return pos
        raise ValueError(f"{path}: no bulk decoding for {kind} {desc}")


def layout(store: Any, msgtype: str, payload: bytes) -> Layout | None:
    """The field offsets of one little-endian CDR message, or None if it cannot be walked."""
    if len(payload) < _ORIGIN or payload[1] != 1 or msgtype not in store.fielddefs:
        return None
    walk = _Walk(store, payload)
    try:
        walk.out.end = walk.message(msgtype, _ORIGIN, "")
    except (ValueError, struct.error, UnicodeDecodeError, KeyError):
        return None
    return walk.out if walk.out.end <= len(payload) else None


def columns(store: Any, msgtype: str, payloads: list[bytes]) -> Columns | None:
    """Every payload decoded into arrays in one pass, or None if they do not share one layout."""
    if not payloads:
        return None
    lay = layout(store, msgtype, payloads[0])
    size = len(payloads[0])
    if lay is None or any(len(p) != size for p in payloads):
        return None
    rows = np.frombuffer(b"".join(payloads), dtype=np.uint8).reshape(len(payloads), size)
    for offset, width in lay.fixed:
        block = rows[:, offset:offset + width]
        if width and not np.array_equal(block, np.broadcast_to(block[0], block.shape)):
            return None
    numbers = {}
    for path, (offset, dtype, count, vector) in lay.numbers.items():
        width = np.dtype(dtype).itemsize * count
        values = np.ascontiguousarray(rows[:, offset:offset + width]).view(dtype).reshape(len(payloads), count)
        numbers[path] = values if vector else values[:, 0]
    return Columns(len(payloads), numbers, lay.strings)
