"""Fixtures of the bag tests: the tiny bags of tests/youbot_bringup/replay_helpers.py, written once per session."""

from __future__ import annotations

import pytest

from tests.youbot_bringup.replay_helpers import tiny_bags


@pytest.fixture(scope="session")
def tiny(tmp_path_factory) -> dict:
    return tiny_bags(tmp_path_factory.mktemp("tiny"))
