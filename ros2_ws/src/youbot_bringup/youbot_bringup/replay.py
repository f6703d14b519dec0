"""youbot-replay: re-run one node on the inputs it saw in a recorded run, and diff its outputs.

  youbot-replay BAG --node NODE [--as NAME] [--params FILE] [--tol T] [--settle S] --out DIR

Regression by replay. NODE is a node of the graph (``odometry_node``, ``controller_node``,
``trajectory_node``, ...), started from the colcon install tree as ``ros2 run`` finds it, or
the path of your own executable with ``--as NAME``, the graph node it stands in for (it is
started as that node: ``-r __node:=NAME``; a ``.py`` file runs with this Python). Then:

1. Parameters (DIR/params.yaml): what the recorded run published on ``/task/config``
   (``task.*``, ``trajectory.*``, ``control.*``, ``plant.*``) and ``use_sim_time: true``.
   ``--params FILE`` is passed after it, so every parameter FILE sets wins over the recording
   (ROS 2 applies ``--params-file`` arguments in order, the later wins); the others keep their
   recorded values, and a node's own parameters outside those groups take its defaults.
2. The node starts (its output in DIR/logs/NAME.log) and the ROS graph tells which topics it
   subscribes to and publishes, once it has created every topic the registry names for NAME
   (or, if it never creates one, once its topics have not changed for ``--settle`` seconds, 20 by
   default). Its inputs are the
   bag's topics it subscribes to (``/clock`` too, through ``use_sim_time``); its outputs, the
   bag's topics it publishes or the topic registry names it the publisher of.
3. The recorded inputs are published, raw CDR unchanged with the recorded QoS, tick by tick: a
   tick is every input message with one stamp (the header stamp, else the log time), in recorded
   order. After each tick the replay waits until the node has published, on each of its stamped
   output topics, as many messages stamped up to that tick as the recorded node did: the node is
   never fed a tick ahead, as in the lockstep graph. An output the node stops producing is waited
   for once (10 s for a silent tick, 0.5 s after its other outputs of the tick), then no more.
4. The outputs are recorded to DIR/bag (logged at their stamps; an unstamped message at the tick
   being fed), the node is stopped, and DIR/bag is compared with the recorded outputs signal by
   signal with the ``youbot-analyze --compare`` machinery; of ``/diagnostics`` only the node's own
   statuses count (their names begin ``NAME:``). The table goes to stdout and DIR/compare.txt.

A truncated bag (a crash cut it short) is replayed up to its last complete tick, and compared up
to that tick. DDS stays on loopback.
"""

from __future__ import annotations

import argparse
import bisect
import json
import math
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from youbot_bag.bag_play import RawBag, RawMessage, read_raw, refuse
from youbot_bringup.graph import CMD_VEL_STAMPED
from youbot_core.cli_args import ArgumentParser, ExitCode, command, output_dir, raise_interrupt
from youbot_core.declared_params import uniform_sequences
from youbot_core.errors import InputError, YoubotError
from youbot_ros import topics
from youbot_ros.dds import ensure_profile

PROG = "youbot-replay"
EXIT_CODES = {
    ExitCode.OK: "every output signal within --tol of the recording",
    ExitCode.FAILED: "they differ (the first diverging signal and its time are named), or the node died",
    ExitCode.BAD_INPUT: "bad input (bag, node, parameters, --out), or the node refused to start (its message is "
                        "shown): one line",
    ExitCode.INTERRUPTED: "Ctrl-C (SIGINT) or SIGTERM: the node is stopped and DIR/bag closed first",
}
#: The node must appear in the ROS graph within this long of its start (s).
DISCOVERY_S = 30.0
#: With every topic the registry names for it, its list of topics unchanged this long means it has created them all (s).
SETTLE_S = 1.0
#: Without one of them, it has created all it will once its list is unchanged this long (s).
INCOMPLETE_S = 20.0
#: How long a tick may go without any output the recording says is due (s).
SILENT_TICK_S = 10.0
#: How long the rest of a tick's outputs may lag behind its first one (s).
GRACE_S = 0.5
TASK_CONFIG = topics.spec(topics.TASK_CONFIG).path
JOINT_STATES = topics.spec(topics.JOINT_STATES).path
CMD_VEL = topics.spec(topics.CMD_VEL).path
LIFT_PATHS = {t.path for t in topics.LIFT_TOPICS}
DIAGNOSTICS = topics.spec(topics.DIAGNOSTICS).path
NODE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
#: Nodes the replay refuses, and why.
UNREPLAYABLE = {
    "plant_node": "plant_node cannot be replayed: it owns simulated time, and its inputs (the controller's commands) "
                  "answer its own outputs; replay the nodes it drives (odometry_node, controller_node, "
                  "trajectory_node, lift_node)",
}


