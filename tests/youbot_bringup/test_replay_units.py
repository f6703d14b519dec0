"""The pure parts of replay: ticks, the registry's outputs, loopback DDS (for youbot-bag-play too); and the
worked examples in the modules' docstrings (youbot_bag's play and QoS modules, and the replay's).

The bag's own units (the MCAP scan, QoS, windows and schedules of playback) are tests/youbot_bag/."""

from __future__ import annotations

import doctest

import pytest

from youbot_bag import bag_play, bag_qos, mcap_scan
from youbot_bag.bag_play import read_raw
from youbot_bringup import replay

from .replay_helpers import tiny_bags


@pytest.mark.parametrize("module", [bag_play, bag_qos, mcap_scan, replay], ids=lambda m: m.__name__)
def test_the_worked_examples_in_the_docstrings_hold(module) -> None:
    result = doctest.testmod(module)
    assert result.failed == 0


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    return tiny_bags(tmp_path_factory.mktemp("tiny"))


def test_ticks_group_inputs_by_stamp_in_recorded_order(tiny) -> None:
    bag = read_raw(tiny["chunked"])
    ticks = replay.group_ticks(bag, ["/clock", "/cube/pose"])
    assert len(ticks) == 20 and [t.stamp_ns for t in ticks[:2]] == [0, 10_000_000]
    assert [m.topic for m in ticks[0].messages] == ["/clock", "/cube/pose"]


def test_the_registry_names_each_nodes_outputs() -> None:
    assert replay.graph_outputs("controller_node") == {"/arm/command", "/cmd_vel", "/ee_error", "/diagnostics"}
    assert replay.graph_outputs("odometry_node") == {"/odom", "/diagnostics"}
    assert replay.graph_outputs("my_node") == set()
