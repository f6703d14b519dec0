"""Stamps and integer nanoseconds, converted in one place.

A ROS 2 stamp (builtin_interfaces/Time, also a Duration's fields and a bag QoS time) is int32
``sec`` and uint32 ``nanosec``; the product counts time in integer nanoseconds (a tick's t_k, log
times, timers). Every conversion between the two goes through this pair, whatever carries the
fields: rclpy messages (``youbot_ros.convert.time_to_ns`` / ``ns_to_time``), rosbags messages in
the bag and analysis packages, raw CDR bytes. Pure integers, no rclpy: the bag and analysis
packages, which decode without ROS, use it too.

>>> ns_to_stamp(1_500_000_007)
(1, 500000007)
>>> stamp_to_ns(*ns_to_stamp(1_500_000_007))
1500000007
"""

from __future__ import annotations

#: Nanoseconds in a second.
NS_PER_S = 1_000_000_000


def stamp_to_ns(sec: int, nanosec: int) -> int:
    """Integer nanoseconds of a stamp's ``sec`` (s) and ``nanosec`` (ns).

    >>> stamp_to_ns(3, 250), stamp_to_ns(-1, 999_999_999)
    (3000000250, -1)
    """
    return int(sec) * NS_PER_S + int(nanosec)


def ns_to_stamp(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of integer nanoseconds; ``nanosec`` is in [0, 1e9), also before the epoch (``sec`` < 0),
    as rclpy's Time keeps it.

    >>> ns_to_stamp(0), ns_to_stamp(999_999_999), ns_to_stamp(-1)
    ((0, 0), (0, 999999999), (-1, 999999999))
    """
    return divmod(int(ns), NS_PER_S)


def seconds_to_ns(seconds: float) -> int:
    """Integer nanoseconds of a time or duration in s, rounded once to the nearest ns.

    >>> seconds_to_ns(0.01), seconds_to_ns(2.5), seconds_to_ns(1e-10)
    (10000000, 2500000000, 0)
    """
    return round(seconds * NS_PER_S)
