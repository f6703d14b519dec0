"""youbot-bag-recover on a tiny bag (the recovery of a killed recorder's bag is tests/reliability/test_supervision.py)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy

from youbot_bag.bag_play import read_raw
from youbot_bag.recover import recover


def test_a_recovered_bag_keeps_the_recorded_qos(tiny) -> None:
    recover(tiny["chunked"], tiny["base"] / "recovered")
    bag = read_raw(tiny["base"] / "recovered")
    assert bag.channels["/task/config"].qos_source == "bag"
    assert bag.channels["/task/config"].profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
