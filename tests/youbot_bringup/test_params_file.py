"""A params file that youbot-sim reads but rcl does not: a list mixing integers and floats.

PyYAML reads ``initial_config: [1.0, -0.8, 0.6, 0, -0.2, -0.6, -1.4, 0]`` as eight numbers; rcl's
YAML parser, which every node reads its ``--params-file`` with, refuses it ("Sequence should be of
same type"). Before, youbot-launch handed such a file on, and every node died with a traceback.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import rclpy  # noqa: F401 - tests.required checks it imports

from youbot_bringup.graph import LOCKSTEP, NODES
from youbot_core.cli_args import ExitCode
from youbot_bringup.inprocess import run_graph
from youbot_bringup.launcher import write_params
from youbot_core.sim_config import SimConfig

from .test_inprocess import short_task_config

BIN = Path(sys.executable).parent
ROBOT_NODES = [n for n in NODES if n.name != "lift_node"]
MIXED = [0.3, -0.3, 0.2, 0, -0.2, -0.6, -1.4, 0]  # two integer zeros among floats, as a user writes them


@pytest.fixture
def mixed_config(tmp_path: Path) -> Path:
    config = short_task_config(tmp_path / "short.yaml")
    text = config.read_text(encoding="utf-8")
    doc = yaml.safe_load(text)
    doc["/**"]["ros__parameters"]["task"]["initial_config"] = MIXED
    config.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    assert "- 0\n" in config.read_text(encoding="utf-8")  # the integers are in the file as written
    return config


def rcl_parses(path: Path) -> bool:
    """Whether rcl takes ``--params-file path`` (a context of its own, shut down at once)."""
    context = rclpy.context.Context()
    try:
        context.init(args=["check", "--ros-args", "--params-file", str(path)], domain_id=0)
    except RuntimeError:
        return False
    context.try_shutdown()
    return True


def test_rcl_refuses_the_users_file_and_takes_the_one_the_launcher_writes(mixed_config, tmp_path) -> None:
    assert SimConfig.from_file(mixed_config).task.initial_config == tuple(float(v) for v in MIXED)  # youbot-sim's read
    assert not rcl_parses(mixed_config)
    params = write_params(mixed_config, tmp_path, k=None, mode=LOCKSTEP, result_file=tmp_path / "r.json",
                          nodes=ROBOT_NODES)
    assert rcl_parses(params)
    written = yaml.safe_load(params.read_text(encoding="utf-8"))["/**"]["ros__parameters"]["task"]["initial_config"]
    assert written == [float(v) for v in MIXED] and all(isinstance(v, float) for v in written)


def test_the_graph_runs_a_config_with_a_mixed_list_as_youbot_sim_does(mixed_config, tmp_path) -> None:
    result_file = tmp_path / "result.json"
    params = write_params(mixed_config, tmp_path, k=None, mode=LOCKSTEP, result_file=result_file, nodes=ROBOT_NODES)
    code = run_graph(params, tmp_path / "bag", ROBOT_NODES, timeout_s=120.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert code == ExitCode.OK
    result = json.loads(result_file.read_text(encoding="utf-8"))
    from youbot_core.simulate import simulate

    assert result["success"] == simulate(SimConfig.from_file(mixed_config)).summary()["success"] is True


def test_a_node_given_such_a_file_by_hand_refuses_in_one_line_with_exit_2(mixed_config) -> None:
    """``ros2 run youbot_sim plant_node --ros-args --params-file mine.yaml``: rcl's refusal, on one line
    with the file's line number and what to write instead, not a traceback."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.run([str(BIN / "plant_node"), "--ros-args", "--params-file", str(mixed_config)], env=env,
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    (line,) = [ln for ln in proc.stderr.splitlines() if "refusing to start" in ln]
    assert "rcl cannot read the arguments: Couldn't parse params file" in line
    assert "Sequence should be of same type" in line and "line_num" in line and "write 0.0" in line
    assert "/project/src" not in line  # rcl's C source locations are left out
