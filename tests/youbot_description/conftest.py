"""One in-process run of the default task with the lift, recorded: the bag every scene test reads."""

from __future__ import annotations

from pathlib import Path

import pytest

import rclpy  # noqa: F401 - tests.required checks it imports


@pytest.fixture(scope="session")
def default_bag(shared_default_graph_run) -> dict:
    """The default config's whole graph (lift included) on one executor; its bag, result and config
    (the session's run, tests/conftest.py, which tests/reliability reads too)."""
    assert shared_default_graph_run["code"] == 0
    return shared_default_graph_run


def bag_messages(bag: Path, reader: str):
    """(messages per topic, counts from the index) by 'anyreader' or 'mcap'."""
    from tests.youbot_bringup.bags import READERS

    return READERS[reader](bag)
