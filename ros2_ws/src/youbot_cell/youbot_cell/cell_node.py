"""cell_node: the cell supervisor as a ROS node. Measurements in, youbot_cell.cell_step.cell_tick, outputs out.

Each tick t_k it joins, by stamp, the robot's ``joint_states`` and ``odom`` (its measured
configuration) with the lift's ``lift/cell_io`` (X1, B2, fault, E-stop, motion request), runs
:func:`youbot_cell.cell_step.cell_tick`, and publishes, stamped t_k:

- ``cell/status``: permit, robot clear, robot hold, … (:data:`youbot_ros.topics.CELL_STATUS_FIELDS`),
  which the trajectory, controller, plant and lift act on at tick k+1;
- ``cell/mode``: the supervisor's mode, on change;
- ``/diagnostics`` (status ``cell_node: cell``): at 1 Hz of sim time and at once when the mode changes; ERROR
  while the cell holds the robot (a cell E-stop, or the lift lost with the robot in the zone).

Raw CDR on the tick's path (youbot_ros.raw_cdr), as the robot's nodes: ``cell/status`` goes out as a
template's bytes patched in place, and the three inputs are read ``raw=True`` at precomputed offsets
(another publisher's layout is decoded the slow way and counted as ``slow_path <topic>``).

Services: ``cell/estop`` (SetBool: true presses the cell E-stop, false releases it; the robot
holds and the lift goes to its E-stop), ``cell/reset`` (Trigger: the operator's reset; it resets
the lift too). Both take effect at the next tick the node computes. Nothing resumes after an
E-stop without a reset.
"""

from __future__ import annotations

import sys

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from youbot_cell.config import CellConfig
from youbot_core.control import ControlConfig
from youbot_core.trajectory import servo_period
from youbot_core.errors import ConfigError, InputError
from youbot_ros import qos, topics
from youbot_ros.convert import command_joint_state, parse_command, parse_odometry, parse_robot_joint_state, \
    tick_example
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups
from youbot_ros.raw_cdr import RawPublisher, RawReader, Sample
from youbot_cell.cell_step import CellMemory, CellStatus, LiftIO, cell_tick

GROUPS = {"cell": CellConfig, "control": ControlConfig, "link": qos.LinkConfig}


