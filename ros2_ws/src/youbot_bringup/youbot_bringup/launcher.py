"""youbot-launch: start the whole graph, record it, wait for the task, stop cleanly.

Every node runs as its own process, found through the ament index as ``ros2 run``
finds it (``install/<pkg>/lib/<pkg>/<exe>``) and started with ``--ros-args
--params-file DIR/params.yaml``. The recorder starts first and stops last. When the
plant reports the task done, the nodes are stopped in reverse order with SIGINT. If a
required node dies, the launch stops the rest, closes the bag and exits 1 naming it.

``--nodes NAMES`` starts part of the graph (one side of a graph split across machines); the
other side is watched over DDS (youbot_bringup.peers): the start-up wait, its silence, its plant's
verdict (README "Two machines").

Exit codes: :data:`EXIT_CODES` (``--help`` lists them). DDS stays on loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) unless
``--network``. Every process takes the Fast DDS profile of youbot_ros.dds (DIR/fastdds.xml: peers found and lost
messages repaired in a tenth of a second, not in Fast DDS' 3 s) unless one is set.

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

from youbot_bag.live import add_foxglove_argument
from youbot_cell.config import CellSimConfig
from youbot_ros.dds import add_network_argument, keep_on_loopback, use_profile
from youbot_bringup.graph import (CELL_NODE, NODES, RECORDER, LOCKSTEP, REALTIME, NodeSpec, cmd_vel_stamped,
                                  graph_specs, node_parameters, select_nodes, with_cell)
from youbot_core.cli_args import USER_ERRORS, ArgumentParser, ExitCode, command, error_line, output_dir, raise_interrupt
from youbot_core.declared_params import ALL_NODES, read_params_file, uniform_sequences
from youbot_core.errors import YoubotError
from youbot_core.progress import on_terminal, progress_bar
from youbot_core.sim_config import shipped_config

PROG = "youbot-launch"
EXIT_CODES = {ExitCode.OK: "the cube was placed",
              ExitCode.FAILED: "the task failed, or a node failed (it is named, with the end of its log)",
              ExitCode.INTERRUPTED: "stopped by Ctrl-C (SIGINT) or SIGTERM: the graph is stopped and the bag closed"}
STOP_TIMEOUT_S = 5.0
#: On Ctrl-C, how long the nodes together may take to exit before SIGKILL, s: well inside the 5 s a Ctrl-C may
#: take, so that one node slow to shut down (rclpy's shutdown on a loaded machine) cannot hold the launch past it.
INTERRUPT_STOP_S = 3.0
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
    keep_on_loopback(network, env)
    env["PYTHONUNBUFFERED"] = "1"
    install = workspace_install_dir()
    if install is not None and not env.get("AMENT_PREFIX_PATH"):
        # As if install/setup.bash were sourced: nodes find each other's share/ files.
        env["AMENT_PREFIX_PATH"] = os.pathsep.join(str(p) for p in sorted(install.iterdir()) if p.is_dir())
    return env


def write_params(config: Path, out: Path, *, k: int | None, mode: str, result_file: Path, nodes: Sequence[NodeSpec],
                 recording: bool = True, graph: Sequence[NodeSpec] | None = None, record_topics: str = "") -> Path:
    """DIR/params.yaml: the user's config with --k applied and each node's (and the recorder's) launch parameters.

    ``nodes``: those started here; ``graph``: every node of the run (default ``nodes``; a split names both sides);
    ``record_topics``: the recorder's selection (youbot_bag.recorded.selected; '' everything)."""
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
    stamped = cmd_vel_stamped(doc)  # link.cmd_vel_stamped in any section holds for the whole /cmd_vel link
    for spec in (*nodes, RECORDER):
        section = doc.setdefault(spec.name, {"ros__parameters": {}})["ros__parameters"]
        cell = any(n.name == CELL_NODE.name for n in nodes)
        for name, value in node_parameters(spec, mode=mode, result_file=str(result_file), recording=recording,
                                           lossy_states=lossy, cell=cell, stamped_cmd_vel=stamped,
                                           graph=[n.name for n in (nodes if graph is None else graph)]).items():
            node = section
            *groups, leaf = name.split(".")
            for g in groups:
                node = node.setdefault(g, {})
            node[leaf] = value
    if record_topics:
        doc[RECORDER.name]["ros__parameters"]["record_topics"] = record_topics
    path = out / "params.yaml"
    path.write_text(yaml.safe_dump(uniform_sequences(doc), sort_keys=False), encoding="utf-8")  # as rcl parses it
    CellSimConfig.from_file(path)  # the effective file must still be valid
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
    """SIGINT to each of ``runs`` in order, then wait for them all until ``timeout_s`` from now (SIGKILL for any
    still running then); exit codes by name (-9 for one killed).

    The signals go out in order back to back and the processes exit concurrently, against one deadline:
    stopping them one after the other took longer than the 5 s a Ctrl-C may take on a loaded machine.
    """
    for run in runs:
        if run.proc.poll() is None:
            run.proc.send_signal(signal.SIGINT)
    deadline = time.monotonic() + timeout_s
    return {run.spec.name: stop(run, max(0.0, deadline - time.monotonic()), signalled=True) for run in runs}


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


#: How long the recorder may take to drain and close the bag after SIGINT, s (then SIGKILL).
RECORDER_STOP_S = 15.0


def stop_graph(running: Sequence[Running], recorder: Running | None, *, interrupted: bool) -> dict[str, int]:
    """Stop the nodes (in reverse start order), then the recorder; exit codes by name.

    At the end of a run the recorder is signalled last, so it records what the nodes publish on
    their way out. On Ctrl-C (``interrupted``) it is signalled with the nodes, so everything is down
    within the 5 s a Ctrl-C may take on a loaded machine; it still drains what arrives before it closes.
    The nodes then have :data:`INTERRUPT_STOP_S` together before SIGKILL, and each one killed is named.
    """
    if interrupted and recorder is not None and recorder.proc.poll() is None:
        recorder.proc.send_signal(signal.SIGINT)
    codes = stop_all(list(reversed(running)), INTERRUPT_STOP_S if interrupted else STOP_TIMEOUT_S)
    for name, code in codes.items():
        if interrupted and code == -signal.SIGKILL:  # the run's outcome is the interrupt; say who had to be killed
            print(f"youbot-launch: {name} did not stop within {INTERRUPT_STOP_S:g} s of the interrupt and was killed",
                  file=sys.stderr)
    codes["recorder"] = stop(recorder, RECORDER_STOP_S, signalled=interrupted) if recorder else 0
    return codes


def describe_exit(code: int) -> str:
    return f"signal {signal.Signals(-code).name}" if code < 0 else f"exit code {code}"


def log_tail(run: Running, lines: int = 5) -> str:
    text = Path(run.log.name).read_text(encoding="utf-8", errors="replace").strip().splitlines()
    return "\n".join("    " + line for line in text[-lines:])


def default_out_dir() -> Path:
    return Path("runs") / _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%d-%H%M%S")


def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog=PROG, description="Run, record and stop the youBot pick-and-place graph.",
                       exit_codes=EXIT_CODES)
    p.add_argument("--config", type=Path, default=None, help="ROS 2 params YAML (default: the shipped default.yaml)")
    p.add_argument("--out", type=Path, default=None, help="output directory (default runs/<timestamp>/); the bag goes in DIR/bag/")
    p.add_argument("--realtime", action="store_true", help="plant ticks on a wall timer at 100*k Hz (zero-order hold)")
    p.add_argument("--in-process", action="store_true", help="all nodes in one process, on one executor")
    p.add_argument("--k", type=int, default=None, help="servo ticks per 0.01 s (overrides control.k)")
    p.add_argument("--no-lift", action="store_true", help="do not start the lift node")
    p.add_argument("--no-record", action="store_true", help="do not record a bag (for benchmarks)")
    p.add_argument("--record-topics", default=None, metavar="SELECTION",
                   help="record only these topics: 'state' (the plant's per-tick state and every topic that is not "
                        "per-tick: fewer subscriptions, for 1 kHz realtime) or comma-separated paths; /joint_states "
                        "is always recorded; youbot-analyze needs the whole bag (default: every topic)")
    add_foxglove_argument(p, "serve the running graph (the recorder serves it)")
    add_network_argument(p)
    p.add_argument("--timeout", type=float, default=600.0, help="give up after this many seconds of wall time")
    add_split_arguments(p)
    return p


