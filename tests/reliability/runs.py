"""Shared helpers of the reliability tests: short in-process runs with parameter edits, process tables."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import yaml

from youbot_bringup.graph import LOCKSTEP, NODES
from youbot_bringup.inprocess import run_graph
from youbot_bringup.launcher import write_params
from youbot_core.sim_config import SimConfig, shipped_config

from ..youbot_bringup.test_inprocess import short_task_config

ROBOT_NODES = [n for n in NODES if n.name != "lift_node"]


def with_node_params(config: Path, node: str, params: dict) -> Path:
    """``config`` with ``params`` (nested groups) added to ``node``'s own section, rewritten in place."""
    doc = yaml.safe_load(config.read_text(encoding="utf-8"))
    section = doc.setdefault(node, {"ros__parameters": {}})["ros__parameters"]
    for group, values in params.items():
        section.setdefault(group, {}).update(values)
    config.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return config


def short_run(out: Path, *, plant_faults: dict | None = None, nodes=ROBOT_NODES, mode: str = LOCKSTEP,
              record: bool = True, timeout_s: float = 120.0, config: Path | None = None) -> dict:
    """One in-process run of the short task (or of ``config``, copied); returns exit code, bag path and result."""
    out.mkdir(parents=True, exist_ok=True)
    if config is None:
        config = short_task_config(out / "short.yaml")
    else:
        config = Path(shutil.copy(config, out / "config.yaml"))
    if plant_faults:
        with_node_params(config, "plant_node", {"plant_faults": plant_faults})
    result_file = out / "result.json"
    params = write_params(config, out, k=None, mode=mode, result_file=result_file, nodes=nodes)
    code = run_graph(params, out / "bag" if record else None, nodes, timeout_s=timeout_s,
                     domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    result = json.loads(result_file.read_text(encoding="utf-8")) if result_file.is_file() else None
    return {"code": code, "bag": out / "bag", "result": result, "config": config, "params": params}


def default_graph_run(out: Path) -> dict:
    """One in-process lockstep run of the shipped default task, the whole graph (lift included), recorded in
    ``out/bag``: its exit code, bag, result and config."""
    out.mkdir(parents=True, exist_ok=True)
    config = shipped_config("default")
    params = write_params(config, out, k=None, mode=LOCKSTEP, result_file=out / "result.json", nodes=list(NODES))
    code = run_graph(params, out / "bag", list(NODES), timeout_s=300.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    result = out / "result.json"
    return {"code": code, "out": out, "bag": out / "bag", "cfg": SimConfig.from_file(config),
            "result": json.loads(result.read_text(encoding="utf-8")) if result.is_file() else None}

