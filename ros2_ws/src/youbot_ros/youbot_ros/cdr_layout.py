"""The CDR byte layout of one ROS 2 message, computed from its definition: no rclpy here.

A message as Fast DDS puts it on the wire (and ``rclpy.serialization.serialize_message`` returns it)
is a 4-byte encapsulation header (``00 01 00 00``: plain CDR, little endian) and then the payload,
XCDR1 rules:

- a primitive of size n (1, 2, 4, 8 bytes) starts at a multiple of n counted from the payload's
  start (byte 4 of the buffer), never from the buffer's start: a float64 sits at 4 + 8·i;
- a string is a uint32 length (bytes + 1), the UTF-8 bytes and a NUL; a sequence is a uint32
  count and its elements; a fixed array is its elements alone; a nested message adds no
  alignment of its own (its first field aligns);
- an empty sequence of float64 adds no alignment after its count.

Padding is unspecified: ``serialize_message`` leaves whatever the buffer held there, and it returns
8 bytes or so more than the payload (its size estimate), also uninitialised, while a message-object
publish sends the exact payload with zeroed padding. So two correct serialisations of one message
agree on every byte except padding and trailing bytes; :attr:`CdrLayout.meaningful` masks the rest.

:func:`layout_of` walks a message instance (any rosidl-generated Python message: its ``SLOT_TYPES``
and ``get_fields_and_field_types``) and returns the clean bytes (padding zeroed, exact length) and
where every field's bytes are:

- *values*: numeric fields, by path (``header.stamp.sec``, ``position``, ``pose.pose``,
  ``points[1].positions``), each an offset, a numpy dtype and a count. They can be patched in a
  template or read from a received message without moving anything else;
- *signature*: every byte that decides where the values sit or what they mean (the encapsulation
  header, string lengths and contents: joint names, frame ids; sequence counts), merged into
  contiguous runs. A received message whose signature bytes equal the template's, and which is at
  least as long, has every value at the template's offset: each offset follows from the bytes
  before it, and those are equal or values of a fixed size.

>>> from sensor_msgs.msg import JointState
>>> lay = layout_of(JointState(name=["a"], position=[1.5]))
>>> lay.values["position"], lay.values["header.stamp.sec"].offset, len(lay.data)
(Span(offset=36, dtype='<f8', count=1), 4, 52)
>>> lay.data[4 + 32:4 + 40] == bytes.fromhex("000000000000f83f")  # 1.5 at payload offset 32 = 8·4
True
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Plain CDR, little endian, no options: the header of every message this module writes.
ENCAPSULATION = b"\x00\x01\x00\x00"
#: Where the payload starts in the buffer; alignment counts from here.
PAYLOAD_START = len(ENCAPSULATION)

#: rosidl basic type -> little-endian numpy dtype (its size is its CDR alignment).
BASIC_DTYPES: dict[str, str] = {
    "boolean": "|b1",
    "octet": "|u1",
    "char": "|u1",
    "uint8": "|u1",
    "int8": "|i1",
    "int16": "<i2",
    "uint16": "<u2",
    "int32": "<i4",
    "uint32": "<u4",
    "int64": "<i8",
    "uint64": "<u8",
    "float": "<f4",
    "double": "<f8",
}
#: The message type of a stamp (int32 sec, uint32 nanosec).
TIME_TYPE = "builtin_interfaces/msg/Time"


class LayoutError(ValueError):
    """A message definition this module cannot lay out (wide strings, long double), or a bad path."""


@dataclass(frozen=True)
class Span:
    """``count`` values of numpy ``dtype`` starting at byte ``offset`` of the buffer (header included)."""

    offset: int
    dtype: str
    count: int

    @property
    def end(self) -> int:
        return self.offset + np.dtype(self.dtype).itemsize * self.count


@dataclass
class CdrLayout:
    """A message's clean CDR bytes and where its fields are (see the module's docstring)."""

    msgtype: str  #: 'pkg/msg/Type'
    data: bytes  #: header + payload, padding zeroed, exact length
    values: dict[str, Span] = field(default_factory=dict)  #: numeric fields and contiguous groups, by path
    signature: tuple[tuple[int, bytes], ...] = ()  #: (offset, bytes) runs that fix the layout and meaning
    stamp: int | None = None  #: offset of the first builtin_interfaces/Time (header.stamp, Clock.clock)
    padding: tuple[tuple[int, int], ...] = ()  #: [start, end) ranges of padding
    leaves: tuple[str, ...] = ()  #: the paths of single fields (not groups), in byte order
    #: :attr:`signature` runs merged across the padding between them (zero here): fewer compares for bytes
    #: whose padding is zeroed too (ours, a message-object publish's); a mismatch falls back to the runs
    coarse: tuple[tuple[int, bytes], ...] = ()

    @property
    def meaningful(self) -> NDArray[np.bool_]:
        """One flag per byte of :attr:`data`: False on padding."""
        mask = np.ones(len(self.data), dtype=bool)
        for start, end in self.padding:
            mask[start:end] = False
        return mask

    def same_layout(self, data: bytes) -> bool:
        """Whether ``data`` (CDR bytes of the same type) has this layout: its signature bytes, and at least
        this many bytes. True means every value of :attr:`values` is at its offset in ``data``."""
        if len(data) < len(self.data):
            return False
        for offset, run in self.coarse:
            if data[offset : offset + len(run)] != run:
                break
        else:
            return True
        for offset, run in self.signature:
            if data[offset : offset + len(run)] != run:
                return False
        return True


def msgtype_of(msg: Any) -> str:
    """'pkg/msg/Type' of a rosidl message instance or class.

    >>> from geometry_msgs.msg import Twist
    >>> msgtype_of(Twist())
    'geometry_msgs/msg/Twist'
    """
    cls = msg if isinstance(msg, type) else type(msg)
    pkg = cls.__module__.split(".")[0]
    return f"{pkg}/msg/{cls.__name__}"


class _Writer:
    """Builds the bytes and records spans, padding and signature runs while walking."""

    def __init__(self) -> None:
        self.buf = bytearray(ENCAPSULATION)
        self.values: dict[str, Span] = {}
        self.fixed: list[tuple[int, int]] = [(0, PAYLOAD_START)]
        self.padding: list[tuple[int, int]] = []
        self.stamp: int | None = None
        self.leaves: list[str] = []

    def align(self, n: int) -> None:
        pad = (-(len(self.buf) - PAYLOAD_START)) % n
        if pad:
            self.padding.append((len(self.buf), len(self.buf) + pad))
            self.buf += bytes(pad)

    def put_fixed(self, raw: bytes) -> None:
        self.fixed.append((len(self.buf), len(self.buf) + len(raw)))
        self.buf += raw

    def count(self, n: int) -> None:
        self.align(4)
        self.put_fixed(struct.pack("<I", n))

    def string(self, text: str) -> None:
        raw = text.encode("utf-8")
        self.count(len(raw) + 1)
        self.put_fixed(raw + b"\x00")

    def numbers(self, path: str, dtype: str, values: Any, n: int) -> None:
        item = np.dtype(dtype).itemsize
        if n:
            self.align(item)
        arr = np.asarray(values, dtype=dtype).reshape(n) if n else np.zeros(0, dtype=dtype)
        self.values[path] = Span(len(self.buf), dtype, n)
        self.leaves.append(path)
        self.buf += arr.tobytes()


def _kinds(slot: Any) -> set[str]:
    """The rosidl_parser.definition classes a slot type is (by name, through its bases: 'BasicType',
    'AbstractString', 'AbstractWString', 'NamespacedType', 'AbstractSequence', 'Array'). By name, so this
    module needs only what the message classes carry, not an import of rosidl_parser of its own."""
    return {c.__name__ for c in type(slot).__mro__}


def _walk(w: _Writer, msg: Any, prefix: str) -> None:
    for name, slot in zip(msg.get_fields_and_field_types(), msg.SLOT_TYPES, strict=True):
        path = f"{prefix}{name}"
        value = getattr(msg, name)
        kinds = _kinds(slot)
        if "BasicType" in kinds:
            w.numbers(path, _dtype(slot), [_byte(value) if slot.typename in ("char", "octet") else value], 1)
        elif "AbstractString" in kinds:
            if "AbstractWString" in kinds:
                raise LayoutError(f"{path}: wide strings are not supported")
            w.string(value)
        elif "NamespacedType" in kinds:
            start = len(w.buf)
            _walk(w, value, path + ".")
            if "/".join(slot.namespaced_name()) == TIME_TYPE and w.stamp is None:
                w.stamp = w.values[path + ".sec"].offset
            _group(w, path, start)
        elif kinds & {"AbstractSequence", "Array"}:
            inner, inner_kinds = slot.value_type, _kinds(slot.value_type)
            items = value if "BasicType" in inner_kinds else list(value)
            n = len(items)
            if "AbstractSequence" in kinds:
                w.count(n)
            if "BasicType" in inner_kinds:
                vals = [_byte(v) for v in items] if inner.typename in ("char", "octet") else items
                w.numbers(path, _dtype(inner), vals, n)
            elif "AbstractString" in inner_kinds:
                if "AbstractWString" in inner_kinds:
                    raise LayoutError(f"{path}: wide strings are not supported")
                for text in items:
                    w.string(text)
            elif "NamespacedType" in inner_kinds:
                for i, item in enumerate(items):
                    start = len(w.buf)
                    _walk(w, item, f"{path}[{i}].")
                    _group(w, f"{path}[{i}]", start)
            else:
                raise LayoutError(f"{path}: nested sequences are not supported")
        else:
            raise LayoutError(f"{path}: unsupported field type {slot!r}")


def _dtype(slot: Any) -> str:
    try:
        return BASIC_DTYPES[slot.typename]
    except KeyError:
        raise LayoutError(f"unsupported basic type {slot.typename!r}") from None


def _byte(v: Any) -> int:
    """An octet (bytes of length 1 in rclpy) or a char (a str of length 1, or an int) as its byte value."""
    if isinstance(v, (bytes, bytearray)):
        return v[0]
    return ord(v) if isinstance(v, str) else int(v)


def _group(w: _Writer, path: str, start: int) -> None:
    """A nested message's numeric fields as one span, when they are one dtype and contiguous (a Pose: 7
    float64; a Twist: 6; a Vector3: 3). Nothing for a message with strings, counts or mixed types."""
    inside = sorted((w.values[p] for p in w.leaves if p.startswith(path + ".")), key=lambda s: s.offset)
    if not inside or len({s.dtype for s in inside}) != 1:
        return
    pos = inside[0].offset
    for s in inside:
        if s.offset != pos:
            return
        pos = s.end
    w.values[path] = Span(
        inside[0].offset, inside[0].dtype, (pos - inside[0].offset) // np.dtype(inside[0].dtype).itemsize
    )


def layout_of(msg: Any) -> CdrLayout:
    """The clean CDR bytes of ``msg`` and where its fields are (see the module's docstring)."""
    w = _Writer()
    _walk(w, msg, "")
    runs: list[list[int]] = []
    for start, end in sorted(w.fixed):
        if runs and start <= runs[-1][1]:
            runs[-1][1] = max(runs[-1][1], end)
        else:
            runs.append([start, end])
    coarse: list[list[int]] = []
    for start, end in sorted([*runs, *map(list, w.padding)]):
        if coarse and start <= coarse[-1][1]:
            coarse[-1][1] = max(coarse[-1][1], end)
        else:
            coarse.append([start, end])
    data = bytes(w.buf)
    return CdrLayout(
        msgtype=msgtype_of(msg),
        data=data,
        values=dict(w.values),
        signature=tuple((s, data[s:e]) for s, e in runs),
        stamp=w.stamp,
        padding=tuple(w.padding),
        leaves=tuple(w.leaves),
        coarse=tuple((s, data[s:e]) for s, e in coarse),
    )


_INDEX = re.compile(r"\[\d+\]")


def pattern_of(path: str) -> str:
    """A path with its indices dropped: the key under which paths of every element are described.

    >>> pattern_of("points[3].positions")
    'points[].positions'
    """
    return _INDEX.sub("[]", path)
