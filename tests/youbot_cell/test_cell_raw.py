"""The cell supervisor on the raw path (youbot_ros.raw_cdr): the ``cell/status`` bytes it patches equal
``serialize_message`` of the message its builder made, and the lift's ``lift/cell_io`` (a message-object
publisher) is read in place with the values the message carries; another layout is read the slow way,
and a malformed one refused as before."""

from __future__ import annotations

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message

from tests.youbot_ros.test_raw_cdr import _equal_but_padding
from youbot_cell.cell_node import lift_io_example, status_example
from youbot_core.errors import InputError
from youbot_ros import topics
from youbot_ros.convert import command_joint_state, parse_command
from youbot_ros.raw_cdr import CdrTemplate

RNG = np.random.default_rng(29)


def _stamp(ns: int) -> Time:
    return Time(sec=ns // 10**9, nanosec=ns % 10**9)


def test_the_status_bytes_the_cell_node_patches_equal_serialize_message_of_its_builders_message() -> None:
    template = CdrTemplate(status_example())
    n = len(topics.CELL_STATUS_FIELDS)
    for values in [RNG.normal(size=n) for _ in range(20)] + [np.zeros(n), np.full(n, np.inf), np.full(n, -0.0)]:
        ns = int(RNG.integers(0, 2**40))
        template.patch(ns, position=values)
        msg = command_joint_state(_stamp(ns), topics.CELL_STATUS_FIELDS, positions=values)
        assert _equal_but_padding(template, template.payload(), serialize_message(msg))
        sample = template.decode(serialize_message(msg))  # the cell variants' own raw readers read it in place
        assert sample.fast and sample.stamp_ns == ns
        np.testing.assert_array_equal(sample.values("position"), values)


def test_the_lifts_cell_io_is_read_in_place_and_another_layout_the_slow_way_or_refused() -> None:
    template = CdrTemplate(lift_io_example())
    names = topics.LIFT_CELL_IO_FIELDS
    values = RNG.random(len(names))
    sample = template.decode(serialize_message(command_joint_state(_stamp(7), names, positions=values)))
    assert sample.fast
    np.testing.assert_array_equal(parse_command(sample, names, "position"), values)
    # names reversed: not the template's layout, decoded as a message and refused as it was (the lift's
    # own order is the contract)
    foreign = command_joint_state(_stamp(7), tuple(reversed(names)), positions=values[::-1])
    sample = template.decode(serialize_message(foreign))
    assert not sample.fast
    with pytest.raises(InputError, match="command must name"):
        parse_command(sample, names, "position")
    bad = values.copy()
    bad[0] = np.nan
    sample = template.decode(serialize_message(command_joint_state(_stamp(7), names, positions=bad)))
    with pytest.raises(InputError, match="NaN or inf"):
        parse_command(sample, names, "position")
