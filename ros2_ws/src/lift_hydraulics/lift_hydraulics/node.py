"""``lift_node``: the ROS 2 shell around the pure lift emulator. Messages in, dataclasses through, messages out.

Scan timing: with ``scan_source: clock`` (the lockstep graph, ``use_sim_time:=true``) the node
runs exactly one PLC scan per received ``/clock`` message, with dt taken from consecutive clock
values, so its output depends only on the clock sequence. ``scan_source: timer`` scans on a
wall-rate (steady clock) timer of ``scan_dt_s``, for hardware or real-time runs.

Operator commands come from the services (hold-to-run: a raise/lower call keeps the motion
for ``hold_to_run_window_s`` of scan time) and, if ``auto_sequence`` is true, from the automatic
sequence of :mod:`lift_hydraulics.sequence`. A service command hands control to the operator:
the automatic sequence stops for good.

Faults are injected through the ``inject_faults`` parameter (comma-separated names, settable
at runtime) or the ``lift/fault`` SetBool service, which sets (true) or clears (false) the
fault named by the ``fault_name`` parameter and updates ``inject_faults`` to match.
"""

from __future__ import annotations

import math
import sys
from collections import deque
from dataclasses import replace
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension, String
from std_srvs.srv import SetBool, Trigger
from youbot_core.errors import ConfigError
from youbot_core.declared_params import fields_of
from youbot_ros.node_params import declare_groups, install_validator
from youbot_ros import qos, topics

from lift_hydraulics import design, interlock
from lift_hydraulics.emulator import EmulatorState, ScanRecord, scan
from lift_hydraulics.lift_faults import Fault, fault_names, parse_fault_list
from lift_hydraulics.interlock import Command, InterlockConfig, Mode
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.sequence import Phase, SequenceState, next_command

JOINT_NAME = "lift_cylinder"
#: The four clamp jaws, moving together: travel from open toward the workpiece (m); youbot_description's lift URDF.
CLAMP_JOINT_NAME = "lift_clamp"
_ERROR_MODES = (Mode.FAULT.value, Mode.ESTOP.value, Mode.POWER_OFF.value, Mode.POWER_RESTORED.value)


def _stamp(t: float) -> Time:
    sec = math.floor(t)
    return Time(sec=int(sec), nanosec=int(round((t - sec) * 1e9)) % 1_000_000_000)


