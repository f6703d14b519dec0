"""``lift_node``: the ROS 2 shell around the pure lift emulator. Messages in, dataclasses through, messages out.

Scan timing: with ``scan_source: clock`` (the lockstep graph, ``use_sim_time:=true``) the node
runs exactly one PLC scan per received ``/clock`` message, with dt taken from consecutive clock
values in integer nanoseconds, so its output depends only on the clock sequence.
``scan_source: timer`` scans on a wall-rate (steady clock) timer of ``scan_dt_s``, for hardware or
real-time runs.

Operator commands come from the services (hold-to-run through :mod:`lift_hydraulics.hold_to_run`,
the arbiter the scenario runner uses too: a raise/lower call holds for ``hold_to_run_window_s`` of
scan time; raise while lower is held, or the reverse, is refused and stops the lift) and, if
``auto_sequence`` is true, from the automatic sequence of :mod:`lift_hydraulics.sequence`. A
service command hands control to the operator: the automatic sequence stops for good.

Publishing (all stamps integer ns from the scan's clock):

* ``lift/{y1,yn1,y2,yn2,pump,b2,a1}`` and ``lift/state`` on change only, with the registry's
  latched QoS: a late subscriber gets the current value. They change a few times per cycle, and
  the state and the coils are what an operator panel or the recorder needs; no heartbeat, because
  a latched topic already tells a late joiner the current value and the diagnostics carry the
  node's liveness at 1 Hz.
* ``lift/joint_states`` and ``lift/pressures`` at most every ``STATE_PERIOD_NS`` (10 Hz of scan
  time) while anything in them changes, at once when the motion starts or stops or the interlock
  state changes, and once a second when nothing changes. Raising is a straight line at constant
  speed, so 10 Hz draws it exactly; the edges put the start and stop of every motion on the
  timeline; the 1 Hz sample keeps the plot running through idle spells.
* ``diagnostics`` at 1 Hz of scan time, and at once when the level, the message, the latched
  fault, the last refusal or the automatic sequence's phase changes (as diagnostic_updater does
  with level and message). A refusal is a WARN message for one scan, so each refusal is published.

In a workcell (:meth:`LiftNode.cell_link`, the hook of the lift's motion permission, which the cell's variant
``youbot_cell.cell_lift_node`` fills from ``cell.*``; :mod:`lift_hydraulics.cell_link`) the node also reads
``cell/status`` and publishes ``lift/cell_io`` every scan. Each scan at t_k acts on the status of
t_{k−1}: in lockstep it waits for it (so the run equals the batch cell), in realtime it takes the
newest. Without robot clear a raise, lower or release is refused (a service call gets the reason)
and a motion under way stops; the automatic sequence waits for robot clear, holds at
``cell.working_height_m`` until the robot's work is done, and the cell's E-stop and reset are the
lift's too.

Faults are injected through the ``inject_faults`` parameter (comma-separated names, settable
at runtime) or the ``lift/fault`` SetBool service, which sets (true) or clears (false) the
fault named by the ``fault_name`` parameter and updates ``inject_faults`` to match.
"""

from __future__ import annotations

import sys
from collections import deque
from dataclasses import dataclass
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from lift_hydraulics import design, hold_to_run, interlock
from lift_hydraulics.cell_link import GUARDED, LIFT_MODES, CellLink, ground_truth_values, in_cell
from lift_hydraulics.emulator import ScanRecord
from lift_hydraulics.interlock import STOPPED, Command, InterlockConfig, Mode, seconds_to_ns
from lift_hydraulics.lift_faults import Fault, fault_names, parse_fault_list
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.lift_scan import SEQUENCE_OVER, LiftScan
from lift_hydraulics.sequence import Phase, SequenceState
from youbot_core.declared_params import fields_of
from youbot_ros import qos, topics
from youbot_ros.convert import command_joint_state, ns_to_time, time_to_ns
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups, install_validator
from youbot_ros.previous_tick import PreviousTick

