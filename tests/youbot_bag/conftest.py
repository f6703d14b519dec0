"""Fixtures of the bag tests: the tiny bags of tests/replay/helpers.py, written once per session."""

from __future__ import annotations

import pytest

from tests.replay.helpers import tiny_bags


@pytest.fixture(scope="session")
def tiny(tmp_path_factory) -> dict:
    return tiny_bags(tmp_path_factory.mktemp("tiny"))