class ReplayError(InputError):
    """The replay cannot start as asked: bad bag, node, parameters or output directory."""


class Interrupted(Exception):
    """SIGINT or SIGTERM arrived: the replay stops at its next safe point (never inside a callback)."""


class NodeFailed(Exception):
    """The node under test exited; ``code`` is its exit code."""

    def __init__(self, code: int, phase: str) -> None:
        super().__init__(f"{phase} (exit code {code})")
        self.code, self.phase = code, phase


@dataclass(frozen=True)
class Tick:
    """The input messages of one stamp, in recorded order."""

    stamp_ns: int
    messages: tuple[RawMessage, ...]


def tick_stamp_ns(msg: RawMessage, msgtype: str) -> int:
    """The tick a message belongs to: its header stamp (the recorder's rule), else its log time."""
    from youbot_bag.cdr import header_stamp_ns
    from youbot_bag.recorder import STAMPED_TYPES

    return header_stamp_ns(msg.data) if msgtype in STAMPED_TYPES else msg.time_ns


def complete_ticks(ticks: Sequence[Tick], complete: bool) -> list[Tick]:
    """The ticks a replay feeds: all of a complete bag's; a truncated bag's up to its last complete one.

    A crash cuts the recording inside a tick: some of its messages are in the bag, others (the outputs the
    recorded node was about to publish) are not. So a truncated bag's last tick is left out, fed to nobody
    and compared nowhere; what precedes it was recorded whole (the lockstep graph starts a tick only
    after every output of the one before).

    >>> ticks = [Tick(t, ()) for t in (0, 10, 20)]
    >>> [t.stamp_ns for t in complete_ticks(ticks, True)], [t.stamp_ns for t in complete_ticks(ticks, False)]
    ([0, 10, 20], [0, 10])
    """
    return list(ticks) if complete else list(ticks[:-1])


def group_ticks(bag: RawBag, topics: Sequence[str]) -> list[Tick]:
    """The messages of ``topics`` grouped by tick, ticks in time order, recorded order within one."""
    wanted = set(topics)
    by_stamp: dict[int, list[RawMessage]] = {}
    for m in bag.messages:  # log-time order, recorded order within one log time: a tick's own order
        if m.topic in wanted:
            by_stamp.setdefault(tick_stamp_ns(m, bag.channels[m.topic].msgtype), []).append(m)
    return [Tick(t, tuple(by_stamp[t])) for t in sorted(by_stamp)]


def graph_outputs(name: str, cell: bool = False) -> set[str]:
    """Topics the declared graph says ``name`` publishes (none for a node it does not have).

    >>> sorted(graph_outputs("odometry_node")), sorted(graph_outputs("lift_node", cell=True))[:2]
    (['/diagnostics', '/odom'], ['/diagnostics', '/lift/a1'])
    """
    from youbot_cell.layer import declared

    try:
        return {t.path for t in declared(cell).node(name).publishes}
    except KeyError:
        return set()


def graph_inputs(name: str, cell: bool = False) -> set[str]:
    """Topics the declared graph says ``name`` takes, /clock included (the replay runs it on sim time).

    >>> sorted(graph_inputs("controller_node")), sorted(graph_inputs("trajectory_node", cell=True))
    (['/clock', '/joint_states', '/odom', '/reference/current'], ['/cell/status', '/clock'])
    """
    from youbot_cell.layer import declared

    try:
        return {t.path for t in declared(cell).node(name).inputs(sim_time=True)}
    except KeyError:
        return set()


