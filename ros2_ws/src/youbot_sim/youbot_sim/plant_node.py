"""plant_node: the kinematic plant (arm, wheels, gripper, cube). It owns simulated time.

Each tick it publishes, stamped t_k: ``/clock``, ``joint_states``, ``ground_truth/odom``
and ``cube/pose``. Commands arrive as ``arm/command`` (the arm's joint velocities and the fingers'
position targets in one JointState) and ``cmd_vel`` (a TwistStamped, turned back into wheel speeds
by the mecanum inverse kinematics u = H(0)·V_b), both stamped t_k by the controller step they come
from: the plant pairs them by stamp, never by arrival order. With ``link.cmd_vel_stamped: false``
(a plain Twist, for old consumers) a twist has no stamp and pairs with the next arm command in
arrival order, as the controller publishes them. The node is a message shell around a youbot_core.plant_session.PlantSession:
the world advances by PlantSession.advance (NextState through youbot_core.servo, then the gripper
and the cube), and /plant/result is PlantSession.result, the code ``youbot-sim`` and the batch
sweep run too.

Modes:
- lockstep (default): no wall-clock timer. The plant advances to t_{k+1} only when the
  command stamped t_k has arrived, so the run is deterministic by construction.
- realtime: a steady wall timer ticks at 100·k Hz and holds the latest command
  (zero-order hold); a command older than ``command_timeout_s`` is replaced by zero, and one
  older than ``command_loss_safe_stop_s`` (a lost link) latches a safe stop.
  Stamps are then wall time on the nominal schedule, t_k = t_0 + k·dt, so the
  recorder's receive times show each hop's latency and every deadline miss.

Deadlines (realtime; youbot_core.deadlines, counted in the node, summarised on its /diagnostics at
least once a second and at the end, and in ``result_file`` under ``deadlines``):
- ``tick_start``: each tick's start against its slot on the timer's schedule (steady clock, slots
  dt apart from the start): a miss when later than ``late_threshold_periods`` periods (0.5: the
  period before it then exceeds 1.5 periods, B5's miss). A tick later than a whole period lets the
  timer skip the slots it overran, as rcl's timers do (no tick is run twice): those are counted as
  ``skipped_periods``, and the graph's sim time falls behind wall time by as many periods.
- ``command``: whether the controller's command for tick k (stamped t_k) arrived before tick k+1
  started (a miss when not), and for those that did, its arrival after tick k's start (the round
  trip plant -> odometry -> controller -> plant; threshold one period).

Fault injection (``plant_faults.*``, all off by default; see youbot_core.plant_faults): wheel
slip (the encoders report the commanded wheel turning, the chassis moves less, so
odometry drifts from ``ground_truth/odom``), Gaussian joint-velocity noise, and dropped
joint states. Drops are realtime-only: lockstep waits for the state of every tick, so
the plant refuses to start with ``state_drop_rate > 0`` in lockstep. A dropped state is
lost at the source (never published) on a best-effort link (``link.joint_states_best_effort``,
set by the launcher on every node of the link), and counted in
``/diagnostics`` (kind ``state_dropped``) and in the result. Every draw comes from one
generator seeded by ``plant_faults.seed``, so a faulty lockstep run repeats exactly.

Commands: one with NaN or inf, or with a joint missing, is ignored (the plant holds) and counted
(kind ``bad_command``), and so, only if ``absurd_factor`` is set (> 1), is one beyond that multiple of
its speed limits. By default a finite speed beyond its limit is not refused: the step clips it, exactly as
``youbot-sim`` does (kind ``speed_saturation``, at its start and end). An aggressive law on a large error
asks for many times the limits at first (Kp = 10 from a start far off: more than 10x, in
tests/youbot_bringup/test_inprocess.py), and refusing that would make the graph part from the batch it must equal.

Safe stop (the session's latch): after ``safe_stop_bad_commands`` ignored commands, after
``command_loss_safe_stop_s`` without a command (realtime: a lost link), or when the gripper closes on nothing (a missed grasp: the cube is not where the robot thinks), the plant
holds (zero speeds, brakes on, no noise) for the rest of the run and says why in an ERROR
diagnostic (kind ``safe_stop``). A task that ends unsuccessful gets an ERROR diagnostic too
(kind ``task_failed``).

Hooks for a layer on top (the workcell's plant, in ``youbot_cell``, fills them; this module knows
nothing of it): :meth:`PlantNode.task_as_run` (the task the plant runs), :meth:`PlantNode.run_config`
(what ``/task/config`` says), :meth:`PlantNode.tick_inputs_ready` and :meth:`PlantNode.take_tick_inputs`
(inputs a tick needs besides its commands), :meth:`PlantNode.run_end` (why the run ends at this
tick), :meth:`PlantNode.hold` (the plant hold: the command the tick applies) and
:meth:`PlantNode.final_result`.

Lockstep waits: when tick k has waited ``LOCKSTEP_WAIT_REPORT_S`` of wall time, the plant logs
what it still waits for (the commands stamped t_k, and any input a layer's hook waits for), once
per stalled tick, in its log only: a wall-clock event has no place in a deterministic bag.

Start: once the plan has arrived (it fixes the task length) and at least
``min_subscribers`` subscribers listen on joint_states — or on a ``plant/start`` call
when ``autostart`` is false. It does not start when another publisher of its /joint_states or
/clock is on the domain (a second graph, whose messages would mix with this run's): on autostart it
logs why and exits with code 2; a ``plant/start`` call is answered with the reason. One that joins
while it runs gets an ERROR diagnostic (kind ``another_graph``) and a line in the log. At the end it publishes ``plant/result`` (JSON), writes it
to ``result_file`` if set, and stops.
"""

