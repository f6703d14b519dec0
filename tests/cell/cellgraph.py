"""Run the cell graph as a user does (youbot-launch in its own processes) while a test node watches
/cell/status and acts as the operator: it calls the cell's and the lift's services when the run
reaches a moment (the robot inside, near the zone, ...). Then read the bag with youbot-analyze's
own functions."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from youbot_core.sim_config import shipped_config

LAUNCH = Path(sys.executable).with_name("youbot-launch")
#: A guard against a hung run, not a performance assertion.
RUN_GUARD_S = 300.0


def cell_params(tmp_path: Path, *, cell: dict | None = None, lift: dict | None = None, name: str = "cell.yaml") -> Path:
    """The shipped cell.yaml with some ``cell.*`` and ``lift_node`` parameters replaced."""
    doc = yaml.safe_load(shipped_config("cell").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["cell"].update(cell or {})
    doc["lift_node"]["ros__parameters"].update(lift or {})
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


@dataclass
class Operator:
    """When ``when(status, t_s)`` first holds, call each (service name, type, request) in ``calls``."""

    when: Callable[[object, float], bool]
    calls: list[tuple[str, type, object]]
    fired_at_s: float | None = None
    responses: list[object] = field(default_factory=list)


def run_cell_graph(params: Path, out: Path, operators: list[Operator] = (), context=None) -> subprocess.CompletedProcess:
    """youbot-launch on ``params`` into ``out``; the operators act on /cell/status as it comes."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"])
    proc = subprocess.Popen([str(LAUNCH), "--config", str(params), "--out", str(out)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if not operators:
        stdout, stderr = proc.communicate(timeout=RUN_GUARD_S)
        return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    from youbot_ros import qos, topics
    from youbot_ros.convert import parse_command, time_to_ns
    from youbot_cell.cell_step import CellStatus

    node = rclpy.create_node("test_operator", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    clients = {}
    pending = []

    def on_status(msg: JointState) -> None:
        status = CellStatus.from_values(parse_command(msg, topics.CELL_STATUS_FIELDS, "position").tolist())
        t = time_to_ns(msg.header.stamp) * 1e-9
        for op in operators:
            if op.fired_at_s is None and op.when(status, t):
                op.fired_at_s = t
                for name, srv, request in op.calls:
                    client = clients.get(name) or clients.setdefault(name, node.create_client(srv, name))
                    pending.append((op, client.call_async(request)))

    # Best effort: the operator only needs to see the moments it waits for. A reliable reader that
    # falls 1000 statuses behind (a loaded test process) makes the cell node's reliable writer block
    # on each publish, and the whole lockstep graph with it (a CI run crawled at 6 ticks/s so).
    node.create_subscription(JointState, topics.CELL_STATUS, on_status, qos.BEST_EFFORT)
    deadline = time.monotonic() + RUN_GUARD_S
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            for op, future in [p for p in pending if p[1].done()]:
                op.responses.append(future.result())
                pending.remove((op, future))
    finally:
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()
        if proc.poll() is None:  # the guard expired: stop the graph, so it cannot talk into the next test's
            proc.send_signal(signal.SIGINT)
    try:
        stdout, stderr = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        stdout, stderr = proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def analyse(bag: Path):
    """(summary, signals) of a recorded run, by youbot-analyze's functions."""
    from youbot_bringup.analysis.bag import read_bag
    from youbot_bringup.analysis.report import run_summary
    from youbot_bringup.analysis.signals import extract

    sig = extract(read_bag(bag))
    return run_summary(sig), sig