# --- preparation: everything that can be checked before a process starts -----------------------
@dataclass
class Plan:
    """A checked replay: what to start, with which parameters, on which bag."""

    bag: RawBag
    name: str
    cell: bool  #: the recorded run was a workcell's (cell.enabled): its nodes, their topics
    argv: list[str]
    out: Path
    params: Path
    overrides: dict[str, tuple[Any, Any]]  #: parameter -> (recorded, --params) where --params changes it
    user_params: Path | None
    tol: float
    timeout_s: float
    notes: list[str] = field(default_factory=list)  #: what the replay changed about the bag or the node's parameters
    incomplete_s: float = INCOMPLETE_S  #: --settle: how long a node short of the graph's topics may keep them unchanged


def graph_specs_of(cell: bool) -> tuple:
    """The nodes of the recorded run's graph (a workcell's variants and cell_node when ``cell``)."""
    from youbot_bringup.graph import CELL_NODE, NODES, with_cell

    return (*with_cell(NODES, cell), *((CELL_NODE,) if cell else ()))


def resolve_node(node: str, as_name: str | None, cell: bool = False) -> tuple[str, list[str]]:
    """(node name, command) for a graph node name or an executable path; ``cell``: the recorded run was a
    workcell's, whose nodes run in its variants."""
    from youbot_bringup.launcher import find_executable

    specs = graph_specs_of(cell)
    names = ", ".join(n.name for n in specs if n.name not in UNREPLAYABLE)
    spec = next((n for n in specs if n.name == node and node not in UNREPLAYABLE), None)
    if spec is not None:
        if as_name not in (None, node):
            raise ReplayError(f"--as is for an executable path; {node!r} is a node of the graph already")
        return spec.name, [str(find_executable(spec.package, spec.executable))]
    if node in UNREPLAYABLE:
        raise ReplayError(UNREPLAYABLE[node])
    path = Path(node)
    if os.sep not in node and not path.exists():
        raise ReplayError(f"--node {node!r} is neither a node of the graph ({names}) nor an executable path")
    if not path.is_file():
        raise ReplayError(f"--node {node!r}: no such file")
    if as_name is None:
        raise ReplayError(f"--node {node!r} is an executable: give --as NAME, the graph node it stands in for "
                          f"(one of {names})")
    if not NODE_NAME.match(as_name):
        raise ReplayError(f"--as {as_name!r} is not a valid ROS node name (letters, digits, '_')")
    if as_name in UNREPLAYABLE:
        raise ReplayError(UNREPLAYABLE[as_name])
    if as_name not in {n.name for n in specs}:
        raise ReplayError(f"--as {as_name!r} is not a node of the recorded graph: one of {names}")
    if path.suffix == ".py":
        command = [sys.executable, str(path.resolve())]
    elif os.access(path, os.X_OK):
        command = [str(path.resolve())]
    else:
        raise ReplayError(f"--node {node!r} is not executable (chmod +x it, or give a .py file)")
    return as_name, [*command, "--ros-args", "-r", f"__node:={as_name}"]


def recorded_parameters(bag: RawBag) -> dict[str, Any]:
    """The flat parameters the recorded run published on /task/config ({} if the bag has none)."""
    from youbot_cell.config import CellSimConfig

    msgs = [m for m in bag.messages if m.topic == TASK_CONFIG]
    if not msgs:
        return {}
    text = bag.deserialize(msgs[-1].data, bag.channels[TASK_CONFIG].msgtype).data
    try:
        flat = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ReplayError(f"the bag's {TASK_CONFIG} is not JSON ({exc.msg} at {exc.pos})") from None
    CellSimConfig.from_flat(flat)  # ConfigError naming the parameter if the recording is not a valid config
    return flat


def nest(flat: dict[str, Any]) -> dict[str, Any]:
    """{'control.kp': 2} -> {'control': {'kp': 2}} (the shape of a ROS 2 params file).

    >>> nest({"control.kp": 2.0, "task.cube_goal": [0, -1, 0], "use_sim_time": True})
    {'control': {'kp': 2.0}, 'task': {'cube_goal': [0, -1, 0]}, 'use_sim_time': True}
    """
    out: dict[str, Any] = {}
    for name, value in flat.items():
        *groups, leaf = name.split(".")
        node = out
        for g in groups:
            node = node.setdefault(g, {})
        node[leaf] = value
    return out


