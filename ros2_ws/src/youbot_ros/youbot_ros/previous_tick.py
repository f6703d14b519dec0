"""What a consumer acts on at tick k: a stamped per-tick value of tick k−1 (the cell's outputs), joined by stamp.

In a workcell every node reads the supervisor's outputs one tick late: at tick k it acts on the
``cell/status`` stamped t_{k−1}. In lockstep it must wait for exactly that message (the run is
then the same as the batch cell's, tick for tick); in realtime it takes the newest one older than
its tick and never waits (a late status is a late status, not a reason to stall the loop).
Pure Python, no rclpy.

>>> join = PreviousTick(wait=True, first="nothing given")
>>> join.get(None), join.get(10)  # tick 0 acts on the first value; tick 10's predecessor is not there yet
('nothing given', None)
>>> join.put(10, "status@10"); join.get(10)
'status@10'
>>> rt = PreviousTick(wait=False, first="nothing given"); rt.put(10, "status@10"); rt.get(20)
'status@10'
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Generic, TypeVar

from youbot_core.errors import InputError
from youbot_core.stamps import stamp_to_ns

T = TypeVar("T")


class PreviousTick(Generic[T]):
    """Values by stamp (ns); :meth:`get` the one a tick acts on, given the previous tick's stamp."""

    def __init__(self, *, wait: bool, first: T) -> None:
        self.wait = wait
        self.first = first
        self.values: dict[int, T] = {}
        self.latest: T = first

    def put(self, stamp_ns: int, value: T) -> None:
        self.values[stamp_ns] = value

    def take(self, msg: Any, fields: Sequence[str], parse: Callable[[list[float]], T]) -> str | None:
        """Put ``parse(values)`` of a stamped named-values message (a sensor_msgs/JointState whose
        ``name`` is ``fields`` and ``position`` the values) under its stamp; the reason if it is malformed."""
        names = list(msg.name)
        if names != list(fields) or len(msg.position) != len(names):
            return f"expected the named values {', '.join(fields)}, got {names} with {len(msg.position)} values"
        try:
            value = parse([float(v) for v in msg.position])
        except InputError as exc:
            return str(exc)
        self.put(stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec), value)
        return None

    def peek(self, previous_ns: int | None) -> T | None:
        """What :meth:`get` would return, without dropping anything."""
        if previous_ns is None:
            return self.first
        if previous_ns in self.values:
            return self.values[previous_ns]
        if self.wait:
            return None
        older = [s for s in self.values if s <= previous_ns]
        return self.values[max(older)] if older else self.latest

    def get(self, previous_ns: int | None) -> T | None:
        """The value stamped ``previous_ns`` (None: this is the first tick, so :attr:`first`), or None
        when lockstep must still wait for it. Older values are dropped."""
        if previous_ns is None:
            return self.first
        if previous_ns in self.values or not self.wait:
            older = [s for s in self.values if s <= previous_ns]
            if older:
                self.latest = self.values[max(older)]
            for s in older:
                del self.values[s]
            return self.latest
        return None