from __future__ import annotations

import json
import sys
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from youbot_core import servo
from youbot_core.cli_args import ExitCode
from youbot_core.deadlines import DeadlineCounter
from youbot_core.control import ControlConfig
from youbot_core.declared_params import param
from youbot_core.errors import ConfigError, InputError
from youbot_core.mecanum import wheel_speeds
from youbot_core.model import CONTROLS_LEN
from youbot_core.plant_faults import PlantFaults
from youbot_core.plant_session import PlantSession
from youbot_core.robot_plant import PlantConfig
from youbot_core.sim_config import SimConfig
from youbot_core.task import Task
from youbot_core.trajectory import TrajectoryOptions, servo_period
from youbot_mujoco.plant import plant_session
from youbot_ros import qos, topics
from youbot_ros.convert import (
    ns_to_time,
    odometry_fields,
    parse_arm_command,
    parse_cmd_vel,
    pose_stamped_fields,
    robot_joint_fields,
    tick_example,
    tick_to_ns,
)
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.main import run_node
from youbot_ros.raw_cdr import RawPublisher, RawReader, Sample
from youbot_ros.node_params import declare_groups


#: Wall time a lockstep tick may wait for its inputs before the plant logs what is missing, s.
LOCKSTEP_WAIT_REPORT_S = 5.0
#: Halves of a command (an arm command or a twist whose other half has not come) kept at most.
MAX_UNPAIRED = 100


@dataclass(frozen=True)
class PlantNodeConfig:
    """Parameters only the plant node has."""

    realtime: bool = param(False, "tick on a wall timer at 100*k Hz (zero-order hold) instead of lockstep")
    autostart: bool = param(True, "start once the plan and min_subscribers are there; else wait for plant/start")
    min_subscribers: int = param(0, "joint_states subscribers to wait for before the first tick", ge=0)
    command_timeout_s: float = param(0.05, "realtime: hold (zero speeds) when the newest command is older, s", gt=0.0)
    command_loss_safe_stop_s: float = param(
        1.0, "realtime: latch a safe stop when the newest command is older (a link lost, not a late command), s",
        gt=0.0)
    absurd_factor: float = param(
        0.0, "opt-in guard against a broken controller: ignore a command beyond this multiple of its speed limit "
        "(> 1); 0 (default): never, the step clips it as youbot-sim does", ge=0.0)
    safe_stop_bad_commands: int = param(10, "latch a safe stop (hold for good) after this many ignored commands", ge=1)
    result_file: str = param("", "write the final result JSON here when the task ends (empty: don't)")
    late_threshold_periods: float = param(
        0.5, "realtime: a tick starting more than this many periods after its slot is a deadline miss", gt=0.0)

    def __post_init__(self) -> None:
        if 0.0 < self.absurd_factor <= 1.0:
            raise ConfigError(f"parameter 'plant_node.absurd_factor' = {self.absurd_factor} must be 0 (off) or > 1: "
                              "a command at its speed limit is no fault")