def overrides(recorded: dict[str, Any], user: Path | None, name: str) -> dict[str, tuple[Any, Any]]:
    """Parameters --params sets to another value than the recording: name -> (recorded, given)."""
    from youbot_core.declared_params import node_params, read_params_file

    if user is None:
        return {}
    given = node_params(read_params_file(user), name)
    return {k: (recorded.get(k), v) for k, v in sorted(given.items()) if recorded.get(k) != v}


def prepare(args: argparse.Namespace) -> Plan:
    """Check every argument and write DIR/params.yaml; ReplayError (or ConfigError) on bad input."""
    if not (math.isfinite(args.tol) and args.tol >= 0.0):
        raise ReplayError(f"--tol must be a finite number >= 0, got {args.tol}")
    if not (math.isfinite(args.timeout) and args.timeout > 0.0):
        raise ReplayError(f"--timeout must be a finite number of seconds > 0, got {args.timeout}")
    if not (math.isfinite(args.settle) and args.settle > 0.0):
        raise ReplayError(f"--settle must be a finite number of seconds > 0, got {args.settle}")
    if args.params is not None and not args.params.is_file():
        raise ReplayError(f"--params {str(args.params)!r} does not exist or is not a file")
    resolve_node(args.node, args.as_name, cell=True)  # a bad --node or --as is refused before the bag is read
    out: Path = output_dir(args.out)
    if (out / "bag").exists():
        raise ReplayError(f"{str(out / 'bag')!r} already exists; choose another --out")
    bag = read_raw(args.bag)
    if not bag.complete:
        print(f"{PROG}: warning: the bag is truncated ({bag.reason}); replaying and comparing up to its last "
              "complete tick", file=sys.stderr)
    recorded = recorded_parameters(bag)
    if not recorded and args.params is None:
        raise ReplayError(f"the bag has no {TASK_CONFIG} to take the node's parameters from: give --params FILE")
    cell = bool(recorded.get("cell.enabled", False))
    name, argv = resolve_node(args.node, args.as_name, cell)
    bag, notes = in_current_interfaces(bag, name)
    changed = overrides(recorded, args.params, name)  # also checks FILE's shape (ConfigError)
    out.mkdir(parents=True, exist_ok=True)
    params = out / "params.yaml"
    run_params = {**recorded, "use_sim_time": True}  # every replayable node follows /clock
    if CMD_VEL in bag.channels and bag.channels[CMD_VEL].msgtype == topics.spec(CMD_VEL).type_on(False):
        run_params[CMD_VEL_STAMPED] = False  # the recording's plain Twist /cmd_vel: the node publishes one too
        notes.append(f"the bag's {CMD_VEL} is a plain Twist: the node runs with {CMD_VEL_STAMPED}: false")
    doc = {"/**": {"ros__parameters": nest(run_params)}}
    params.write_text(yaml.safe_dump(uniform_sequences(doc), sort_keys=False), encoding="utf-8")
    argv = [*argv, *([] if "--ros-args" in argv else ["--ros-args"]), "--params-file", str(params)]
    if args.params is not None:  # a copy as rcl parses it (uniform_sequences), after the recorded ones
        mine = out / "params_given.yaml"
        mine.write_text(yaml.safe_dump(uniform_sequences(yaml.safe_load(args.params.read_text(encoding="utf-8"))),
                                       sort_keys=False), encoding="utf-8")
        argv += ["--params-file", str(mine)]
    return Plan(bag, name, cell, argv, out, params, changed, args.params, args.tol, args.timeout, notes,
                incomplete_s=args.settle)


