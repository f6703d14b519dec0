"""youbot-launch: start the whole graph, record it, wait for the task, stop cleanly.

Every node runs as its own process, found through the ament index as ``ros2 run``
finds it (``install/<pkg>/lib/<pkg>/<exe>``) and started with ``--ros-args
--params-file DIR/params.yaml``. The recorder starts first and stops last. When the
plant reports the task done, the nodes are stopped in reverse order with SIGINT. If a
required node dies, the launch stops the rest, closes the bag and exits 1 naming it.

Exit codes: 0 the cube was placed; 1 the task failed or a node failed; 2 bad input.
DDS stays on loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) unless ``--network``.

On a terminal a progress bar shows the graph's sim time (from ``/clock``) against the task's
length; piped or redirected, nothing but the result lines is printed (and no /clock subscriber
joins the graph).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Sequence

import yaml

from youbot_bringup.graph import NODES, RECORDER, LOCKSTEP, REALTIME, NodeSpec, node_parameters
from youbot_core.cli_args import ArgumentParser
from youbot_core.declared_params import ALL_NODES, read_params_file
from youbot_core.errors import YoubotError
from youbot_core.progress import on_terminal, progress_bar
from youbot_core.sim_config import SimConfig, shipped_config

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
STOP_TIMEOUT_S = 5.0
#: A node that exits within this long after start failed to start (bad parameter, ...).
STARTUP_S = 10.0


class LaunchError(YoubotError):
    """The launch cannot start: bad arguments, config or missing executables."""


def workspace_install_dir() -> Path | None:
    """The colcon install tree next to this (editable) source checkout, if there is one."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "install" / "youbot_bringup").is_dir():
            return parent / "install"
    return None


def find_executable(package: str, executable: str) -> Path:
    """``install/<pkg>/lib/<pkg>/<exe>`` via the ament index, falling back to this workspace's install tree."""
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = Path(get_package_prefix(package))
    except (PackageNotFoundError, ValueError, LookupError, OSError):  # OSError: AMENT_PREFIX_PATH unset
        install = workspace_install_dir()
        if install is None or not (install / package).is_dir():
            raise LaunchError(
                f"package {package!r} is not in the ament index (AMENT_PREFIX_PATH) and no built workspace "
                f"was found: run `make setup` (or `colcon build` and source install/setup.bash)"
            ) from None
        prefix = install / package
    exe = prefix / "lib" / package / executable
    if not exe.is_file():
        raise LaunchError(f"executable {executable!r} of package {package!r} not found at {exe}")
    return exe


def child_environment(network: bool) -> dict[str, str]:
    """The environment for every process: loopback DDS unless asked otherwise, unbuffered output."""
    env = dict(os.environ)
    if not network:
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    install = workspace_install_dir()
    if install is not None and not env.get("AMENT_PREFIX_PATH"):
        # As if install/setup.bash were sourced: nodes find each other's share/ files.
        env["AMENT_PREFIX_PATH"] = os.pathsep.join(str(p) for p in sorted(install.iterdir()) if p.is_dir())
    return env


def write_params(config: Path, out: Path, *, k: int | None, mode: str, result_file: Path, nodes: Sequence[NodeSpec],
                 recording: bool = True) -> Path:
    """DIR/params.yaml: the user's config with --k applied and each node's (and the recorder's) launch parameters."""
    doc = yaml.safe_load(config.read_text(encoding="utf-8"))
    if k is not None:
        doc.setdefault(ALL_NODES, {}).setdefault("ros__parameters", {}).setdefault("control", {})["k"] = k
    # Injected state drops model a lossy link: every node on it switches to best effort together.
    faults = (doc.get("plant_node") or {}).get("ros__parameters", {}).get("plant_faults", {})
    section = (doc.get("plant_node") or {}).get("ros__parameters", {})
    rate = section.get("plant_faults.state_drop_rate", 0.0)
    if isinstance(faults, dict):
        rate = faults.get("state_drop_rate", rate)
    lossy = mode == REALTIME and float(rate or 0.0) > 0.0
    for spec in (*nodes, RECORDER):
        section = doc.setdefault(spec.name, {"ros__parameters": {}})["ros__parameters"]
        for name, value in node_parameters(spec, mode=mode, result_file=str(result_file), recording=recording,
                                           lossy_states=lossy).items():
            node = section
            *groups, leaf = name.split(".")
            for g in groups:
                node = node.setdefault(g, {})
            node[leaf] = value
    path = out / "params.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    SimConfig.from_file(path)  # the effective file must still be valid
    return path


@dataclass
class Running:
    spec: NodeSpec
    proc: subprocess.Popen
    log: IO[str]
    started: float


def start(spec: NodeSpec, argv: list[str], env: dict[str, str], logs: Path) -> Running:
    log = (logs / f"{spec.name}.log").open("w", encoding="utf-8")
    proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    return Running(spec, proc, log, time.monotonic())