def announce_live_view(address: str, out: Path) -> None:
    """Check that the live view can listen there (LiveError: one line, exit 2) and say where it is."""
    from youbot_bag.live import check_address, is_loopback

    host, port = check_address(address)
    where = f"ws://{f'[{host}]' if ':' in host else host}:{port}" if port else f"a free port (see {out / 'logs' / 'recorder.log'})"
    print(f"youbot-launch: live view on {where} (Foxglove: Open connection, Foxglove WebSocket)", file=sys.stderr,
          flush=True)
    if not is_loopback(host):
        print(f"youbot-launch: warning: the live view listens on {host}:{port}: whoever reaches this port sees every "
              "topic of the run, unauthenticated and unencrypted", file=sys.stderr, flush=True)


def prepare(args: argparse.Namespace) -> tuple[Path, Path, list[NodeSpec]]:
    config = args.config if args.config is not None else shipped_config("default")
    if not config.is_file():
        raise LaunchError(f"--config {str(config)!r} does not exist or is not a file")
    if args.k is not None and args.k < 1:
        raise LaunchError(f"--k must be an integer >= 1, got {args.k}")
    if not args.timeout > 0:
        raise LaunchError(f"--timeout must be > 0 s, got {args.timeout}")
    if args.record_topics is not None:
        from youbot_bag.recorded import CELL_TOPICS, RECORDED_TOPICS, selected

        if not args.record_topics.strip():
            raise LaunchError("--record-topics needs a selection: 'state' or comma-separated topic paths (leave it "
                              "out to record every topic)")

        if args.no_record:
            raise LaunchError("--record-topics selects what is recorded: it cannot be combined with --no-record")
        selected((*RECORDED_TOPICS, *CELL_TOPICS), args.record_topics)  # a topic not recorded: one line, exit 2, before any node
    out = output_dir(args.out if args.out is not None else default_out_dir())  # a file or unwritable: at once
    read_params_file(config)
    sim = CellSimConfig.from_file(config)
    for warning in (sim.gain_warning(), sim.reach_warning(), sim.length_warning()):
        if warning is not None:
            print(f"youbot-launch: {warning}", file=sys.stderr)
    if sim.cell.enabled:
        if args.no_lift:
            raise LaunchError("this config is a workcell (cell.enabled: true): it needs the lift; drop --no-lift")
        from youbot_cell.cell_sim import CellSetup

        # The task must fit the cell (CellSetup refuses it here, before any node starts), and its time too.
        if (warning := CellSetup.from_file(config, sim).fit_warning()) is not None:
            print(f"youbot-launch: {warning}", file=sys.stderr)
    if (out / "bag").exists():
        raise LaunchError(f"{str(out / 'bag')!r} already exists; choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    nodes = [n for n in with_cell(NODES, sim.cell.enabled) if not (args.no_lift and n.name == "lift_node")]
    return config, out, nodes


class SimTimeProgress:
    """A bar of the graph's sim time against the task length: a raw /clock subscriber of the launcher's own.

    Only built on a terminal. It reads the stamp from the CDR bytes (no message is decoded) and
    joins the graph as one more /clock subscriber, which the lockstep plant does not wait for.
    """

    def __init__(self, task_s: float) -> None:
        import rclpy
        from rosgraph_msgs.msg import Clock

        from youbot_bag.cdr import header_stamp_ns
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
    """The plan's length (s) of the effective params file (a workcell: its cell.max_run_s, the longest it runs)."""
    sim = CellSimConfig.from_file(params)
    if sim.cell.enabled:
        return sim.cell.max_run_s
    plan = sim.plan()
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


def start_graph(args: argparse.Namespace, params: Path, out: Path, nodes: list[NodeSpec], *,
                record: bool) -> tuple[Running | None, list[Running]]:
    """Start the recorder (when ``record``, or to serve ``--foxglove``), then ``nodes``, each its own process
    logging to DIR/logs/."""
    env = child_environment(args.network)
    logs = out / "logs"
    logs.mkdir(exist_ok=True)
    exes = {spec.name: find_executable(spec.package, spec.executable) for spec in (RECORDER, *nodes)}
    ros_args = ["--ros-args", "--params-file", str(params)]
    own = [*(["--out", str(out / "bag")] if record else []), *(["--foxglove", args.foxglove] if args.foxglove else [])]
    recorder = None if not own else start(RECORDER, [str(exes["recorder"]), *own, *ros_args], env, logs)
    running = [start(spec, [str(exes[spec.name]), *ros_args], env, logs) for spec in nodes]
    return recorder, running


def report_failure(failure: Running, running: Sequence[Running]) -> int:
    """Say which process failed, how, and the end of its log; ExitCode.FAILED."""
    code = failure.proc.returncode
    # Exit 2 is a node's "refusing to start" (bad parameter); anything else, a signal above all, is a death.
    # (Wall time since the start cannot tell: a short run is over before STARTUP_S.)
    refused = code == ExitCode.BAD_INPUT and time.monotonic() - failure.started < STARTUP_S + 2 * STOP_TIMEOUT_S * len(running)
    phase = "failed to start" if refused else "died"
    print(f"youbot-launch: node {failure.spec.name!r} {phase} ({describe_exit(code) if code is not None else 'timeout'}); "
          f"its log ({failure.log.name}):\n{log_tail(failure)}", file=sys.stderr)
    return ExitCode.FAILED


def run_processes(args: argparse.Namespace, params: Path, out: Path, nodes: list[NodeSpec]) -> int:
    recorder, running = start_graph(args, params, out, nodes, record=not args.no_record)
    plant = next(r for r in running if r.spec.name == "plant_node")
    deadline = time.monotonic() + args.timeout
    failure = None
    progress = None
    interrupted = False
    try:
        if on_terminal():
            progress = SimTimeProgress(task_length_s(params))
        failure = supervise(plant, recorder, running, deadline, args.timeout,
                            wait=progress.wait if progress is not None else time.sleep)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:  # also on Ctrl-C: never leave orphans, always close the bag
        if progress is not None:
            progress.close()
        codes = stop_graph(running, recorder, interrupted=interrupted)
    if failure is not None:
        return report_failure(failure, running)
    if codes["recorder"] != 0:
        print(f"youbot-launch: recorder exited with {describe_exit(codes['recorder'])}", file=sys.stderr)
        return ExitCode.FAILED
    return ExitCode.OK


def run_in_process(args: argparse.Namespace, params: Path, out: Path, nodes: list[NodeSpec]) -> int:
    from youbot_bringup.inprocess import run_graph

    return run_graph(params, None if args.no_record else out / "bag", nodes, timeout_s=args.timeout,
                     foxglove=args.foxglove)

# --- a split launch: part of the graph here, the rest elsewhere (--nodes) ------------------------

#: Default waits of a split launch, s (see --startup-timeout and --stall-timeout).
STARTUP_TIMEOUT_S = 60.0
STALL_TIMEOUT_S = 10.0
#: How often a split launch repeats what it still waits for, s.
WAIT_REPORT_S = 5.0


def add_split_arguments(p: argparse.ArgumentParser) -> None:
    names = ",".join(s.name for s in graph_specs())
    p.add_argument("--nodes", default=None, metavar="NAMES",
                   help=f"start only these of the graph's processes (comma-separated, of {names}); another launch "
                        "starts the rest, usually on another host. Both sides take the same --config and flags")
    p.add_argument("--startup-timeout", type=float, default=STARTUP_TIMEOUT_S, metavar="S",
                   help="with --nodes: fail when the other side is not up after this many seconds "
                        f"(default {STARTUP_TIMEOUT_S:g})")
    p.add_argument("--stall-timeout", type=float, default=STALL_TIMEOUT_S, metavar="S",
                   help="with --nodes: stop the run when the other side has been silent this many seconds "
                        f"(default {STALL_TIMEOUT_S:g})")


@dataclass(frozen=True)
class Split:
    """This side of a graph split across launches."""

    local: list[NodeSpec]  #: graph nodes started here (the recorder not among them)
    record_here: bool  #: the recorder runs on this side
    remote: list[NodeSpec]  #: what the other side runs, the recorder included when it records there

    @property
    def here(self) -> list[NodeSpec]:
        return [*([RECORDER] if self.record_here else []), *self.local]


def split_of(args: argparse.Namespace, nodes: list[NodeSpec]) -> Split | None:
    """The split ``--nodes`` asks for, or None when this launch runs the whole graph."""
    if args.nodes is None:
        return None
    graph = [*([] if args.no_record else [RECORDER]), *nodes]
    chosen = select_nodes(args.nodes, graph)
    if len(chosen) == len(graph):
        return None
    if args.in_process:
        raise LaunchError("--nodes starts part of the graph as separate processes; it cannot be combined with --in-process")
    for name in ("startup_timeout", "stall_timeout"):
        if not getattr(args, name) > 0:
            raise LaunchError(f"--{name.replace('_', '-')} must be a number of seconds > 0, got {getattr(args, name)}")
    if args.foxglove is not None and RECORDER not in chosen:
        raise LaunchError("--foxglove: the recorder serves the live view, and this side does not run it; give "
                          "--foxglove to the side that records")
    return Split(local=[s for s in chosen if s != RECORDER], record_here=RECORDER in chosen,
                 remote=[s for s in graph if s not in chosen])


def wait_for_task_config(watch, params: Path, deadline: float) -> str | None:
    """Before starting a node, when the plant is remote: its /task/config must equal our params file.

    Returns a failure message when it does not come in time; raises LaunchError when it differs.
    """
    from youbot_bringup.peers import config_differences

    next_report = time.monotonic() + 1.0
    while watch.task_config is None:
        now = time.monotonic()
        if now > deadline:
            return ("start-up timed out: still waiting for plant_node's /task/config (is the other side started, "
                    "on this ROS_DOMAIN_ID, and reachable: ROS_AUTOMATIC_DISCOVERY_RANGE, ROS_STATIC_PEERS?)")
        if now >= next_report:
            print("youbot-launch: waiting for plant_node's /task/config", file=sys.stderr, flush=True)
            next_report = now + WAIT_REPORT_S
        watch.spin(0.05)
    from youbot_cell.cell_plan import published_config

    # The plant publishes the task as it runs it (in a cell, the goal on the platform): compare like with like.
    differences = config_differences(published_config(CellSimConfig.from_file(params)), watch.task_config)
    if differences:
        raise LaunchError(f"the plant on the other side runs other parameters ({'; '.join(differences)}); "
                          "both sides must take the same params file")
    return None


def supervise_split(watch, split: Split, plant: Running | None, recorder: Running | None, running: list[Running],
                    args: argparse.Namespace, started: float) -> Running | str | None:
    """Like :func:`supervise`, and watching the other side: the start-up wait, its silence, its plant's end.

    Returns the local process that failed, a message when the other side failed us, or None when the
    task ended (the local plant exited 0, or the remote plant published its result).
    """
    from youbot_bringup.peers import SILENCE_REPORT_S, describe_endpoints, describe_silence, describe_unheard

    deadline = started + args.timeout
    up: float | None = None  # when the other side was matched and every remote node had spoken
    next_report = time.monotonic() + 1.0
    quiet_before: set[str] = set()
    verdict_at: float | None = None  # when the remote plant's verdict arrived
    while True:
        if plant is not None and plant.proc.poll() is not None:
            return plant if plant.proc.returncode != 0 else None
        for r in [*([recorder] if recorder else []), *running]:
            if r is not plant and r.proc.poll() is not None and (r.spec.required or r.proc.returncode != 0):
                return r
        now = time.monotonic()
        if plant is None and watch.result is not None:
            # Our nodes may still be taking the plant's last state: stop them once they have settled.
            verdict_at = now if verdict_at is None else verdict_at
            if watch.settled(now, verdict_at) or now - verdict_at > STOP_TIMEOUT_S:
                return None
        if now > deadline:
            return f"timed out after {args.timeout:.0f} s"
        if up is None:
            # Start-up: the other side's endpoints, then the first message of each of its nodes (the
            # plant only ticks once every subscriber is there, so the first /clock can take a while).
            waiting = describe_endpoints(watch.missing()) or describe_unheard(watch.unheard())
            if not waiting:
                up = now
                print(f"youbot-launch: the other side is up and running ({len(watch.needed)} endpoints matched, "
                      f"{now - started:.1f} s after the start)", file=sys.stderr, flush=True)
            elif now - started > args.startup_timeout:
                return f"start-up timed out after {args.startup_timeout:g} s: still waiting for {waiting}"
            elif now >= next_report:
                print(f"youbot-launch: waiting for {waiting}", file=sys.stderr, flush=True)
                next_report = now + WAIT_REPORT_S
        # Silence, once every remote node has spoken (the graph runs), even while some of the other
        # side's endpoints are still unnamed here: a link lost then would otherwise wait out the whole
        # start-up timeout and blame start-up. Not after the verdict: then the other side stops talking.
        if watch.result is None and (up is not None or not watch.unheard()):
            quiet = [(b, q) for b, q in watch.silent(now) if q >= SILENCE_REPORT_S]
            names = {b.node for b, _ in quiet}
            if names - quiet_before:
                print(f"youbot-launch: the other side is silent: {describe_silence(quiet)}", file=sys.stderr, flush=True)
            for name in sorted(quiet_before - names):
                print(f"youbot-launch: {name} speaks again", file=sys.stderr, flush=True)
            quiet_before = names
            if any(q >= args.stall_timeout for _, q in quiet):
                return (f"the other side has been silent for {args.stall_timeout:g} s (--stall-timeout): "
                        f"{describe_silence(quiet)}; stopping this side")
        watch.spin(0.05)


def run_split(args: argparse.Namespace, params: Path, out: Path, split: Split, result_file: Path) -> int:
    """Run this side of a split launch; the other side is watched through a :class:`PeerWatch`."""
    from youbot_bringup.peers import PeerWatch, side_names

    mode = REALTIME if args.realtime else LOCKSTEP
    print(f"youbot-launch: this side runs {side_names(split.here)}; the other side {side_names(split.remote)}",
          file=sys.stderr, flush=True)
    started = time.monotonic()
    watch = PeerWatch(split.here, split.remote, mode)
    try:
        remote_plant = all(s.name != "plant_node" for s in split.local)
        problem = wait_for_task_config(watch, params, started + args.startup_timeout) if remote_plant else None
        if problem is not None:
            print(f"youbot-launch: {problem}", file=sys.stderr)
            return ExitCode.FAILED
        recorder, running = start_graph(args, params, out, split.local, record=split.record_here)
        plant = next((r for r in running if r.spec.name == "plant_node"), None)
        failure = None
        interrupted = False
        try:
            failure = supervise_split(watch, split, plant, recorder, running, args, started)
        except KeyboardInterrupt:
            interrupted = True
            raise
        finally:  # also on Ctrl-C: never leave orphans, always close the bag
            codes = stop_graph(running, recorder, interrupted=interrupted)
        if isinstance(failure, str):
            print(f"youbot-launch: {failure}", file=sys.stderr)
            return ExitCode.FAILED
        if failure is not None:
            return report_failure(failure, running)
        if codes["recorder"] != 0:
            print(f"youbot-launch: recorder exited with {describe_exit(codes['recorder'])}", file=sys.stderr)
            return ExitCode.FAILED
        if remote_plant:  # the verdict came over the network: keep it with this side's run too
            result_file.write_text(json.dumps(watch.result) + "\n", encoding="utf-8")
        return ExitCode.OK
    finally:
        watch.close()


def cell_summary(bag: Path) -> dict:
    """A workcell run's summary from its bag, as youbot-analyze writes it (``cell`` and ``cell_violations``:
    the cross-interlocks checked on the recorded physical truth, as the batch cell checks them)."""
    from youbot_analysis.bag import read_bag
    from youbot_analysis.report import run_summary
    from youbot_analysis.signals import extract

    return run_summary(extract(read_bag(bag)))


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    signal.signal(signal.SIGTERM, raise_interrupt)
    keep_on_loopback(args.network)
    try:
        config, out, nodes = prepare(args)
        split = split_of(args, nodes)
        if args.foxglove is not None:
            announce_live_view(args.foxglove, out)
        use_profile(out)  # peers found, a lost sample repaired, in 0.1 s, not 3 s (youbot_ros.dds)
        result_file = (out / "result.json").resolve()
        mode = REALTIME if args.realtime else LOCKSTEP
        params = write_params(config, out, k=args.k, mode=mode, result_file=result_file,
                              nodes=nodes if split is None else split.local, recording=not args.no_record,
                              graph=nodes, record_topics=args.record_topics or "")
        t0 = time.monotonic()
        if split is not None:
            code = run_split(args, params, out, split, result_file)
        else:
            runner = run_in_process if args.in_process else run_processes
            code = runner(args, params, out, nodes)
    except USER_ERRORS as exc:
        print(error_line(PROG, exc), file=sys.stderr)
        return ExitCode.BAD_INPUT
    except KeyboardInterrupt:
        print("youbot-launch: interrupted; the graph was stopped and the bag closed", file=sys.stderr)
        return ExitCode.INTERRUPTED
    wall = time.monotonic() - t0
    if not args.no_record and (split is None or split.record_here):
        print(f"youbot-launch: bag: {out / 'bag'}")
    if code != ExitCode.OK:
        return code
    if not result_file.is_file():
        print("youbot-launch: the plant did not report a result", file=sys.stderr)
        return ExitCode.FAILED
    result = json.loads(result_file.read_text(encoding="utf-8"))
    sim = result["sim_time_s"]
    ticking = result.get("wall_time_s")
    loop = f"; the loop itself {ticking:.2f} s, {sim / ticking:.1f}x real time" if ticking else ""
    print(f"youbot-launch: wall time {wall:.2f} s with start-up, sim time {sim:.2f} s{loop}")
    from youbot_core.outputs import safe_stop_line, verdict_line

    recorded = not args.no_record and (split is None or split.record_here)
    lines = [safe_stop_line("youbot-launch", result)]
    if "ended" in result:  # a workcell's result: its cross-interlocks are judged on the recorded physical truth
        if recorded:
            summary = cell_summary(out / "bag")
            from youbot_cell.cell_report import cell_clause, unfinished_line

            result = {**result, "success": result["success"] and summary["cell_violations"] == 0}
            print(verdict_line("youbot-launch", result, cell=cell_clause(summary)))
            lines.append(unfinished_line("youbot-launch", summary))
        else:
            print(verdict_line("youbot-launch", result, cell="cell violations not checked (no bag on this side)"))
    else:
        print(verdict_line("youbot-launch", result))
    for line in lines:
        if line is not None:
            print(line)
    return ExitCode.OK if result["success"] else ExitCode.FAILED


if __name__ == "__main__":
    sys.exit(main())