def in_current_interfaces(bag: RawBag, name: str) -> tuple[RawBag, list[str]]:
    """(the bag in today's interfaces, what was converted): a bag recorded before issue 32 through
    :func:`youbot_bag.legacy.upgrade`; ReplayError for a node whose old outputs do not convert (lift_node)."""
    from youbot_bag import legacy

    joints = JOINT_STATES in bag.channels and next(
        (list(bag.deserialize(m.data, bag.channels[JOINT_STATES].msgtype).name)
         for m in bag.messages if m.topic == JOINT_STATES), [])
    old = legacy.old_interfaces({t: c.msgtype for t, c in bag.channels.items()}, joints or [])
    if not old:
        return bag, []
    if graph_outputs(name, cell=True) & {t for t in bag.channels if t in LIFT_PATHS
                                         and topics.spec(t).msgtype != bag.channels[t].msgtype}:
        raise ReplayError(f"{name} cannot be replayed on this bag: it was recorded before issue 32 "
                          f"({'; '.join(old)}), and its unstamped lift signals have no stamp to compare by")
    return legacy.upgrade(bag), [f"the bag was recorded before issue 32 ({'; '.join(old)}): its {JOINT_STATES} "
                                 f"and {topics.spec(topics.ARM_COMMAND).path} are read in today's interfaces "
                                 "(youbot_bag.legacy: the gripper as two fingers in m, in the arm command)"]


# --- the run: the node under test, its inputs and its recorded outputs -------------------------
@dataclass
class Fed:
    """What the replay did."""

    inputs: list[str]
    outputs: list[str]
    ticks: int = 0
    messages: int = 0
    wall_s: float = 0.0
    notes: list[str] = field(default_factory=list)
    #: A truncated bag: the stamp (ns) of its last complete tick, up to which it was fed and is compared.
    until_ns: int | None = None


