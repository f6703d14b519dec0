"""One in-process run of the default task with the lift, recorded: the bag every scene test reads."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

import rclpy  # noqa: F401 - tests.required checks it imports


@pytest.fixture(scope="session")
def default_bag(tmp_path_factory) -> dict:
    """The default config's whole graph (lift included) on one executor; its bag, result and config."""
    from youbot_bringup.graph import LOCKSTEP, NODES
    from youbot_bringup.inprocess import run_graph
    from youbot_bringup.launcher import write_params
    from youbot_core.sim_config import SimConfig, shipped_config

    out = tmp_path_factory.mktemp("default_run")
    config = shipped_config("default")
    params = write_params(config, out, k=None, mode=LOCKSTEP, result_file=out / "result.json", nodes=list(NODES))
    code = run_graph(params, out / "bag", list(NODES), timeout_s=300.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert code == 0
    return {"out": out, "bag": out / "bag", "cfg": SimConfig.from_file(config),
            "result": json.loads((out / "result.json").read_text(encoding="utf-8"))}


def bag_messages(bag: Path, reader: str):
    """(messages per topic, counts from the index) by 'anyreader' or 'mcap'."""
    from tests.graph.bags import READERS

    return READERS[reader](bag)
