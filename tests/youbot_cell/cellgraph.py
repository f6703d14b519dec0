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


def cell_params(tmp_path: Path, *, cell: dict | None = None, lift: dict | None = None, task: dict | None = None,
                name: str = "cell.yaml") -> Path:
    """The shipped cell.yaml with some ``cell.*``, ``task.*`` and ``lift_node`` parameters replaced."""
    doc = yaml.safe_load(shipped_config("cell").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["cell"].update(cell or {})
    doc["/**"]["ros__parameters"]["task"].update(task or {})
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


def operator_context(domain_id: int):
    """An rclpy Context whose DDS participant talks UDP only (no shared memory).

    The operator lives in the pytest worker, which a loaded machine may starve. Over shared memory
    a reader that lags holds the writer's buffers in the cell node's segment; over UDP a late
    best-effort datagram is the kernel's to drop, so nothing the test does can hold the graph back.
    """
    import rclpy

    saved = os.environ.get("FASTDDS_BUILTIN_TRANSPORTS")
    os.environ["FASTDDS_BUILTIN_TRANSPORTS"] = "UDPv4"  # read when the participant is created
    try:
        context = rclpy.context.Context()
        rclpy.init(context=context, domain_id=domain_id)
    finally:
        if saved is None:
            del os.environ["FASTDDS_BUILTIN_TRANSPORTS"]
        else:
            os.environ["FASTDDS_BUILTIN_TRANSPORTS"] = saved
    return context


def guard_report(out: Path, seen: dict) -> str:
    """What a run that outlived :data:`RUN_GUARD_S` had done: the statuses the operator saw and the
    end of each node's log (the launcher keeps them in ``out/logs``)."""
    lines = [f"the run outlived its {RUN_GUARD_S:g} s guard: the operator saw {seen['n']} statuses, "
             f"the last stamped t = {seen['t']} s, {seen['wall']} s after the start"]
    for bag in sorted((out / "bag").glob("*.mcap")):
        lines.append(f"{bag.name}: {bag.stat().st_size} bytes")
    for log in sorted((out / "logs").glob("*.log")):
        tail = log.read_text(encoding="utf-8", errors="replace").splitlines()[-5:]
        lines.append(f"--- {log.name} ({log.stat().st_size} bytes), last lines:")
        lines.extend(tail)
    return "\n".join(lines)


def run_cell_graph(params: Path, out: Path, operators: list[Operator] = ()) -> subprocess.CompletedProcess:
    """youbot-launch on ``params`` into ``out``; the operators act on /cell/status as it comes (from a
    UDP-only :func:`operator_context` of their own on the same domain).

    The launcher writes into files beside ``out``, not into pipes this loop would have to drain, and
    a run that outlives :data:`RUN_GUARD_S` is stopped (so it cannot talk into the next test's graph)
    and reported by :func:`guard_report`.
    """
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"])
    out.parent.mkdir(parents=True, exist_ok=True)
    stdout_path, stderr_path = out.parent / f"{out.name}.stdout", out.parent / f"{out.name}.stderr"
    with stdout_path.open("w") as stdout_file, stderr_path.open("w") as stderr_file:
        proc = subprocess.Popen([str(LAUNCH), "--config", str(params), "--out", str(out)], env=env,
                                stdout=stdout_file, stderr=stderr_file, text=True)
    seen = {"n": 0, "t": None, "wall": None}
    started = time.monotonic()
    try:
        if operators:
            operate(operators, int(env["ROS_DOMAIN_ID"]), proc, started, seen)
        else:
            proc.wait(timeout=RUN_GUARD_S)
    except subprocess.TimeoutExpired:
        pass
    finally:
        outlived = proc.poll() is None
        if outlived:
            proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        if outlived:
            kill_leftovers(out.parent)
    stdout, stderr = stdout_path.read_text(encoding="utf-8"), stderr_path.read_text(encoding="utf-8")
    if outlived:
        stderr = f"{stderr}\n{guard_report(out, seen)}"
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def kill_leftovers(run_dir: Path) -> list[int]:
    """SIGKILL every process whose command line names ``run_dir`` (the nodes of a launcher that had to be killed:
    each node runs in a session of its own, so they outlive it) and return their pids. Left running, they would
    publish into the next test's graph on this worker's domain."""
    mark = str(run_dir).encode()
    killed = []
    for proc_dir in Path("/proc").iterdir():
        if not proc_dir.name.isdigit() or int(proc_dir.name) == os.getpid():
            continue
        try:
            if mark in (proc_dir / "cmdline").read_bytes():
                os.kill(int(proc_dir.name), signal.SIGKILL)
                killed.append(int(proc_dir.name))
        except (OSError, ProcessLookupError):
            continue  # gone already, or not ours to read
    return killed


def operate(operators: list[Operator], domain_id: int, proc: subprocess.Popen, started: float, seen: dict) -> None:
    """Watch /cell/status until ``proc`` ends or the guard expires; fire each operator's calls once."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    from youbot_ros import qos, topics
    from youbot_ros.convert import parse_command, time_to_ns
    from youbot_cell.cell_step import CellStatus

    context = operator_context(domain_id)
    node = rclpy.create_node("test_operator", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    clients = {}
    pending = []

    def on_status(msg: JointState) -> None:
        status = CellStatus.from_values(parse_command(msg, topics.CELL_STATUS_FIELDS, "position").tolist())
        t = time_to_ns(msg.header.stamp) * 1e-9
        seen.update(n=seen["n"] + 1, t=round(t, 3), wall=round(time.monotonic() - started, 1))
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
    deadline = started + RUN_GUARD_S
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
        rclpy.shutdown(context=context)


def analyse(bag: Path):
    """(summary, signals) of a recorded run, by youbot-analyze's functions."""
    from youbot_analysis.bag import read_bag
    from youbot_analysis.report import run_summary
    from youbot_analysis.signals import extract

    sig = extract(read_bag(bag))
    return run_summary(sig), sig
