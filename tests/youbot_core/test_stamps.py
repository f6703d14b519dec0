"""youbot_core.stamps: stamp <-> integer ns, the one pair every package converts with.

Oracles: the closed form sec·10⁹ + nanosec, and rclpy's own Time (its ``seconds_nanoseconds``), test-only.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from youbot_core.stamps import NS_PER_S, ns_to_stamp, seconds_to_ns, stamp_to_ns

#: int32 seconds of a stamp, both ends; nanosec is uint32 but always below 10⁹.
SEC_RANGE = (-(2**31), 2**31 - 1)


def random_ns(n: int, seed: int) -> list[int]:
    rng = np.random.default_rng(seed)
    lo, hi = SEC_RANGE[0] * NS_PER_S, SEC_RANGE[1] * NS_PER_S + NS_PER_S - 1
    ends = [lo, hi, -1, 0, 1, NS_PER_S - 1, NS_PER_S, NS_PER_S + 1, -NS_PER_S, -NS_PER_S - 1]
    return ends + [int(v) for v in rng.integers(lo, hi, size=n, endpoint=True)]


def test_a_stamp_is_whole_seconds_then_the_nanoseconds_left_in_0_to_1e9() -> None:
    for ns in random_ns(2000, 1):
        sec, nanosec = ns_to_stamp(ns)
        assert sec * 1_000_000_000 + nanosec == ns and 0 <= nanosec < 1_000_000_000, ns
        assert SEC_RANGE[0] <= sec <= SEC_RANGE[1]
        assert stamp_to_ns(sec, nanosec) == ns


def test_the_pair_agrees_with_rclpys_time() -> None:
    from rclpy.time import Time

    for ns in random_ns(500, 2):
        if ns < 0:
            continue  # rclpy's Time refuses negative nanoseconds
        assert ns_to_stamp(ns) == Time(nanoseconds=ns).seconds_nanoseconds()


def test_fields_of_any_integer_kind_convert_alike() -> None:
    """Stamps come as Python ints (rclpy), numpy ints (rosbags' messages, CDR columns) and struct's ints."""
    assert stamp_to_ns(np.int32(3), np.uint32(7)) == stamp_to_ns(3, 7) == 3_000_000_007
    assert type(stamp_to_ns(np.int32(3), np.uint32(7))) is int
    assert ns_to_stamp(np.int64(3_000_000_007)) == (3, 7) and all(type(v) is int for v in ns_to_stamp(np.int64(5)))


@pytest.mark.parametrize("seconds, ns", [(0.0, 0), (0.01, 10_000_000), (0.1, 100_000_000), (2.5, 2_500_000_000),
                                         (1e-9, 1), (4e-10, 0), (6e-10, 1), (-0.01, -10_000_000)])
def test_seconds_round_once_to_the_nearest_nanosecond(seconds, ns) -> None:
    assert seconds_to_ns(seconds) == ns


def test_the_servo_ticks_land_on_whole_nanoseconds() -> None:
    """t_k = k·0.01/K s: i·dt·1e9 rounded once is the tick's ns (youbot_ros.convert.tick_to_ns's values)."""
    for k_servo in (1, 3, 7, 10):
        dt = 0.01 / k_servo
        for tick in range(0, 5000, 37):
            assert seconds_to_ns(tick * dt) == round(tick * 10_000_000 / k_servo), (k_servo, tick)


def test_the_module_imports_no_rclpy() -> None:
    """The bag and the analysis decode without ROS: their stamps must not pull rclpy in."""
    probe = "import sys, youbot_core.stamps; print('rclpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60, check=True)
    assert out.stdout.strip() == "False"