def stop_all(runs: Sequence[Running], timeout_s: float = STOP_TIMEOUT_S) -> dict[str, int]:
    """SIGINT to each of ``runs`` in order, then wait for each (SIGKILL after ``timeout_s``); exit codes by name.

    The signals go out in order back to back and the processes exit concurrently: stopping them
    one after the other took longer than the 5 s a Ctrl-C may take on a loaded machine.
    """
    for run in runs:
        if run.proc.poll() is None:
            run.proc.send_signal(signal.SIGINT)
    return {run.spec.name: stop(run, timeout_s, signalled=True) for run in runs}


def stop(run: Running, timeout_s: float = STOP_TIMEOUT_S, *, signalled: bool = False) -> int:
    """SIGINT (unless ``signalled`` already), then SIGKILL after ``timeout_s``; returns the exit code."""
    if run.proc.poll() is None:
        if not signalled:
            run.proc.send_signal(signal.SIGINT)
        try:
            run.proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(run.proc.pid, signal.SIGKILL)
            run.proc.wait()
    run.log.close()
    return run.proc.returncode


def describe_exit(code: int) -> str:
    return f"signal {signal.Signals(-code).name}" if code < 0 else f"exit code {code}"


def log_tail(run: Running, lines: int = 5) -> str:
    text = Path(run.log.name).read_text(encoding="utf-8", errors="replace").strip().splitlines()
    return "\n".join("    " + line for line in text[-lines:])


def default_out_dir() -> Path:
    return Path("runs") / _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%d-%H%M%S")


def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog="youbot-launch", description="Run, record and stop the youBot pick-and-place graph.")
    p.add_argument("--config", type=Path, default=None, help="ROS 2 params YAML (default: the shipped default.yaml)")
    p.add_argument("--out", type=Path, default=None, help="output directory (default runs/<timestamp>/); the bag goes in DIR/bag/")
    p.add_argument("--realtime", action="store_true", help="plant ticks on a wall timer at 100*k Hz (zero-order hold)")
    p.add_argument("--in-process", action="store_true", help="all nodes in one process, on one executor")
    p.add_argument("--k", type=int, default=None, help="servo ticks per 0.01 s (overrides control.k)")
    p.add_argument("--no-lift", action="store_true", help="do not start the lift node")
    p.add_argument("--no-record", action="store_true", help="do not record a bag (for benchmarks)")
    p.add_argument("--network", action="store_true",
                   help="allow DDS discovery beyond this machine (default: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST)")
    p.add_argument("--timeout", type=float, default=600.0, help="give up after this many seconds of wall time")
    return p


