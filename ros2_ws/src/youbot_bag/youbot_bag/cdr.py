"""The stamp at the start of a CDR payload, read without decoding the message.

The recorder logs a stamped message at its stamp and the analysis reads latencies from the
stamps in bulk, so both read these bytes: XCDR1 (what ROS 2 writes) is a 4-byte encapsulation
header, whose byte 1 says the byte order, then the fields in order; a message that begins with a
builtin_interfaces/Time (a Header, the Clock) has int32 sec and uint32 nanosec at bytes 4..11.
"""

from __future__ import annotations

import struct
from typing import Any

from youbot_core.stamps import stamp_to_ns

_STAMP = (struct.Struct(">iI"), struct.Struct("<iI"))  # by the encapsulation's endianness bit (byte 1, bit 0)
_TIME_TYPE = "builtin_interfaces/msg/Time"


def header_stamp_ns(raw: bytes) -> int:
    """The stamp at the start of a CDR payload: 4-byte encapsulation (its byte 1's low bit: little-endian),
    then int32 sec, uint32 nanosec.

    >>> header_stamp_ns(bytes([0, 1, 0, 0]) + struct.pack("<iI", 3, 250))
    3000000250
    """
    return stamp_to_ns(*_STAMP[raw[1] & 1].unpack_from(raw, 4))


def starts_with_stamp(store: Any, msgtype: str) -> bool:
    """Whether a message's first field is, or begins with, a builtin_interfaces/Time (a Header, a Clock)."""
    while msgtype in store.fielddefs:
        fields = store.fielddefs[msgtype][1]
        if not fields:
            return False
        kind, desc = fields[0][1]
        if getattr(kind, "name", "") != "NAME":
            return False
        msgtype = desc
        if msgtype == _TIME_TYPE:
            return True
    return False