class Feeder:
    """The replay's side of the graph: input publishers, a recorder of the outputs, the lockstep wait."""

    def __init__(self, plan: Plan, proc, context, stop: threading.Event) -> None:
        import rclpy

        from youbot_ros.main import make_executor

        self.plan, self.proc, self.context, self.stop = plan, proc, context, stop
        self.node = rclpy.create_node("youbot_replay", context=context)
        self.executor = make_executor(context)
        self.executor.add_node(self.node)
        self.recorder = None  # youbot_bag.recorder.Recorder of the outputs, once they are known
        self.notes: list[str] = []  # said before the replay's other notes
        self.now_ns = 0  # the tick being fed: the log time of an unstamped output

    # The node under test: wait for it in the graph, with every topic it will create.
    def discover(self) -> tuple[dict[str, list[str]], dict[str, list[str]]]:
        """The node's subscriptions and publications, once it has created them all.

        A node can appear in the graph long before its last topic (the controller loads the servo
        kernel between its /clock and its inputs), so "all" means: every bag topic the registry
        names for this node, its topics then unchanged for SETTLE_S; or, for a node that never
        creates one of those (your own executable may not), its topics unchanged for ``--settle`` (INCOMPLETE_S).
        """
        bag, name = self.plan.bag, self.plan.name
        want_subs = graph_inputs(name, self.plan.cell) & set(bag.channels)
        want_pubs = (graph_outputs(name, self.plan.cell) & set(bag.channels)) - want_subs
        t0 = time.monotonic()
        seen, since, appeared = None, t0, False
        while time.monotonic() < t0 + (self.plan.timeout_s if appeared else DISCOVERY_S):
            self.check_alive("failed to start")
            if (name, "/") in self.node.get_node_names_and_namespaces():
                appeared = True
                try:
                    subs = dict(self.node.get_subscriber_names_and_types_by_node(name, "/"))
                    pubs = dict(self.node.get_publisher_names_and_types_by_node(name, "/"))
                except Exception:  # noqa: BLE001 - the node vanished between two graph queries: ask again
                    subs = pubs = None
                snapshot = None if subs is None else (sorted(subs.items()), sorted(pubs.items()))
                if snapshot != seen:
                    seen, since = snapshot, time.monotonic()
                elif snapshot is not None:
                    complete = want_subs <= set(subs) and want_pubs <= set(pubs)
                    if time.monotonic() - since >= (SETTLE_S if complete else self.plan.incomplete_s):
                        if not complete:
                            missing = sorted((want_subs - set(subs)) | (want_pubs - set(pubs)))
                            self.notes.append(f"{name} never created {', '.join(missing)} (the graph's "
                                              f"{name} has them); replaying with the topics it has")
                        return subs, pubs
            time.sleep(0.05)
        if appeared:
            raise TimeoutError(f"node {name!r} was still creating topics after --timeout {self.plan.timeout_s:g} s")
        raise ReplayError(f"node {name!r} did not appear in the ROS graph within {DISCOVERY_S:g} s "
                          f"(is it named {name!r}? its log: {self.log_path()})")

    def log_path(self) -> Path:
        return self.plan.out / "logs" / f"{self.plan.name}.log"

    def check_alive(self, phase: str) -> None:
        """Called in every wait loop: Interrupted once a signal came, NodeFailed once the node exited."""
        if self.stop.is_set():
            raise Interrupted
        code = self.proc.poll()
        if code is not None:
            raise NodeFailed(code, phase)

    def connect(self, subs: dict[str, list[str]], pubs: dict[str, list[str]]) -> Fed:
        """Input publishers and the output recorder, matched with the node before anything is fed."""
        bag, name = self.plan.bag, self.plan.name
        inputs = sorted(t for t in subs if t in bag.channels)
        if not inputs:
            raise ReplayError(f"node {name!r} subscribes to none of the bag's topics (it subscribes to "
                              f"{', '.join(sorted(subs)) or 'nothing'})")
        for topic in inputs:
            if bag.channels[topic].msgtype not in subs[topic]:
                raise ReplayError(f"node {name!r} subscribes to {topic} as {', '.join(subs[topic])}; "
                                  f"the bag has {bag.channels[topic].msgtype}")
        outputs = sorted((set(pubs) | graph_outputs(name, self.plan.cell)) & set(bag.channels) - set(inputs))
        from youbot_bag.recorder import STAMPED_TYPES, Recorder, message_class

        self.pubs = {t: self.node.create_publisher(message_class(bag.channels[t].msgtype), t,
                                                   bag.channels[t].profile) for t in inputs}
        self.recorder = Recorder(self.plan.out / "bag", [(t, bag.channels[t].msgtype) for t in outputs],
                                 unstamped_time=lambda: self.now_ns, context=self.context)
        self.executor.add_node(self.recorder)
        published = [t for t in outputs if t in pubs]
        self._wait_matched(inputs, published)
        stamped = [t for t in published if bag.channels[t].msgtype in STAMPED_TYPES]
        self.gated = stamped or published
        return Fed(inputs, outputs, notes=list(self.notes))

    def _wait_matched(self, inputs: Sequence[str], outputs: Sequence[str]) -> None:
        name = self.plan.name
        need = {t: max(1, sum(i.node_name == name for i in self.node.get_subscriptions_info_by_topic(t)))
                for t in inputs}
        subs = {s.topic_name: s for s in self.recorder.subscriptions}
        deadline = time.monotonic() + DISCOVERY_S
        while True:
            waiting = [t for t in inputs if self.pubs[t].get_subscription_count() < need[t]]
            waiting += [t for t in outputs if subs[t].get_publisher_count() < 1]
            if not waiting:
                return
            self.check_alive("died before the replay began")
            if time.monotonic() > deadline:
                raise ReplayError(f"node {name!r} did not connect on {', '.join(waiting)} within {DISCOVERY_S:g} s")
            self.executor.spin_once(timeout_sec=0.05)

    def expected(self) -> dict[str, list[int]]:
        """Per gated output topic: the sorted stamps of what the recorded node published on it."""
        from youbot_analysis.replay_diff import own_status

        bag, name = self.plan.bag, self.plan.name
        stamps: dict[str, list[int]] = {t: [] for t in self.gated}
        for m in bag.messages:
            if m.topic in stamps:
                msgtype = bag.channels[m.topic].msgtype
                if m.topic == DIAGNOSTICS and not own_status(bag.deserialize(m.data, msgtype), name):
                    continue
                stamps[m.topic].append(tick_stamp_ns(m, msgtype))
        return {t: sorted(s) for t, s in stamps.items()}

    def feed(self, fed: Fed, deadline: float) -> None:
        """Every tick of inputs, each after the node's outputs of the previous one."""
        bag = self.plan.bag
        every = group_ticks(bag, fed.inputs)
        ticks = complete_ticks(every, bag.complete)
        if not bag.complete and ticks:
            fed.until_ns = ticks[-1].stamp_ns
            fed.notes.append(f"the bag is truncated: replayed and compared up to its last complete tick, t = "
                             f"{fed.until_ns * 1e-9:.4f} s (the cut-off tick at {every[-1].stamp_ns * 1e-9:.4f} s "
                             "is left out)")
        due = self.expected()
        t0 = time.monotonic()
        for tick in ticks:
            self.check_alive("died during the replay")
            self.now_ns = tick.stamp_ns
            for m in tick.messages:
                self.pubs[m.topic].publish(m.data)
            fed.messages += len(tick.messages)
            fed.ticks += 1
            want = {t: bisect.bisect_right(s, tick.stamp_ns) for t, s in due.items() if t in self.gated}
            self._wait_outputs(want, tick.stamp_ns, fed)
            if time.monotonic() > deadline:
                raise TimeoutError(f"the replay took longer than --timeout {self.plan.timeout_s:g} s")
        fed.wall_s = time.monotonic() - t0

    def _wait_outputs(self, want: dict[str, int], stamp_ns: int, fed: Fed) -> None:
        counts = self.recorder.counts
        short = [t for t, n in want.items() if counts[t] < n]
        if not short:
            return
        last = time.monotonic()
        total = sum(counts[t] for t in self.gated)
        progressed = False
        while short:
            self.executor.spin_once(timeout_sec=0.05)
            now_total = sum(counts[t] for t in self.gated)
            now = time.monotonic()
            if now_total != total:
                total, last, progressed = now_total, now, True
            short = [t for t, n in want.items() if counts[t] < n]
            if short and now - last > (GRACE_S if progressed else SILENT_TICK_S):
                for t in short:
                    self.gated.remove(t)
                    fed.notes.append(f"{t}: by t = {stamp_ns * 1e-9:.4f} s the node published {counts[t]} messages, "
                                     f"the recording has {want[t]}; no longer waiting for it")
                return
            if short:
                self.check_alive("died during the replay")

    def finish(self) -> None:
        from youbot_bag.recorder import drain

        if self.recorder is not None:
            drain(self.executor, self.recorder)

    def close(self) -> None:
        for node in [self.node, *([self.recorder] if self.recorder else [])]:
            self.executor.remove_node(node)
            if node is self.recorder:
                node.close()
            node.destroy_node()
        self.executor.shutdown()


