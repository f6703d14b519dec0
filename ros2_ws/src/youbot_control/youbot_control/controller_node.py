"""controller_node: feedforward + PI task-space control, the control half of youbot_core.servo.

Each step is ``youbot_core.servo.control_step`` with the law ``ControlLaw.from_config(control,
plant)``: the compiled kernel (or its numpy reference), the same step ``youbot-sim`` and the batch
sweep run.

Inputs (all stamped t_k): ``joint_states`` (arm angles), ``odom`` (chassis pose) and
``reference/current`` (X_d, X_d,next and the gripper; kept by stamp, since the trajectory sends each
tick's a tick ahead). When the state and the odometry of t_k are in and the reference of t_k is
there, the node runs one control step and publishes, stamped t_k:

- ``arm/command``: the arm joint velocities and the fingers' position targets (m) of the reference's
  gripper state, in one JointState (:func:`youbot_ros.convert.arm_command`);
- ``cmd_vel``: the chassis body twist F·u (TwistStamped in base_footprint; a plain Twist with
  ``link.cmd_vel_stamped: false``, for consumers that take only that);
- ``ee_error``: X_err (TwistStamped: angular = ω, linear = v).

The node is a message shell around :class:`youbot_core.controller.Controller` (the law and its
integral). Its one hook, :meth:`ControllerNode.command`, turns the step's inputs into the command:
here the law's. A layer on top fills it: the workcell's controller (``youbot_cell``) guards the
command with the lift zone and waits for the cell's status; this module knows nothing of it.

Deadlines: on a wall-clock loop (realtime: the node not on sim time) the node counts its handling
latency, from the start of the input callback that completes a tick's inputs to its command
published, in a :class:`youbot_core.deadlines.DeadlineCounter` (a miss: longer than
``controller.handling_threshold_periods`` periods), summarised on its /diagnostics as ``handling``.
On sim time (lockstep) it does not: wall-clock figures have no place in a deterministic bag.

Safety: a malformed or non-finite input is dropped with a diagnostic, and the
controller commands zero. If its newest state or reference is more than
``watchdog_ticks`` ticks older than the newest input it has, it commands zero (hold)
until fresh, consistent data returns.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectory

from youbot_core import servo
from youbot_core.control import ControlConfig, ControlLaw, FeedbackResult
from youbot_core.controller import Controller
from youbot_core.deadlines import DeadlineCounter
from youbot_core.robot_plant import PlantConfig
from youbot_core.errors import InputError
from youbot_core.mecanum import body_twist
from youbot_core.model import ARM_JOINT_NAMES, N_ARM
from youbot_core.declared_params import param
from youbot_core.se3 import as_se3, row_to_se3
from youbot_ros import qos, topics
from youbot_ros.convert import (
    arm_command_fields,
    cmd_vel_fields,
    parse_odometry,
    parse_robot_joint_state,
    tick_example,
    time_to_ns,
    trajectory_to_rows,
    twist_stamped_fields,
)
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.main import run_node
from youbot_ros.node_params import declare_groups, install_validator
from youbot_ros.raw_cdr import RawPublisher, RawReader, Sample


def parse_reference(msg: "JointTrajectory | Sample") -> tuple[np.ndarray, list[np.ndarray]]:
    """The current reference: rows k and k+1 and their poses X_d and X_d,next (InputError if malformed).

    A pose out of the arm's reach is tracked, not refused: a screw path can leave the reach between
    its key poses (``youbot_core.trajectory.reach_warning`` says so at planning), and youbot-sim
    tracks such rows as they are; refusing them here held the graph's robot where the batch went on.
    """
    rows = trajectory_to_rows(msg)
    if len(rows) != 2:
        raise InputError(f"the current reference must have 2 points (X_d, X_d,next), got {len(rows)}")
    poses = [as_se3(row_to_se3(row), f"reference point {i}") for i, row in enumerate(rows)]
    return rows, poses


@dataclass(frozen=True)
class ControllerNodeConfig:
    """Parameters only the controller node has."""

    watchdog_ticks: int = param(2, "command zero when the newest state or reference is this many ticks old", ge=1)
    handling_threshold_periods: float = param(
        0.5, "realtime: handling a tick (its last input in to its command out) longer than this many periods "
        "is a deadline miss", gt=0.0)


#: The value of a joint's key in a ``joint_limit`` diagnostic: that joint is limited this tick (at its limit, out
#: of the solve). Bags before 2026-12-25 say "held" (``youbot_analysis.signals.limited_joints`` reads both).
LIMITED = "limited"
#: References kept while no state comes to use them (the trajectory sends one a tick ahead).
MAX_REFS = 100
GROUPS = {"control": ControlConfig, "controller": ControllerNodeConfig, "plant": PlantConfig, "link": qos.LinkConfig}
TUNABLE = {"control.kp", "control.ki"}


class ControllerNode(Node):
    """Message -> arrays -> Controller.step -> arrays -> messages."""

    #: The parameter groups it declares (a layer's node adds its own).
    GROUPS: dict[str, type] = GROUPS

    def __init__(self, **node_kwargs) -> None:
        super().__init__("controller_node", **node_kwargs)
        cfg = self.cfg = declare_groups(self, self.GROUPS)
        self.plant_cfg: PlantConfig = cfg["plant"]
        self.control: ControlConfig = cfg["control"]
        self.law = ControlLaw.from_config(self.control, self.plant_cfg)
        self.controller = Controller(self.law)
        self.watchdog_ticks = cfg["controller"].watchdog_ticks
        self.dt = self.law.dt
        servo.backend()  # load the compiled kernel now, not on the first tick
        self.state: tuple[int, np.ndarray] | None = None  # (stamp ns, θ1..θ5, w1..w4)
        self.odom: tuple[int, np.ndarray] | None = None  # (stamp ns, φ, x, y)
        # stamp ns -> (rows k and k+1, their poses X_d and X_d,next), or None: refused (hold at that tick)
        self.refs: dict[int, tuple | None] = {}
        self.ref_ns: int | None = None  # the newest reference's stamp (the watchdog's)
        self.gripper = 0.0  # the newest valid reference's gripper: what a hold keeps
        self.done_ns = -1
        self.held_ns = -1
        self.diag = NodeDiagnostics(self)
        self.stamped = cfg["link"].cmd_vel_stamped
        # Raw CDR on the tick's path (youbot_ros.raw_cdr): templates of the messages as the builders make them.
        self.arm_pub = RawPublisher(self, topics.ARM_COMMAND, tick_example(topics.ARM_COMMAND))
        self.twist_pub = RawPublisher(self, topics.CMD_VEL, tick_example(topics.CMD_VEL, stamped=self.stamped))
        self.err_pub = RawPublisher(self, topics.EE_ERROR, tick_example(topics.EE_ERROR))
        self.js_in = RawReader(self, topics.JOINT_STATES, tick_example(topics.JOINT_STATES), self.on_joint_states,
                               qos.joint_states_qos(cfg["link"]), self.diag)
        self.odom_in = RawReader(self, topics.ODOM, tick_example(topics.ODOM), self.on_odom, diagnostics=self.diag)
        self.ref_in = RawReader(self, topics.REFERENCE, tick_example(topics.REFERENCE, dt=self.dt), self.on_reference,
                                diagnostics=self.diag)
        install_validator(self, self.GROUPS, TUNABLE, self._apply)
        # Realtime (wall clock): the handling latency of each tick (see the module); on sim time, nothing.
        self.input_ns = 0  # the steady-clock start of the newest input callback
        self.handling: DeadlineCounter | None = None
        if not self.get_parameter("use_sim_time").value:
            self.handling = DeadlineCounter(cfg["controller"].handling_threshold_periods * self.dt * 1e9)
            self.diag.track("handling", self.handling, "a tick's last input in to its command out")

    def _apply(self, group: str, cfg: object) -> None:
        if group == "control":  # gains take effect from the next tick
            self.control = cfg
            self.law = self.controller.law = ControlLaw.from_config(cfg, self.plant_cfg)

    # --- inputs: validate, store, try a step ---------------------------------------------
    def on_joint_states(self, msg: Sample) -> None:
        self.input_ns = time.monotonic_ns()
        # θ1..θ5 and the wheels: the configuration (φ, x, y, θ, w) a layer's guard predicts from
        self._take("state", msg.stamp_ns, lambda: np.concatenate(parse_robot_joint_state(msg)[:2]),
                   "joint state dropped")

    def on_odom(self, msg: Sample) -> None:
        self.input_ns = time.monotonic_ns()
        self._take("odom", msg.stamp_ns, lambda: parse_odometry(msg), "odometry dropped")

    def on_reference(self, msg: Sample) -> None:
        self.input_ns = time.monotonic_ns()
        ns = msg.stamp_ns
        try:
            ref = parse_reference(msg)
        except InputError as exc:
            # It may come a tick ahead of its state: the hold goes out at its own tick, in step().
            self.diag.reject(ns, f"reference refused: {exc}")
            ref = None
        self.refs[ns] = ref
        if self.ref_ns is None or ns >= self.ref_ns:
            self.ref_ns = ns
            self.gripper = float(ref[0][0, 12]) if ref is not None else self.gripper
        if len(self.refs) > MAX_REFS:  # no state comes: keep the newest only
            del self.refs[min(self.refs)]
        self.step()

    def _take(self, slot: str, stamp_ns: int, parse: Callable[[], object], refusal: str) -> None:
        """Store ``parse()`` with its stamp (ns) in ``slot`` and try a step; on bad input, drop it and hold."""
        try:
            value = parse()
        except InputError as exc:
            return self._drop(stamp_ns, f"{refusal}: {exc}")
        setattr(self, slot, (stamp_ns, value))
        self.step()

    def _drop(self, stamp: "Time | int", reason: str) -> None:
        self.diag.reject(stamp, reason)
        self._hold(stamp if isinstance(stamp, int) else time_to_ns(stamp))

    # --- the control step ------------------------------------------------------------------
    def step(self) -> None:
        if self.state is None or self.odom is None or self.ref_ns is None:
            return
        state_ns, odom_ns = self.state[0], self.odom[0]
        if state_ns == odom_ns and state_ns in self.refs:
            if self.refs[state_ns] is None:
                self._hold(state_ns)  # its reference was refused (and said so when it came)
            elif state_ns > self.done_ns:
                self._control(state_ns)
        else:
            stamps = (state_ns, odom_ns, self.ref_ns)
            if max(stamps) - min(stamps) > self.watchdog_ticks * self.dt * 1e9 + 1:
                # Stamped with the plant's tick (its newest state or odometry), not with the reference,
                # which runs a tick ahead: a lockstep plant steps only on a command of its own tick.
                self._hold(max(state_ns, odom_ns), "watchdog: state or reference is stale")
        # The state and the odometry arrive in order: a reference older than either is never used.
        for old in [ns for ns in self.refs if ns < max(state_ns, odom_ns)]:
            del self.refs[old]

    def command(self, stamp_ns: int, config: np.ndarray, xd: np.ndarray,
                xd_next: np.ndarray) -> tuple[FeedbackResult, np.ndarray] | None:
        """The hook a layer fills: (the law's result, the controls to send) for the tick stamped ``stamp_ns``
        at the measured ``config`` (φ, x, y, θ1..θ5, w1..w4), or None to wait (the step is tried again on
        the next input). Here: the law's step, its command as it is."""
        fb = self.controller.step(config, xd, xd_next)
        return fb, fb.controls

    def _control(self, stamp_ns: int) -> None:
        rows, (xd, xd_next) = self.refs[stamp_ns]
        config = np.concatenate([self.odom[1], self.state[1]])
        # Every input was validated on arrival, and the law when it was built.
        outcome = self.command(stamp_ns, config, xd, xd_next)
        if outcome is None:
            return
        fb, controls = outcome
        self.done_ns = stamp = stamp_ns
        self._publish(stamp, controls[:N_ARM], body_twist(controls[N_ARM:]), float(rows[1, 12]))
        if self.handling is not None:  # the command is out: the tick's deadline is met or missed
            self.handling.add(time.monotonic_ns() - self.input_ns)
        self.err_pub.publish(stamp, **twist_stamped_fields(fb.xerr))
        limited = {ARM_JOINT_NAMES[j]: LIMITED for j in fb.limited_joints}
        if limited or "joint_limit" in self.diag:  # from the first limited joint on: its start and its end
            self.diag.set(stamp, "joint_limit", DiagnosticStatus.OK,
                          "joint limit avoidance" if limited else "no joint limited", **limited)
        self.diag.tick(stamp)

    def _hold(self, stamp_ns: int, reason: str | None = None) -> None:
        """Command zero velocities once per stamp (the robot holds still)."""
        if stamp_ns <= self.held_ns:
            return
        self.held_ns = stamp = stamp_ns
        self._publish(stamp, np.zeros(N_ARM), np.zeros(3), self.gripper)
        if reason:
            self.diag.reject(stamp, reason, kind="hold")

    def _publish(self, stamp_ns: int, arm_speeds: np.ndarray, chassis_twist: np.ndarray, gripper: float) -> None:
        # The twist first: a plain Twist has no stamp, so the plant pairs it with the next arm command.
        self.twist_pub.publish(stamp_ns if self.stamped else None, **cmd_vel_fields(chassis_twist, stamped=self.stamped))
        self.arm_pub.publish(stamp_ns, **arm_command_fields(arm_speeds, gripper))


def main(args: list[str] | None = None) -> int:
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