JOINT_NAME = "lift_cylinder"
STATE_PERIOD_NS = 100_000_000  #: joint states and pressures at most every 0.1 s of scan time while changing
IDLE_PERIOD_NS = 1_000_000_000  #: ... and once a second when nothing changes; diagnostics likewise
#: The four clamp jaws, moving together: travel from open toward the workpiece (m); youbot_description's lift URDF.
CLAMP_JOINT_NAME = "lift_clamp"


@dataclass
class _Published:
    """What was last published, to publish on change."""

    signals: dict[str, bool | str]
    state_ns: int | None = None  # last joint state / pressures
    state_values: tuple[float, ...] = ()
    moving: bool = False
    diag_ns: int | None = None
    diag_key: tuple = ()


class LiftNode(Node):
    """The lift emulator as a ROS node: services and ``/clock`` in, coils, switches and diagnostics out."""

    #: The parameter groups it declares: flat names (load_kg, ...); the cell's variant adds ``cell.*``.
    GROUPS: dict[str, type] = {"": LiftParams}

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("lift_node", **node_kwargs)
        groups = declare_groups(self, self.GROUPS)
        #: In a cell, the working height the cell holds the lift at (m); None: the lift alone.
        self._linked_height_m: float | None = self.cell_link(groups)
        self._linked = self._linked_height_m is not None
        self._params: LiftParams = self._in_cell(groups[""])
        self._faults: frozenset[Fault] = parse_fault_list(self._params.inject_faults)
        self._lift = LiftScan.at_rest(self._params)  # the machine, the sequence and the last scan's record
        self._clamp = (0.0, 0.0)  #: lift_clamp position (m) and speed (m/s) of the last scan
        self._queued: deque[tuple[Command, str | None]] = deque()
        self._hold = hold_to_run.HoldToRun()
        self._estop = False
        self._estop_pressed = False  # a press since the last scan: the button latches, a release before it is no undo
        self._prev_clock_ns: int | None = None
        self._now_ns = 0
        self._last_refusal = ""
        self.scans = 0  #: scans run so far
        self._sent = _Published(signals={})
        #: Messages published per lift topic, by registry path (the recorder must record as many).
        self.published: dict[str, int] = {}
        self.published_diagnostics = 0
        self._path_of: dict[int, str] = {}

        def pub(msg_type: type, name: str):
            publisher = self.create_publisher(msg_type, name, qos.profile(topics.spec(name).qos))
            self._path_of[id(publisher)] = topics.spec(name).path
            self.published[topics.spec(name).path] = 0
            return publisher

        # Every signal stamped with its scan's t_k: a JointState of named values (topics.LIFT_TOPICS).
        self._signal_pubs = {name: pub(JointState, topic) for name, topic in topics.LIFT_SIGNAL_TOPICS.items()}
        self._state_pub = pub(JointState, topics.LIFT_STATE)
        self._joint_pub = pub(JointState, topics.LIFT_JOINT_STATES)
        self._pressure_pub = pub(JointState, topics.LIFT_PRESSURES)
        self._diag_pub = self.create_publisher(
            DiagnosticArray, topics.DIAGNOSTICS, qos.profile(topics.spec(topics.DIAGNOSTICS).qos)
        )

        self.create_service(SetBool, topics.LIFT_CLAMP, self._on_clamp)
        self.create_service(Trigger, topics.LIFT_RAISE, lambda req, res: self._respond(Command.RAISE, res))
        self.create_service(Trigger, topics.LIFT_LOWER, lambda req, res: self._respond(Command.LOWER, res))
        self.create_service(Trigger, topics.LIFT_STOP, lambda req, res: self._respond(Command.STOP, res))
        self.create_service(Trigger, topics.LIFT_RESET, lambda req, res: self._respond(Command.RESET, res))
        self.create_service(SetBool, topics.LIFT_ESTOP, self._on_estop)
        self.create_service(SetBool, topics.LIFT_FAULT, self._on_fault)
        # scan_source picks a subscription or a timer in __init__, so it is fixed at start-up.
        install_validator(self, {"": LiftParams}, set(fields_of(LiftParams)) - {"scan_source"}, self._apply)

        #: In a cell: the cell/status each scan acts on (the previous tick's), and the clocks waiting for it.
        self._link = CellLink()
        self._links: PreviousTick[CellLink] | None = None
        self._clocks: deque[int] = deque()
        if self._linked:
            # Lockstep (sim time) waits for the previous tick's status; realtime takes the newest.
            self._links = PreviousTick(wait=bool(self.get_parameter("use_sim_time").value), first=CellLink())
            self._cell_io_pub = pub(JointState, topics.LIFT_CELL_IO)
            self._truth_pub = pub(JointState, topics.LIFT_GROUND_TRUTH)
            self.create_subscription(JointState, topics.CELL_STATUS, self._on_cell_status, qos.STREAM)
        if self._params.scan_source == "clock":
            keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
            self.create_subscription(ClockMsg, topics.CLOCK, self._on_clock, keep_all)
        else:
            self.create_timer(self._params.scan_dt_s, self._on_timer, clock=Clock(clock_type=ClockType.STEADY_TIME))

    # --- parameters -----------------------------------------------------------------------------
    def cell_link(self, groups: dict[str, Any]) -> float | None:
        """The hook of the lift's motion permission: the working height (m) when a workcell links this lift
        (it then raises to it, moves and releases only with the cell's robot clear, and takes the cell's E-stop
        and reset), or None for the lift alone. ``groups``: the declared groups (:attr:`GROUPS`)."""
        return None

    def _in_cell(self, params: LiftParams) -> LiftParams:
        """In a cell the working height is the cell's (:meth:`cell_link`)."""
        return in_cell(params, self._linked_height_m) if self._linked_height_m is not None else params

    def _apply(self, _group: str, params: LiftParams) -> None:
        """A validated runtime parameter change: takes effect from the next scan."""
        params = self._in_cell(params)
        self._params = params
        self._lift.params, self._lift.config = params, InterlockConfig.from_params(params)
        self._faults = parse_fault_list(params.inject_faults)

    # --- operator services ----------------------------------------------------------------------
    def _respond(self, command: Command, response: Any) -> Any:
        last = self._lift.last
        inputs = interlock.Inputs(
            command=command,
            estop=self._estop,
            b2=last.b2 if last else False,
            a1=last.a1 if last else True,
            x1_m=last.x1_m if last else 0.0,
            p2_pa=last.p2_pa if last else 0.0,
            powered=Fault.POWER_LOSS not in self._faults,
            b1=last.b1 if last else False,
        )
        window = seconds_to_ns(self._params.hold_to_run_window_s)
        hold, issued, reason = hold_to_run.press(self._hold, command, now_ns=self._now_ns, window_ns=window)
        if reason is None and self._linked and command in GUARDED and not self._link.robot_clear:
            reason = f"{command.value} refused: the robot is not clear of the lift zone"
        if reason is None:
            reason = interlock.check_command(self._lift.emu.logic, command, inputs, self._lift.config)
        if reason is None or issued is Command.STOP:
            if self._lift.seq.phase not in SEQUENCE_OVER:
                self._lift.seq = SequenceState(Phase.ABORTED, self._lift.emu.t)  # the operator has taken over
            self._hold = hold
            if issued not in hold_to_run.HELD_COMMANDS:
                self._queued.append((issued, reason))  # a raise/lower conflict queues STOP with its refusal
        if reason is not None:
            self._last_refusal = reason
        response.success = reason is None
        if reason is not None:
            response.message = reason
        elif command in hold_to_run.HELD_COMMANDS:
            response.message = (
                f"{command.value} accepted: held for {self._params.hold_to_run_window_s:g} s; call again to continue"
            )
        else:
            response.message = f"{command.value} accepted"
        return response

    def _on_clamp(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        return self._respond(Command.CLAMP if request.data else Command.RELEASE, response)

    def _on_estop(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        self._estop = request.data
        if request.data:  # the E-stop overrides everything: what waited for the next scan is dropped
            self._estop_pressed = True
            self._queued.clear()
        self._hold = hold_to_run.HoldToRun()
        response.success = True
        response.message = "E-stop pressed" if request.data else "E-stop released; reset required"
        return response

    def _on_fault(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        name = self._params.fault_name
        faults = set(self._faults)
        (faults.add if request.data else faults.discard)(Fault(name))
        result = self.set_parameters([Parameter("inject_faults", value=",".join(fault_names(faults)))])[0]
        response.success = result.successful
        done = f"fault {name} {'injected' if request.data else 'cleared'}"
        response.message = done if result.successful else result.reason
        return response

    # --- scans ----------------------------------------------------------------------------------
    def _on_clock(self, msg: ClockMsg) -> None:
        t_ns = time_to_ns(msg.clock)
        last = self._clocks[-1] if self._clocks else self._prev_clock_ns
        if last is not None and t_ns <= last:
            self.get_logger().warning(f"/clock went from {last} ns to {t_ns} ns; scan skipped")
            return
        self._clocks.append(t_ns)
        self._scan_clocks()

    def _on_cell_status(self, msg: JointState) -> None:
        if self._links is None:  # subscribed only in a cell
            return
        why = self._links.take(
            msg, topics.CELL_STATUS_FIELDS, lambda values: CellLink.from_status(topics.CELL_STATUS_FIELDS, values)
        )
        if why is not None:
            self.get_logger().warning(f"cell/status dropped: {why}")
            return
        self._scan_clocks()

    def _scan_clocks(self) -> None:
        """Scan every queued clock whose cell status (of the previous tick) is there, in order."""
        while self._clocks:
            t_ns = self._clocks[0]
            if self._links is not None:
                link = self._links.get(self._prev_clock_ns)
                if link is None:
                    return  # lockstep: wait for the cell's status of the previous tick
                self._link = link
            self._clocks.popleft()
            prev = self._prev_clock_ns
            dt_ns = seconds_to_ns(self._params.scan_dt_s) if prev is None else t_ns - prev
            self._prev_clock_ns = t_ns
            self._scan(t_ns, dt_ns)

    def _on_timer(self) -> None:
        if self._links is not None:
            self._link = self._links.get(self._prev_clock_ns) or self._link
        self._prev_clock_ns = self.get_clock().now().nanoseconds
        self._scan(self._prev_clock_ns, seconds_to_ns(self._params.scan_dt_s))

    def _scan(self, t_ns: int, dt_ns: int) -> None:
        if not self.context.ok():
            return  # SIGTERM/SIGINT shut the context down; a timer or message still queued must not publish
        self._now_ns = t_ns
        t = t_ns * 1e-9
        refusal = None
        if self._queued:
            command, refusal = self._queued.popleft()
        else:
            command = hold_to_run.current(self._hold, t_ns)
        asked = command in GUARDED
        estop = self._estop or self._estop_pressed
        self._estop_pressed = False
        clamp_before = self._lift.emu.plant.clamp_travel  # the record is the plant at t, before this scan's motion
        record = self._lift.step(
            t,
            dt_ns * 1e-9,
            command,
            estop=estop,
            faults=self._faults,
            link=self._link if self._linked else None,
            refusal=refusal,
        )
        self._hold = hold_to_run.after_scan(self._hold, Mode(record.state))
        if record.refused:
            self._last_refusal = record.refused
        travel_m = self._params.clamp_travel_m
        clamp_speed = (
            (self._lift.emu.plant.clamp_travel - clamp_before) * travel_m / (dt_ns * 1e-9) if dt_ns > 0 else 0.0
        )
        self._clamp = (clamp_before * travel_m, clamp_speed)  # lift_clamp: jaw travel from open (m, m/s)
        try:
            if self._linked:
                values = self._lift.cell_io(asked)
                self._send(
                    self._cell_io_pub,
                    command_joint_state(ns_to_time(t_ns), topics.LIFT_CELL_IO_FIELDS, positions=values),
                )
                self._send(
                    self._truth_pub,
                    command_joint_state(
                        ns_to_time(t_ns), topics.LIFT_GROUND_TRUTH_FIELDS, positions=ground_truth_values(record)
                    ),
                )
            self._publish(record, t_ns)
        except Exception:
            if self.context.ok():
                raise
            return
        self.scans += 1

    # --- publishing -----------------------------------------------------------------------------
    def _send(self, publisher, msg) -> None:
        publisher.publish(msg)
        self.published[self._path_of[id(publisher)]] += 1

    def _publish(self, r: ScanRecord, t_ns: int) -> None:
        stamp = ns_to_time(t_ns)
        sent = self._sent
        for name, pub in self._signal_pubs.items():
            value = bool(getattr(r, name))
            if sent.signals.get(name) is not value:
                self._send(pub, command_joint_state(stamp, (name,), positions=(float(value),)))
                sent.signals[name] = value
        state_changed = sent.signals.get("state") != r.state
        if state_changed:
            self._send(
                self._state_pub,
                command_joint_state(stamp, (r.state,), positions=(float(LIFT_MODES.index(Mode(r.state))),)),
            )
            sent.signals["state"] = r.state
        joints = self._joints(r)
        pressures_pa = [r.lift_pressure_pa, r.clamp_pressure_pa, r.line_pressure_pa]
        values = (*(v for joint in joints for v in joint[1:]), *pressures_pa)
        moving = any(joint[2] != 0.0 for joint in joints)
        since = None if sent.state_ns is None else t_ns - sent.state_ns
        if (
            since is None
            or moving != sent.moving
            or state_changed
            or since >= IDLE_PERIOD_NS
            or (since >= STATE_PERIOD_NS and values != sent.state_values)
        ):
            names, positions, velocities, efforts = zip(*joints, strict=True)
            joint = JointState(
                name=list(names), position=list(positions), velocity=list(velocities), effort=list(efforts)
            )
            joint.header.stamp = stamp
            self._send(self._joint_pub, joint)
            self._send(
                self._pressure_pub, command_joint_state(stamp, topics.LIFT_PRESSURE_NAMES, positions=pressures_pa)
            )
            sent.state_ns, sent.state_values, sent.moving = t_ns, values, moving
        status = self._diagnostics(r)
        key = (status.level, status.message, r.fault, self._lift.seq.phase, self._last_refusal)
        if sent.diag_ns is None or key != sent.diag_key or t_ns - sent.diag_ns >= IDLE_PERIOD_NS:
            array = DiagnosticArray(status=[status])
            array.header.stamp = stamp
            self._diag_pub.publish(array)
            self.published_diagnostics += 1
            sent.diag_ns, sent.diag_key = t_ns, key

    def _joints(self, r: ScanRecord) -> list[tuple[str, float, float, float]]:
        """``lift/joint_states``, one (name, position, velocity, effort) per joint: a new joint is one more entry."""
        clamp_m, clamp_m_s = self._clamp
        return [
            (JOINT_NAME, r.position_m, r.velocity_m_s, r.lift_pressure_pa * self._params.main.piston_area_m2),
            (CLAMP_JOINT_NAME, clamp_m, clamp_m_s, r.clamp_pressure_pa * design.piston_area(self._params.clamp_bore_m)),
        ]

    def _diagnostics(self, r: ScanRecord) -> DiagnosticStatus:
        if Mode(r.state) in STOPPED:
            level, message = DiagnosticStatus.ERROR, f"{r.state}: {r.fault}" if r.fault else r.state
        elif r.faults or r.refused or r.warning:
            level, message = (
                DiagnosticStatus.WARN,
                (r.refused or r.warning or f"{r.state}; injected faults: {', '.join(r.faults)}"),
            )
        else:
            level, message = DiagnosticStatus.OK, r.state
        values = {
            "state": r.state,
            "fault": r.fault or "",
            "injected_faults": ",".join(r.faults),
            "refused": r.refused or "",
            "warning": r.warning or "",
            "last_refusal": self._last_refusal,
            "clamped": str(r.clamped),
            "confirmed": str(r.confirmed),
            "home": str(r.home),
            "x1_m": f"{r.x1_m:.4f}",
            "p2_pa": f"{r.p2_pa:.0f}",
            "sequence": self._lift.seq.phase.value,
        }
        return DiagnosticStatus(
            level=level,
            name="lift_node: interlock",
            message=message,
            hardware_id="lift",
            values=[KeyValue(key=k, value=v) for k, v in values.items()],
        )


def main(args: list[str] | None = None) -> int:
    """Entry point of ``lift_node``: 0 on a normal, SIGINT or SIGTERM shutdown, 2 on bad parameters."""
    return run_node(LiftNode, args)


if __name__ == "__main__":
    sys.exit(main())