GROUPS = {"task": Task, "trajectory": TrajectoryOptions, "control": ControlConfig, "plant": PlantConfig,
          "plant_node": PlantNodeConfig, "plant_faults": PlantFaults, "link": qos.LinkConfig}


class PlantNode(Node):
    """Messages -> PlantSession -> messages; owns /clock."""

    #: The parameter groups it declares (a layer's node adds its own).
    GROUPS: dict[str, type] = GROUPS

    def __init__(self, **node_kwargs) -> None:
        super().__init__("plant_node", **node_kwargs)
        cfg = self.cfg = declare_groups(self, self.GROUPS)
        self.plant: PlantConfig = cfg["plant"]
        self.opts: PlantNodeConfig = cfg["plant_node"]
        self.faults: PlantFaults = cfg["plant_faults"]
        if self.faults.state_drop_rate > 0.0 and not self.opts.realtime:
            raise ConfigError(
                f"parameter 'plant_faults.state_drop_rate' = {self.faults.state_drop_rate!r} needs "
                "plant_node.realtime: true (lockstep waits for every state; it must be 0 in lockstep)")
        # Every refusal comes before the first publisher of the graph's topics: a node that raises here
        # leaves nothing on the domain (another plant would take a lingering /clock for a second graph).
        link: qos.LinkConfig = cfg["link"]
        if link.joint_states_best_effort and not self.opts.realtime:
            raise ConfigError("parameter 'link.joint_states_best_effort' = True needs plant_node.realtime: true "
                              "(lockstep waits for every state; a lossy link would stall it)")
        self.k = cfg["control"].k
        self.dt = servo_period(self.k)
        self.task: Task = self.task_as_run()
        # plant.engine picks the session: the kinematic NextState or MuJoCo (youbot_mujoco.plant).
        self.session: PlantSession = plant_session(self.task, self.plant, self.dt, faults=self.faults,
                                                   safe_stop_bad_commands=self.opts.safe_stop_bad_commands)
        servo.backend()  # load the compiled kernel now, not on the first tick
        self.tick = -1  # not started
        self.t0_ns = 0  # stamp of tick 0: 0 in lockstep, the wall time of the start in realtime
        self.n_ticks: int | None = None
        self.finished = False
        self.result: dict | None = None
        # Commands of one controller step, by stamp (ns), until both halves are in; a plain Twist (no
        # stamp, link.cmd_vel_stamped false) queues for the next arm command instead.
        self.stamped = link.cmd_vel_stamped
        self.arms: dict[int, Sample] = {}
        self.twists: dict[int, Sample] = {}
        self.twist_q: deque[Sample] = deque()
        self.latest: tuple[int, np.ndarray, float] | None = None  # realtime: (receipt tick, controls, gripper)
        self.pending: tuple[int, np.ndarray, float] | None = None  # lockstep: (stamp, controls, gripper) of t_k
        self.diag = NodeDiagnostics(self)
        # Raw CDR on the tick's path (youbot_ros.raw_cdr): templates of the messages as the builders make them.
        self.clock_pub = RawPublisher(self, topics.CLOCK, tick_example(topics.CLOCK))
        self.js_pub = RawPublisher(self, topics.JOINT_STATES, tick_example(topics.JOINT_STATES), qos.joint_states_qos(link))
        self.truth_pub = RawPublisher(self, topics.GROUND_TRUTH, tick_example(topics.GROUND_TRUTH))
        self.cube_pub = RawPublisher(self, topics.CUBE_POSE, tick_example(topics.CUBE_POSE))
        self.result_pub = self.create_publisher(String, topics.PLANT_RESULT, qos.LATCHED)
        self.config_pub = self.create_publisher(String, topics.TASK_CONFIG, qos.LATCHED)
        self.config_pub.publish(String(data=json.dumps(self.run_config())))
        self.create_subscription(JointTrajectory, topics.PLAN, self.on_plan, qos.LATCHED)
        self.arm_in = RawReader(self, topics.ARM_COMMAND, tick_example(topics.ARM_COMMAND), self.on_arm,
                                diagnostics=self.diag)
        self.twist_in = RawReader(self, topics.CMD_VEL, tick_example(topics.CMD_VEL, stamped=self.stamped),
                                  self.on_twist, diagnostics=self.diag)
        self.create_service(Trigger, topics.PLANT_START, self.on_start)
        self.wait_timer = self.create_timer(0.02, self.maybe_autostart, clock=RclClock(clock_type=ClockType.STEADY_TIME))
        self.rt_timer = None
        # Realtime deadlines (see the module): counted per tick, summarised on /diagnostics and in result_file.
        self.dt_ns = tick_to_ns(1, self.k)
        self.late = DeadlineCounter(self.opts.late_threshold_periods * self.dt_ns)
        self.command_deadline = DeadlineCounter(self.dt_ns)
        self.skipped = 0  # timer slots overrun without a tick
        self.due_ns = 0  # the steady-clock slot the next realtime tick serves
        self.tick_start_ns = 0  # the steady-clock start of the current tick
        self.commanded_tick = -1  # the newest tick whose command arrived while it was the current one

    # --- the hooks a layer on top fills ------------------------------------------------------
    def task_as_run(self) -> Task:
        """The task the plant runs (from :attr:`cfg`, the declared groups): here the params file's."""
        return self.cfg["task"]

    def run_config(self) -> dict:
        """What ``/task/config`` carries: the flat parameters as the plant runs them."""
        cfg = self.cfg
        return SimConfig(task=self.task, trajectory=cfg["trajectory"], control=cfg["control"],
                         plant=self.plant).to_flat()

    def tick_inputs_ready(self) -> bool:
        """Lockstep: whether tick k's inputs besides its commands are in (here there are none)."""
        return True

    def take_tick_inputs(self) -> None:
        """Tick k is about to advance on its inputs besides the commands: take them (realtime: the newest)."""

    def missing_tick_inputs(self) -> list[str]:
        """What :meth:`tick_inputs_ready` still waits for, by topic (for the lockstep wait report)."""
        return []

    def run_end(self) -> str | None:
        """Why the run ends at tick k (it does not advance), or None: here once the plan's last tick is reached."""
        return "done" if self.n_ticks is not None and self.tick >= self.n_ticks - 1 else None

    def hold(self, controls: np.ndarray, gripper: float) -> tuple[np.ndarray, float]:
        """The plant hold: the (controls, gripper) tick k applies for its command (here the command itself)."""
        return controls, gripper

    def final_result(self, ended: str) -> dict:
        """``/plant/result`` of a run that ended for ``ended`` (:meth:`run_end`'s reason): here the session's."""
        return self.session.result(rejected_inputs=self.diag.counts)

    def unfinished_note(self, ended: str) -> str:
        """What the ``task_failed`` diagnostic adds about how the run ended ('' here)."""
        return ""

    # --- start ----------------------------------------------------------------------------
    def on_plan(self, msg: JointTrajectory) -> None:
        self.n_ticks = len(msg.points)

    def ready(self) -> str | None:
        """Why the plant cannot start yet, or None."""
        if self.n_ticks is None:
            return "no plan received yet"
        if self.count_subscribers(self.js_pub.topic_name) < self.opts.min_subscribers:
            return f"waiting for {self.opts.min_subscribers} joint_states subscribers"
        return None

    def another_graph(self) -> str | None:
        """Why this domain already carries another graph (a second publisher of the plant's own
        /joint_states or /clock: another plant, or a bag played with its clock), or None."""
        others = [topic for topic in (self.js_pub.topic_name, self.clock_pub.topic_name)
                  if self.count_publishers(topic) > 1]
        if not others:
            return None
        return (f"another publisher of {' and '.join(others)} is on ROS_DOMAIN_ID "
                f"{self.context.get_domain_id()} (a second graph, or a bag played with its clock): its messages "
                "would mix with this run's; stop it, or run this graph on another ROS_DOMAIN_ID")

    def maybe_autostart(self) -> None:
        if self.tick < 0 and self.opts.autostart and self.ready() is None:
            if (why := self.another_graph()) is not None:
                return self.refuse(why)
            self.begin()

    def refuse(self, why: str) -> None:
        """Do not start: say why, and end the node with exit code 2 (``youbot_ros.main.run_node``)."""
        self.wait_timer.cancel()
        self.get_logger().error(f"refusing to start: {why}")
        self.exit_code = ExitCode.BAD_INPUT
        self.finished = True

    def on_start(self, _req: Trigger.Request, resp: Trigger.Response) -> Trigger.Response:
        reason = "already running" if self.tick >= 0 else (self.ready() or self.another_graph())
        resp.success = reason is None
        resp.message = reason or "started"
        if reason is None:
            self.begin()
        return resp

    def begin(self) -> None:
        self.wait_timer.cancel()
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        if self.opts.realtime:
            # The timer's slots and the stamps t_0 + k·dt start together: the timer first, then tick 0.
            self.t0_ns = self.get_clock().now().nanoseconds
            self.tick_start_ns = time.monotonic_ns()
            self.due_ns = self.tick_start_ns + self.dt_ns
            self.rt_timer = self.create_timer(self.dt, self.on_realtime_tick, clock=steady)
            self.diag.track("tick_start", self.late, "tick start against its slot on the schedule",
                            extra=lambda: {"skipped_periods": self.skipped})
            self.diag.track("command", self.command_deadline, "command of tick k in before tick k+1")
        self.wall_start = time.monotonic()
        self.tick = 0
        self.publish_state()
        self.waited = (self.tick, time.monotonic(), False)  # lockstep: (tick, since, reported)
        self.mixed = False
        self.watch_timer = self.create_timer(1.0, self.watch, clock=steady)

    def watch(self) -> None:
        """Once a second of wall time: say once if another graph joined the domain (its messages may
        mix with this run's: an ERROR diagnostic and the log), and in lockstep report a stalled tick."""
        if self.finished:
            return self.watch_timer.cancel()
        if not self.mixed and (why := self.another_graph()) is not None:
            self.mixed = True
            self.get_logger().error(f"while running: {why}")
            self.diag.set(self.stamp(), "another_graph", DiagnosticStatus.ERROR, why)
        if not self.opts.realtime:
            self.report_lockstep_wait()

    def report_lockstep_wait(self) -> None:
        """Lockstep: log once what a tick that has waited LOCKSTEP_WAIT_REPORT_S still lacks."""
        tick, since, reported = self.waited
        now = time.monotonic()
        if tick != self.tick:
            self.waited = (self.tick, now, False)
        elif not reported and now - since >= LOCKSTEP_WAIT_REPORT_S:
            self.get_logger().warning(f"lockstep: tick {self.tick} (t = {self.stamp_ns() * 1e-9:.3f} s) has waited "
                                      f"{now - since:.0f} s for {', '.join(self.missing_inputs())}")
            self.waited = (tick, since, True)

    def missing_inputs(self) -> list[str]:
        """What tick k still lacks, by topic (the half of tick k's command that has not come)."""
        missing = []
        if self.pending is None or self.pending[0] != self.stamp_ns():
            now = self.stamp_ns()
            have_twist = now in self.twists if self.stamped else bool(self.twist_q)
            missing += [f"{topic} of t_k" for topic, there in ((topics.ARM_COMMAND, now in self.arms),
                                                               (topics.CMD_VEL, have_twist)) if not there]
        missing += self.missing_tick_inputs()
        return missing or ["nothing (its inputs are in; it is not being scheduled)"]

    # --- commands ------------------------------------------------------------------------
    def on_arm(self, msg: Sample) -> None:
        ns = msg.stamp_ns
        if self.stamped:
            self.arms[ns] = msg
            self.pair(ns)
        elif self.twist_q:  # the plain twist of this step came first, as the controller sends it
            self.take_command(ns, msg, self.twist_q.popleft())
        else:
            self.arms[ns] = msg  # its twist is late: the next twist pairs with the oldest waiting arm command
            self.prune(self.arms)

    def on_twist(self, msg: Sample) -> None:
        if self.stamped:
            ns = msg.stamp_ns
            self.twists[ns] = msg
            self.pair(ns)
        elif self.arms:
            ns = min(self.arms)
            self.take_command(ns, self.arms.pop(ns), msg)
        else:
            self.twist_q.append(msg)
            while len(self.twist_q) > MAX_UNPAIRED:
                self.twist_q.popleft()

    def pair(self, ns: int) -> None:
        """Stamped commands: once both halves of stamp ``ns`` are in, take them; a half older than ``ns``
        whose other half never came (realtime: a lost message) is dropped."""
        if ns not in self.arms or ns not in self.twists:
            self.prune(self.arms)
            self.prune(self.twists)
            return
        arm, twist = self.arms.pop(ns), self.twists.pop(ns)
        for halves in (self.arms, self.twists):
            for old in [t for t in halves if t < ns]:
                del halves[old]
        self.take_command(ns, arm, twist)

    @staticmethod
    def prune(halves: dict) -> None:
        while len(halves) > MAX_UNPAIRED:
            del halves[min(halves)]

    def take_command(self, ns: int, arm: Sample, twist: Sample) -> None:
        """One controller step's command, stamped ``ns``: realtime holds it, lockstep steps on the one of t_k."""
        controls, gripper = self.decode(arm, twist)
        if self.opts.realtime:
            self.latest = (self.tick, controls, gripper)
            if ns == self.stamp_ns() and self.commanded_tick != self.tick and not self.finished:  # in time
                self.commanded_tick = self.tick
                self.command_deadline.add(time.monotonic_ns() - self.tick_start_ns)
        elif self.tick >= 0 and not self.finished and ns == self.stamp_ns():
            self.pending = (ns, controls, gripper)
            self.try_advance()

    def decode(self, arm: Sample, twist: Sample) -> tuple[np.ndarray, float]:
        """(controls in NextState order, gripper) from one command; zeros if it is bad. An arm command
        without the fingers leaves the gripper as it is."""
        try:
            arm_speeds, gripper = parse_arm_command(arm)
            gripper = self.session.state.gripper if gripper is None else gripper
            wheels = wheel_speeds(parse_cmd_vel(twist))
            controls = np.concatenate([arm_speeds, wheels])  # beyond a limit: clipped in the step, as youbot-sim does
            factor = self.opts.absurd_factor
            if factor and np.any(np.abs(controls) > factor * self.plant.max_speed):
                raise InputError(f"command beyond plant_node.absurd_factor = {factor:g}x the speed limits: "
                                 f"{controls.round(3).tolist()}")
        except InputError as exc:
            self.diag.reject(arm.stamp_ns, f"command ignored, holding: {exc}", kind="bad_command")
            self.report_safe_stop(self.session.bad_command())
            return np.zeros(CONTROLS_LEN), self.session.state.gripper
        if self.session.holding:
            return np.zeros(CONTROLS_LEN), self.session.state.gripper
        return controls, gripper

    def report_safe_stop(self, why: str | None) -> None:
        """Say once, in the log and an ERROR diagnostic, that the session latched a safe stop (``why``)."""
        if why is not None:
            self.get_logger().error(f"safe stop: {why}; holding until the end of the run")
            self.diag.set(self.stamp(), "safe_stop", DiagnosticStatus.ERROR, f"safe stop: {why}; holding")

    def try_advance(self) -> None:
        """Lockstep: advance tick k once its command and its other inputs are in; end the run when it is over."""
        if self.tick < 0 or self.finished or self.opts.realtime or not self.tick_inputs_ready():
            return
        if (ended := self.run_end()) is not None:
            return self.finish(ended)
        if self.pending is None or self.pending[0] != self.stamp_ns():
            return
        _, controls, gripper = self.pending
        self.pending = None
        self.take_tick_inputs()
        self.advance(*self.hold(controls, gripper))

    def on_realtime_tick(self) -> None:
        if self.finished:
            return
        self.count_deadlines(time.monotonic_ns())
        fresh = self.latest is not None and (self.tick - self.latest[0]) * self.dt <= self.opts.command_timeout_s
        if fresh:
            controls, gripper = self.latest[1], self.latest[2]
            self.diag.recovered(self.stamp(), "timeout", "commands fresh again")
        else:
            controls, gripper = np.zeros(CONTROLS_LEN), self.session.state.gripper
            if self.latest is not None:
                age = self.tick - self.latest[0]
                self.diag.reject(self.stamp(), "command timeout: holding", kind="timeout", ticks_since_command=age)
                self.check_command_loss(age)
        self.take_tick_inputs()
        if (ended := self.run_end()) is not None:
            return self.finish(ended)
        self.advance(*self.hold(controls, gripper))

    def count_deadlines(self, now_ns: int) -> None:
        """Realtime, at a tick's start (steady clock, ns): its lateness against its slot, the slots the timer
        skipped, and whether the previous tick's command came in time."""
        late = now_ns - self.due_ns
        skipped = late // self.dt_ns if late >= self.dt_ns else 0
        self.late.add(late)
        self.skipped += skipped
        self.due_ns += (1 + skipped) * self.dt_ns
        self.tick_start_ns = now_ns
        if self.commanded_tick != self.tick:
            self.command_deadline.add_missing()

    def deadlines(self) -> dict:
        """The realtime deadline summaries (each a dict of the /diagnostics values), for ``result_file``."""
        return {"tick_start": {**self.late.summary(), "skipped_periods": str(self.skipped)},
                "command": self.command_deadline.summary()}

    def check_command_loss(self, ticks: int) -> None:
        """Latch a safe stop once no command came for more than ``command_loss_safe_stop_s``.

        Resuming would chase a reference that ran on without the robot, at the speed limits and
        towards a grasp the catch-up may miss, so a loss this long ends the run's motion.
        """
        if ticks * self.dt > self.opts.command_loss_safe_stop_s:
            self.report_safe_stop(self.session.latch_safe_stop(
                f"commands lost: none for {ticks} ticks ({ticks * self.dt:.2f} s, more than "
                f"plant_node.command_loss_safe_stop_s = {self.opts.command_loss_safe_stop_s:g} s)"))

    # --- the world ------------------------------------------------------------------------
    def advance(self, controls: np.ndarray, gripper: float) -> None:
        tick = self.session.advance(controls, gripper)
        self.tick += 1
        self.report_safe_stop(tick.safe_stop)
        if tick.saturated or "speed_saturation" in self.diag:  # from the first clip on: its start and its end
            self.diag.set(self.stamp(), "speed_saturation", DiagnosticStatus.OK,
                          "speed saturation" if tick.saturated else "no speed saturated",
                          tally={"count": self.session.saturations}, saturated=bool(tick.saturated))
        self.publish_state()
        self.try_advance()  # lockstep: the run may be over at the new tick, or its inputs already in

    def stamp_ns(self) -> int:
        """The stamp of the current tick, ns."""
        return self.t0_ns + tick_to_ns(self.tick, self.k)

    def previous_stamp_ns(self) -> int | None:
        """The stamp of the tick before the current one, ns (None at tick 0)."""
        return self.t0_ns + tick_to_ns(self.tick - 1, self.k) if self.tick > 0 else None

    def stamp(self) -> Time:
        """The stamp of the current tick."""
        return ns_to_time(self.stamp_ns())

    def publish_state(self) -> None:
        stamp = self.stamp_ns()
        world = self.session.state
        if self.tick > 0 and self.session.state_dropped():
            self.diag.reject(stamp, "fault injection: joint state dropped", kind="state_dropped")
        else:
            self.js_pub.publish(stamp, **robot_joint_fields(self.session.encoders, self.session.joint_speeds,
                                                            world.gripper))
        chassis_twist = np.zeros(3)  # ground truth carries the pose; odometry computes twists
        self.truth_pub.publish(stamp, **odometry_fields(world.config[:3], chassis_twist))
        self.cube_pub.publish(stamp, **pose_stamped_fields(world.cube.pose))
        self.clock_pub.publish(stamp)
        self.diag.tick(stamp)

    def finish(self, ended: str) -> None:
        """End the run; ``ended``: why (:meth:`run_end`'s reason)."""
        self.result = self.final_result(ended)
        if not self.result["success"]:
            self.diag.set(self.stamp(), "task_failed", DiagnosticStatus.ERROR,
                          f"task failed: cube {self.result['cube_goal_position_error_m'] * 1000:.1f} mm / "
                          f"{self.result['cube_goal_yaw_error_rad']:.3f} rad from its goal, "
                          f"grasped={self.result['grasped']}{self.unfinished_note(ended)}")
        text = json.dumps(self.result)
        self.result_pub.publish(String(data=text))
        if self.opts.result_file:
            # Wall time stays out of the published result, which must be identical run to run.
            timed = {**self.result, "wall_time_s": round(time.monotonic() - self.wall_start, 6),
                     **({"deadlines": self.deadlines()} if self.opts.realtime else {})}
            Path(self.opts.result_file).write_text(json.dumps(timed) + "\n", encoding="utf-8")
        if self.rt_timer is not None:
            self.rt_timer.cancel()
        self.get_logger().info(f"task done: {text}")
        self.finished = True


def main(args: list[str] | None = None) -> int:
    return run_node(PlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