class LiftNode(Node):
    """The lift emulator as a ROS node: services and ``/clock`` in, coils, switches and diagnostics out."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("lift_node", **node_kwargs)
        self._params: LiftParams = declare_groups(self, {"": LiftParams})[""]  # flat names, e.g. load_kg
        self._config = InterlockConfig.from_params(self._params)
        self._faults: frozenset[Fault] = parse_fault_list(self._params.inject_faults)
        self._emu = EmulatorState()
        self._seq = SequenceState() if self._params.auto_sequence else SequenceState(Phase.DONE)
        self._last: ScanRecord | None = None
        self._queued: deque[Command] = deque()
        self._held, self._held_until = Command.NONE, -math.inf
        self._estop = False
        self._prev_clock: float | None = None
        self._last_refusal = ""

        def qos_of(name: str) -> QoSProfile:
            return qos.profile(topics.spec(name).qos)

        self._bool_pubs = {name: self.create_publisher(Bool, topic, qos_of(topic))
                           for name, topic in topics.LIFT_SIGNAL_TOPICS.items()}
        self._state_pub = self.create_publisher(String, topics.LIFT_STATE, qos_of(topics.LIFT_STATE))
        self._joint_pub = self.create_publisher(JointState, topics.LIFT_JOINT_STATES, qos_of(topics.LIFT_JOINT_STATES))
        self._pressure_pub = self.create_publisher(Float64MultiArray, topics.LIFT_PRESSURES,
                                                   qos_of(topics.LIFT_PRESSURES))
        self._diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos_of(topics.DIAGNOSTICS))

        self.create_service(SetBool, topics.LIFT_CLAMP, self._on_clamp)
        self.create_service(Trigger, topics.LIFT_RAISE, lambda req, res: self._on_trigger(Command.RAISE, res))
        self.create_service(Trigger, topics.LIFT_LOWER, lambda req, res: self._on_trigger(Command.LOWER, res))
        self.create_service(Trigger, topics.LIFT_STOP, lambda req, res: self._on_trigger(Command.STOP, res))
        self.create_service(Trigger, topics.LIFT_RESET, lambda req, res: self._on_trigger(Command.RESET, res))
        self.create_service(SetBool, topics.LIFT_ESTOP, self._on_estop)
        self.create_service(SetBool, topics.LIFT_FAULT, self._on_fault)
        # scan_source picks a subscription or a timer in __init__, so it is fixed at start-up.
        install_validator(self, {"": LiftParams}, set(fields_of(LiftParams)) - {"scan_source"}, self._apply)

        if self._params.scan_source == "clock":
            keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
            self.create_subscription(ClockMsg, topics.CLOCK, self._on_clock, keep_all)
        else:
            self.create_timer(self._params.scan_dt_s, self._on_timer, clock=Clock(clock_type=ClockType.STEADY_TIME))

    # --- parameters -----------------------------------------------------------------------------
    def _apply(self, _group: str, params: LiftParams) -> None:
        """A validated runtime parameter change: takes effect from the next scan."""
        self._params = params
        self._config = InterlockConfig.from_params(params)
        self._faults = parse_fault_list(params.inject_faults)

    # --- operator services ----------------------------------------------------------------------
    def _check(self, command: Command) -> str | None:
        last = self._last
        inputs = interlock.Inputs(command=command, estop=self._estop, b2=last.b2 if last else False,
                                  a1=last.a1 if last else True, powered=Fault.POWER_LOSS not in self._faults)
        reason = interlock.check_command(self._emu.logic, command, inputs, self._config)
        if reason is not None:
            self._last_refusal = reason
        return reason

    def _accept(self, command: Command) -> str:
        if self._seq.phase not in (Phase.DONE, Phase.ABORTED):
            self._seq = SequenceState(Phase.ABORTED, self._emu.t)  # the operator has taken over
        now = self._last.t if self._last else 0.0
        if command in (Command.RAISE, Command.LOWER):
            self._held, self._held_until = command, now + self._params.hold_to_run_window_s
            return f"{command.value} accepted: held for {self._params.hold_to_run_window_s:g} s; call again to continue"
        self._held = Command.NONE
        self._queued.append(command)
        return f"{command.value} accepted"

    def _respond(self, command: Command, response: Any) -> Any:
        reason = self._check(command)
        response.success = reason is None
        response.message = reason if reason is not None else self._accept(command)
        return response

    def _on_trigger(self, command: Command, response: Trigger.Response) -> Trigger.Response:
        return self._respond(command, response)

    def _on_clamp(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        return self._respond(Command.CLAMP if request.data else Command.RELEASE, response)

    def _on_estop(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        self._estop = request.data
        self._held = Command.NONE
        response.success = True
        response.message = "E-stop pressed" if request.data else "E-stop released; reset required"
        return response

    def _on_fault(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        name = self._params.fault_name
        faults = set(self._faults)
        (faults.add if request.data else faults.discard)(Fault(name))
        result = self.set_parameters([Parameter("inject_faults", value=",".join(fault_names(faults)))])[0]
        response.success = result.successful
        response.message = f"fault {name} {'injected' if request.data else 'cleared'}" if result.successful else result.reason
        return response

    # --- scans ----------------------------------------------------------------------------------
    def _on_clock(self, msg: ClockMsg) -> None:
        t = msg.clock.sec + msg.clock.nanosec * 1e-9
        dt = self._params.scan_dt_s if self._prev_clock is None else t - self._prev_clock
        if dt <= 0.0:
            self.get_logger().warning(f"/clock went from {self._prev_clock} s to {t} s; scan skipped")
            return
        self._prev_clock = t
        self._scan(t, dt)

    def _on_timer(self) -> None:
        self._scan(self.get_clock().now().nanoseconds * 1e-9, self._params.scan_dt_s)

    def _scan(self, t: float, dt: float) -> None:
        if self._held is not Command.NONE and t > self._held_until + 1e-9:
            self._held = Command.NONE  # hold-to-run: no refresh within the window
        command = self._queued.popleft() if self._queued else self._held
        if command is Command.NONE:
            self._seq, command = next_command(self._seq, t, self._last, self._params)
        clamp_before = self._emu.plant.clamp_travel  # the record is the plant at t, before this scan's motion
        self._emu, record = scan(replace(self._emu, t=t), command, self._estop, self._faults, self._params,
                                 self._config, dt)
        if record.refused:
            self._last_refusal = record.refused
        self._last = record
        travel_m = self._params.clamp_travel_m
        self._publish(record, clamp_before * travel_m, (self._emu.plant.clamp_travel - clamp_before) * travel_m / dt)

    def _publish(self, r: ScanRecord, clamp_m: float = 0.0, clamp_m_s: float = 0.0) -> None:
        stamp = _stamp(r.t)
        for name, pub in self._bool_pubs.items():
            pub.publish(Bool(data=bool(getattr(r, name))))
        self._state_pub.publish(String(data=r.state))
        joint = JointState(name=[JOINT_NAME, CLAMP_JOINT_NAME], position=[r.position_m, clamp_m],
                           velocity=[r.velocity_m_s, clamp_m_s],
                           effort=[r.lift_pressure_pa * self._params.piston_area_m2,
                                   r.clamp_pressure_pa * design.piston_area(self._params.clamp_bore_m)])
        joint.header.stamp = stamp
        self._joint_pub.publish(joint)
        pressures = Float64MultiArray(data=[r.lift_pressure_pa, r.clamp_pressure_pa])
        pressures.layout.dim = [MultiArrayDimension(label="lift_pa,clamp_pa", size=2, stride=2)]
        self._pressure_pub.publish(pressures)
        self._diag_pub.publish(self._diagnostics(r, stamp))

    def _diagnostics(self, r: ScanRecord, stamp: Time) -> DiagnosticArray:
        if r.state in _ERROR_MODES:
            level, message = DiagnosticStatus.ERROR, f"{r.state}: {r.fault}" if r.fault else r.state
        elif r.faults or r.refused:
            level, message = DiagnosticStatus.WARN, r.refused or f"{r.state}; injected faults: {', '.join(r.faults)}"
        else:
            level, message = DiagnosticStatus.OK, r.state
        values = {
            "state": r.state,
            "fault": r.fault or "",
            "injected_faults": ",".join(r.faults),
            "refused": r.refused or "",
            "last_refusal": self._last_refusal,
            "clamped": str(r.clamped),
            "home": str(r.home),
            "sequence": self._seq.phase.value,
        }
        status = DiagnosticStatus(level=level, name="lift_node: interlock", message=message, hardware_id="lift",
                                  values=[KeyValue(key=k, value=v) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = stamp
        return array


def main(args: list[str] | None = None) -> int:
    """Entry point of ``lift_node``: 0 on a normal or SIGINT shutdown, 2 on bad parameters."""
    rclpy.init(args=args)
    node = None
    try:
        node = LiftNode()
        rclpy.spin(node)
    except ConfigError as exc:
        print(f"lift_node: error: {exc}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
