"""The recorder's topic selection (``record_topics``, ``youbot-launch --record-topics``): a real graph run
records only what was selected, /joint_states always among it; a selection of a topic the graph does not
record is refused at once, before any node starts."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import rclpy  # noqa: F401 - tests.required checks it imports

from tests.youbot_bringup.bags import read_anyreader
from tests.youbot_bringup.test_inprocess import short_task_config
from youbot_bag.recorded import DERIVED_PER_TICK, RECORDED_TOPICS, selected
from youbot_bringup.graph import LOCKSTEP, NODES
from youbot_bringup.inprocess import run_graph
from youbot_bringup.launcher import write_params
from youbot_core.cli_args import ExitCode

LAUNCH = Path(sys.executable).with_name("youbot-launch")
ROBOT_NODES = [n for n in NODES if n.name != "lift_node"]


def launch(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run([str(LAUNCH), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=120,
                          check=False)


def test_a_state_selection_records_the_plants_state_and_leaves_out_the_derived_per_tick_topics(tmp_path) -> None:
    config = short_task_config(tmp_path / "short.yaml")
    params = write_params(config, tmp_path, k=None, mode=LOCKSTEP, result_file=tmp_path / "result.json",
                          nodes=ROBOT_NODES, record_topics="state")
    code = run_graph(params, tmp_path / "bag", ROBOT_NODES, timeout_s=120.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert code == ExitCode.OK
    msgs, counts = read_anyreader(tmp_path / "bag")
    recorded = {topic for topic, n in counts.items() if n}
    assert not recorded & set(DERIVED_PER_TICK), recorded
    lift = {p for p, _ in RECORDED_TOPICS if p.startswith("/lift/")}  # no lift in this run
    wanted = {p for p, _ in selected(RECORDED_TOPICS, "state")} - lift
    assert wanted <= recorded, wanted - recorded  # everything the robot's nodes publish of the selection
    # every tick's state and clock, from the first: the plant waited for the recorder on /joint_states
    assert counts["/joint_states"] == counts["/clock"] > 100


def test_an_unknown_topic_or_a_selection_without_recording_is_refused_before_any_node_starts(tmp_path) -> None:
    proc = launch("--out", str(tmp_path / "run"), "--record-topics", "/clock,/nope", cwd=tmp_path)
    assert proc.returncode == ExitCode.BAD_INPUT, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "'/nope' is not a recorded topic" in lines[0], proc.stderr
    assert not (tmp_path / "run" / "bag").exists()
    proc = launch("--out", str(tmp_path / "run2"), "--record-topics", "state", "--no-record", cwd=tmp_path)
    assert proc.returncode == ExitCode.BAD_INPUT and "cannot be combined with --no-record" in proc.stderr, proc.stderr