class CellNode(Node):
    """Joint states + odometry + lift/cell_io per tick -> cell_tick -> cell/status."""

    def __init__(self, **node_kwargs) -> None:
        super().__init__("cell_node", **node_kwargs)
        cfg = declare_groups(self, GROUPS)
        self.cell: CellConfig = cfg["cell"]
        self.dt = servo_period(cfg["control"].k)  # the tick; in both modes the stamps are on its schedule
        if not self.cell.enabled:
            raise ConfigError("cell_node needs cell.enabled: true (a workcell config, e.g. the shipped cell.yaml)")
        self.mem = CellMemory()
        self.inputs: dict[int, dict[str, object]] = {}  # stamp -> {"state", "odom", "lift"}
        self.done_ns = -1
        self.estop = False
        self.reset_pending = False
        self.ticks = 0
        self.last_mode: str | None = None
        self.diag = NodeDiagnostics(self)
        self.status_pub = RawPublisher(self, topics.CELL_STATUS, status_example())
        self.mode_pub = self.create_publisher(String, topics.CELL_MODE, qos.STREAM)
        self.js_in = RawReader(self, topics.JOINT_STATES, tick_example(topics.JOINT_STATES), self.on_joint_states,
                               qos.joint_states_qos(cfg["link"]), self.diag)
        self.odom_in = RawReader(self, topics.ODOM, tick_example(topics.ODOM), self.on_odom, diagnostics=self.diag)
        self.lift_in = RawReader(self, topics.LIFT_CELL_IO, lift_io_example(), self.on_lift, diagnostics=self.diag)
        self.create_service(SetBool, topics.CELL_ESTOP, self.on_estop)
        self.create_service(Trigger, topics.CELL_RESET, self.on_reset)

    # --- inputs ----------------------------------------------------------------------------------
    def on_joint_states(self, msg: Sample) -> None:
        self._take(msg.stamp_ns, "state", lambda: parse_robot_joint_state(msg))

    def on_odom(self, msg: Sample) -> None:
        self._take(msg.stamp_ns, "odom", lambda: parse_odometry(msg))

    def on_lift(self, msg: Sample) -> None:
        self._take(msg.stamp_ns, "lift",
                   lambda: LiftIO.from_values(parse_command(msg, topics.LIFT_CELL_IO_FIELDS, "position").tolist()))

    def _take(self, ns: int, slot: str, parse) -> None:
        try:
            value = parse()
        except InputError as exc:
            self.diag.reject(ns, f"{slot} dropped: {exc}")
            return
        if ns <= self.done_ns:
            return
        self.inputs.setdefault(ns, {})[slot] = value
        self._step()

    def on_estop(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        self.estop = bool(request.data)
        response.success = True
        response.message = ("cell E-stop pressed: the robot holds, the lift stops" if self.estop
                            else "cell E-stop released; cell/reset required")
        return response

    def on_reset(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = not self.estop
        if self.estop:
            response.message = "reset refused: the cell E-stop is still pressed"
        else:
            self.reset_pending = True
            response.message = "reset at the next tick (the lift is reset too)"
        return response

    # --- the tick --------------------------------------------------------------------------------
    def _step(self) -> None:
        for ns in sorted(self.inputs):
            got = self.inputs[ns]
            if len(got) < 3:
                return
            del self.inputs[ns]
            for older in [s for s in self.inputs if s < ns]:
                del self.inputs[older]  # incomplete and overtaken (realtime: a dropped state)
            self._tick(ns, got)

    def _tick(self, ns: int, got: dict) -> None:
        lift: LiftIO = got["lift"]  # type: ignore[assignment]
        arm, wheels, gripper = got["state"]  # type: ignore[misc]
        measured = np.concatenate([got["odom"], arm, wheels])
        reset, self.reset_pending = self.reset_pending, False
        self.mem, status = cell_tick(self.mem, self.cell, measured, lift.sample, self.dt, gripper=gripper,
                                     wants_motion=lift.wants_motion, estop=self.estop, reset=reset)
        self.done_ns = ns
        self.ticks += 1
        self.status_pub.publish(ns, position=status.values())
        if status.mode.value != self.last_mode:
            self.mode_pub.publish(String(data=status.mode.value))
            self.last_mode = status.mode.value
        self._diagnose(ns, status)

    def _diagnose(self, ns: int, status: CellStatus) -> None:
        """The cell's status: at once on a change of mode (its level and fault are the mode's table
        row's), the rest with the next publication (at least once a second)."""
        out = status.outputs
        level = DiagnosticStatus.ERROR if out.robot_hold else DiagnosticStatus.OK
        self.diag.set(ns, "cell", level, out.fault or status.mode.value, mode=status.mode.value,
                      tally={"permit": out.permit, "robot_clear": out.robot_clear, "robot_inside": status.robot_inside,
                             "clearance_m": f"{status.clearance_m:.4f}", "lift_ready": status.lift_ready})
        self.diag.tick(ns)


def status_example():
    """``cell/status`` as the node publishes it, its values zero: the raw publisher's template."""
    return command_joint_state(Time(), topics.CELL_STATUS_FIELDS, positions=np.zeros(len(topics.CELL_STATUS_FIELDS)))


def lift_io_example():
    """``lift/cell_io`` as the lift publishes it, its values zero: the raw reader's template."""
    return command_joint_state(Time(), topics.LIFT_CELL_IO_FIELDS, positions=np.zeros(len(topics.LIFT_CELL_IO_FIELDS)))


def main(args: list[str] | None = None) -> int:
    return run_node(CellNode, args)


if __name__ == "__main__":
    sys.exit(main())
