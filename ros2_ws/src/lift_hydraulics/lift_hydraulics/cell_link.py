"""The lift's side of the workcell: it moves or releases only while the cell says the robot is clear.

In a cell (``cell.enabled``) the supervisor (``youbot_cell``) tells the lift two things each tick:

- ``robot_clear``: the robot is measured wholly outside the lift zone and holds no permit, so the
  lift may energise Y1 or YN1 or release the clamps;
- ``work_done``: the robot has been in the zone and left it: the automatic sequence may lower.

:func:`guard` sits between every command source (the operator's services, the automatic sequence)
and the interlock: without robot clear a raise, lower or release is refused with the reason, and
a motion under way is stopped the scan robot clear is lost (the interlock then de-energises Y1
and YN1). It is a filter in front of the interlock's declared table, not a change to it, so the
lift's own verification stays valid.

>>> guard(Command.LOWER, Mode.CLAMPED, robot_clear=False)
(<Command.NONE: 'none'>, 'lower refused: the robot is not clear of the lift zone')
>>> guard(Command.NONE, Mode.RAISING, robot_clear=False)
(<Command.STOP: 'stop'>, None)
>>> guard(Command.RELEASE, Mode.CLAMPED, robot_clear=True)
(<Command.RELEASE: 'release'>, None)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from lift_hydraulics.emulator import ScanRecord
from lift_hydraulics.interlock import MOTION, STOPPED, Command, Mode
from lift_hydraulics.lift_params import LiftParams
from youbot_core.declared_params import from_mapping
from youbot_core.errors import InputError

#: The commands that move the platform or open the clamps.
GUARDED = frozenset({Command.RAISE, Command.LOWER, Command.RELEASE})


@dataclass(frozen=True)
class CellLink:
    """What the lift reads from the cell supervisor (the previous tick's outputs): robot clear, work
    done, the cell's E-stop (pressed) and reset (this tick)."""

    robot_clear: bool = False
    work_done: bool = False
    estop: bool = False
    reset: bool = False

    @classmethod
    def from_status(cls, names: Sequence[str], values: Sequence[float]) -> CellLink:
        """From ``cell/status``'s named values (:data:`youbot_ros.topics.CELL_STATUS_FIELDS`)."""
        named = dict(zip(names, values, strict=False))  # a short message: the missing names read as absent
        missing = [f for f in ("robot_clear", "work_done", "estop", "reset") if f not in named]
        if missing:
            raise InputError(f"cell/status lacks {', '.join(missing)}")
        return cls(bool(named["robot_clear"]), bool(named["work_done"]), bool(named["estop"]), bool(named["reset"]))


def in_cell(params: LiftParams, working_height_m: float) -> LiftParams:
    """The lift's parameters in a cell: its sequence raises to the cell's working height (m)."""
    values = {f: getattr(params, f) for f in params.__dataclass_fields__}
    return from_mapping(LiftParams, {**values, "working_height_m": working_height_m})


def cell_io_values(record: ScanRecord, wants_motion: bool, sequence_over: bool, platform_m: float) -> list[float]:
    """``lift/cell_io``'s values (:data:`youbot_ros.topics.LIFT_CELL_IO_FIELDS`) for one scan: a
    "fault" is any stop by a safety function (a latched fault, E-stop or power return: the lift is
    not ready), "estop" its E-stop input pressed now."""
    return [
        record.x1_m,
        float(record.b2),
        float(Mode(record.state) in STOPPED),
        float(record.estop),
        float(wants_motion),
        float(sequence_over),
        platform_m,
    ]


def guard(command: Command, mode: Mode, *, robot_clear: bool) -> tuple[Command, str | None]:
    """The command to give the interlock, and a refusal: nothing moves or opens without robot clear."""
    if robot_clear:
        return command, None
    stop = Command.STOP if mode in MOTION else Command.NONE
    if command in GUARDED:
        return stop, f"{command.value} refused: the robot is not clear of the lift zone"
    if mode in MOTION and command is Command.NONE:
        return Command.STOP, None  # robot clear lost mid-stroke: stop now
    return command, None


def ground_truth_values(record: ScanRecord) -> list[float]:
    """``lift/ground_truth``'s values (:data:`youbot_ros.topics.LIFT_GROUND_TRUTH_FIELDS`) for one scan:
    the plant at the scan's time, the coils it decided and the interlock's mode."""
    return [
        record.position_m,
        record.velocity_m_s,
        float(record.clamped),
        float(record.y1),
        float(record.yn1),
        float(record.y2),
        float(record.yn2),
        float(LIFT_MODES.index(Mode(record.state))),
    ]


#: The interlock's modes in the order ``lift/ground_truth`` numbers them.
LIFT_MODES: tuple[Mode, ...] = tuple(Mode)