# --- the comparison ---------------------------------------------------------------------------
def compare(plan: Plan, fed: Fed) -> tuple[int, str]:
    """(exit code, the report) of DIR/bag against the recording (youbot_analysis.replay_diff)."""
    from youbot_analysis.replay_diff import compare_replay

    identical, table, verdict = compare_replay(plan.out / "bag", plan.bag, fed.outputs, plan.name, plan.tol,
                                               until_ns=fed.until_ns)
    report = f"{table}\n{PROG}: {verdict}"
    (plan.out / "compare.txt").write_text(report + "\n", encoding="utf-8")
    return (ExitCode.OK if identical else ExitCode.FAILED), report


# --- the command ------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0],
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog="\n".join(__doc__.splitlines()[1:]), exit_codes=EXIT_CODES)
    p.add_argument("bag", type=Path, help="the recorded run: rosbag2 directory (one .mcap) or .mcap file")
    p.add_argument("--node", required=True, help="a node of the graph (controller_node, ...) or an executable path")
    p.add_argument("--as", dest="as_name", default=None, metavar="NAME",
                   help="with an executable path: the graph node it stands in for")
    p.add_argument("--params", type=Path, default=None, metavar="FILE",
                   help="ROS 2 params YAML; every parameter it sets wins over the recorded /task/config")
    p.add_argument("--tol", type=float, default=1e-9, help="absolute tolerance per signal (default 1e-9)")
    p.add_argument("--out", type=Path, required=True, help="output directory: DIR/bag, DIR/params.yaml, DIR/logs/")
    p.add_argument("--timeout", type=float, default=600.0, help="give up after this many seconds of wall time")
    p.add_argument("--settle", type=float, default=INCOMPLETE_S, metavar="S",
                   help="a node that never creates every topic the graph's node has is replayed with what it has once "
                        f"its topics have not changed for S seconds (default {INCOMPLETE_S:g})")
    return p


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    try:
        plan = prepare(args)
    except (YoubotError, OSError) as exc:
        return refuse(PROG, exc)
    # While the node runs, a signal only sets `stop`: the wait loops raise Interrupted at their next pass,
    # never inside a callback or the bag writer, and the node is stopped and the bag closed in order.
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    try:
        return run(plan, stop)
    except KeyboardInterrupt:  # during the comparison, after the node has stopped
        print(f"{PROG}: interrupted", file=sys.stderr)
        return ExitCode.INTERRUPTED