def prepare(args: argparse.Namespace) -> tuple[Path, Path, list[NodeSpec]]:
    config = args.config if args.config is not None else shipped_config("default")
    if not config.is_file():
        raise LaunchError(f"--config {str(config)!r} does not exist or is not a file")
    if args.k is not None and args.k < 1:
        raise LaunchError(f"--k must be an integer >= 1, got {args.k}")
    if not args.timeout > 0:
        raise LaunchError(f"--timeout must be > 0 s, got {args.timeout}")
    read_params_file(config)
    SimConfig.from_file(config)
    out = args.out if args.out is not None else default_out_dir()
    if (out / "bag").exists():
        raise LaunchError(f"{str(out / 'bag')!r} already exists; choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    nodes = [n for n in NODES if not (args.no_lift and n.name == "lift_node")]
    return config, out, nodes


class SimTimeProgress:
    """A bar of the graph's sim time against the task length: a raw /clock subscriber of the launcher's own.

    Only built on a terminal. It reads the stamp from the CDR bytes (no message is decoded) and
    joins the graph as one more /clock subscriber, which the lockstep plant does not wait for.
    """

    def __init__(self, task_s: float) -> None:
        import rclpy
        from rosgraph_msgs.msg import Clock

        from youbot_bringup.recorder import header_stamp_ns
        from youbot_ros import qos, topics

        self._rclpy = rclpy
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node("launcher_progress", context=self.context)
        self.bar = progress_bar(round(task_s, 2), "youbot-launch", "sim s",
                                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} sim s [{elapsed}]")
        self.first_ns: int | None = None

        def on_clock(raw: bytes) -> None:
            ns = header_stamp_ns(raw)
            self.first_ns = ns if self.first_ns is None else self.first_ns
            self.bar.n = min(self.bar.total, round((ns - self.first_ns) * 1e-9, 2))
            self.bar.refresh()

        self.node.create_subscription(Clock, topics.CLOCK, on_clock, qos.profile(topics.spec(topics.CLOCK).qos),
                                      raw=True)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def wait(self, seconds: float) -> None:
        """Receive /clock for up to ``seconds`` (instead of sleeping)."""
        self.executor.spin_once(timeout_sec=seconds)

    def close(self) -> None:
        self.bar.close()
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()
        self._rclpy.try_shutdown(context=self.context)


def task_length_s(params: Path) -> float:
    """The plan's length (s) of the effective params file."""
    plan = SimConfig.from_file(params).plan()
    return (len(plan.rows) - 1) * plan.dt


def supervise(plant: Running, recorder: Running | None, running: list[Running], deadline: float,
              timeout: float, wait=time.sleep) -> Running | None:
    """Wait until the plant finishes; return the process that failed, if any. ``wait(s)`` passes the time."""
    while True:
        if plant.proc.poll() is not None:
            return plant if plant.proc.returncode != 0 else None
        for r in [*([recorder] if recorder else []), *running]:
            if r is not plant and r.proc.poll() is not None and (r.spec.required or r.proc.returncode != 0):
                return r
        if time.monotonic() > deadline:
            print(f"youbot-launch: timed out after {timeout:.0f} s", file=sys.stderr)
            return plant
        wait(0.05)


def run_processes(args: argparse.Namespace, params: Path, out: Path, nodes: list[NodeSpec]) -> int:
    env = child_environment(args.network)
    logs = out / "logs"
    logs.mkdir(exist_ok=True)
    exes = {spec.name: find_executable(spec.package, spec.executable) for spec in (RECORDER, *nodes)}
    ros_args = ["--ros-args", "--params-file", str(params)]
    recorder = None if args.no_record else start(
        RECORDER, [str(exes["recorder"]), "--out", str(out / "bag"), *ros_args], env, logs)
    running = [start(spec, [str(exes[spec.name]), *ros_args], env, logs) for spec in nodes]
    plant = next(r for r in running if r.spec.name == "plant_node")
    deadline = time.monotonic() + args.timeout
    failure = None
    progress = None
    try:
        if on_terminal():
            progress = SimTimeProgress(task_length_s(params))
        failure = supervise(plant, recorder, running, deadline, args.timeout,
                            wait=progress.wait if progress is not None else time.sleep)
    finally:  # also on Ctrl-C: never leave orphans, always close the bag
        if progress is not None:
            progress.close()
        codes = stop_all(list(reversed(running)))
        codes["recorder"] = stop(recorder, timeout_s=15.0) if recorder else 0
    if failure is not None:
        code = failure.proc.returncode
        # Exit 2 is a node's "refusing to start" (bad parameter); anything else, a signal above all, is a death.
        # (Wall time since the start cannot tell: a short run is over before STARTUP_S.)
        refused = code == EXIT_BAD_INPUT and time.monotonic() - failure.started < STARTUP_S + 2 * STOP_TIMEOUT_S * len(running)
        phase = "failed to start" if refused else "died"
        print(f"youbot-launch: node {failure.spec.name!r} {phase} ({describe_exit(code) if code is not None else 'timeout'}); "
              f"its log ({logs / (failure.spec.name + '.log')}):\n{log_tail(failure)}", file=sys.stderr)
        return EXIT_FAILED
    if codes["recorder"] != 0:
        print(f"youbot-launch: recorder exited with {describe_exit(codes['recorder'])}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def run_in_process(args: argparse.Namespace, params: Path, out: Path, nodes: list[NodeSpec]) -> int:
    from youbot_bringup.inprocess import run_graph

    return run_graph(params, None if args.no_record else out / "bag", nodes, timeout_s=args.timeout)


def _raise_interrupt(*_: object) -> None:
    raise KeyboardInterrupt


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    signal.signal(signal.SIGTERM, _raise_interrupt)
    if not args.network:
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    try:
        config, out, nodes = prepare(args)
        result_file = (out / "result.json").resolve()
        mode = REALTIME if args.realtime else LOCKSTEP
        params = write_params(config, out, k=args.k, mode=mode, result_file=result_file, nodes=nodes,
                              recording=not args.no_record)
        t0 = time.monotonic()
        runner = run_in_process if args.in_process else run_processes
        code = runner(args, params, out, nodes)
    except YoubotError as exc:
        print(f"youbot-launch: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("youbot-launch: interrupted; the graph was stopped and the bag closed", file=sys.stderr)
        return 130
    wall = time.monotonic() - t0
    if not args.no_record:
        print(f"youbot-launch: bag: {out / 'bag'}")
    if code != EXIT_OK:
        return code
    if not result_file.is_file():
        print("youbot-launch: the plant did not report a result", file=sys.stderr)
        return EXIT_FAILED
    result = json.loads(result_file.read_text(encoding="utf-8"))
    sim = result["sim_time_s"]
    ticking = result.get("wall_time_s")
    loop = f"; the loop itself {ticking:.2f} s, {sim / ticking:.1f}x real time" if ticking else ""
    print(f"youbot-launch: wall time {wall:.2f} s with start-up, sim time {sim:.2f} s{loop}")
    print(f"youbot-launch: cube {'PLACED' if result['success'] else 'NOT placed'}: grasped={result['grasped']}, "
          f"error {result['cube_goal_position_error_m'] * 1000:.2f} mm / {result['cube_goal_yaw_error_rad']:.4f} rad")
    return EXIT_OK if result["success"] else EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