def run(plan: Plan, stop: threading.Event | None = None) -> int:
    """Start the node, feed it, stop it, compare; returns the exit code (ExitCode.INTERRUPTED once ``stop`` is set)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from youbot_bringup.graph import NodeSpec
    from youbot_bringup.launcher import child_environment, describe_exit, log_tail, start
    from youbot_bringup.launcher import stop as stop_node

    source = "the recording's /task/config"
    if plan.user_params:
        changed = [f"{k} {a!r} -> {b!r}" for k, (a, b) in plan.overrides.items() if a is not None]
        added = sum(a is None for a, _ in plan.overrides.values())
        what = [f"changes {', '.join(changed)}" if changed else "changes nothing the recording set"]
        what += [f"sets {added} parameters the recording does not have"] if added else []
        source += f", then {plan.user_params} (it {'; '.join(what)})"
    exe = plan.argv[1] if plan.argv[0] == sys.executable else plan.argv[0]
    print(f"{PROG}: {plan.name}: {exe}; parameters from {source}", flush=True)
    for note in plan.notes:
        print(f"{PROG}: note: {note}", flush=True)
    logs = plan.out / "logs"
    logs.mkdir(exist_ok=True)
    ensure_profile()  # Fast DDS: peers found and lost samples repaired in 0.1 s, here and in the node (youbot_ros.dds)
    running = start(NodeSpec(plan.name, "", plan.argv[0], ""), plan.argv, child_environment(False), logs)
    context = rclpy.context.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    feeder = None
    fed = None
    code: int | None = None
    try:
        feeder = Feeder(plan, running.proc, context, threading.Event() if stop is None else stop)
        deadline = time.monotonic() + plan.timeout_s
        fed = feeder.connect(*feeder.discover())
        print(f"{PROG}: inputs {', '.join(fed.inputs)}; outputs {', '.join(fed.outputs)}", flush=True)
        feeder.feed(fed, deadline)
        feeder.finish()
    except NodeFailed as exc:
        if exc.phase == "failed to start" and exc.code == ExitCode.BAD_INPUT:
            print(f"{PROG}: error: node {plan.name!r} refused to start (exit code 2): "
                  f"{log_tail(running, 1).strip()}", file=sys.stderr)
            code = ExitCode.BAD_INPUT
        else:
            print(f"{PROG}: node {plan.name!r} {exc.phase} ({describe_exit(exc.code)}); its log "
                  f"({logs / (plan.name + '.log')}):\n{log_tail(running)}", file=sys.stderr)
            code = ExitCode.FAILED
    except ReplayError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        code = ExitCode.BAD_INPUT
    except TimeoutError as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        code = ExitCode.FAILED
    except Interrupted:
        code = ExitCode.INTERRUPTED
    finally:
        stop_node(running)
        if feeder is not None:
            feeder.close()
        rclpy.try_shutdown(context=context)
        if stop is not None:  # the node is stopped and DIR/bag closed: from here on a signal interrupts at once
            signal.signal(signal.SIGINT, signal.default_int_handler)
            signal.signal(signal.SIGTERM, raise_interrupt)
    if stop is not None and stop.is_set():
        code = ExitCode.INTERRUPTED
    if code == ExitCode.INTERRUPTED:
        print(f"{PROG}: interrupted; the node was stopped and {plan.out / 'bag'} closed", file=sys.stderr)
    if code is not None:
        return code
    print(f"{PROG}: fed {fed.ticks} ticks ({fed.messages} messages) in {fed.wall_s:.2f} s; "
          f"outputs recorded to {plan.out / 'bag'}", flush=True)
    for note in fed.notes:
        print(f"{PROG}: note: {note}", flush=True)
    code, report = compare(plan, fed)
    print(report, flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
