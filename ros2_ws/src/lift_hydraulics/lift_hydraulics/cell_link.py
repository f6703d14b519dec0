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

from dataclasses import dataclass

from lift_hydraulics.interlock import MOTION, Command, Mode

#: The commands that move the platform or open the clamps.
GUARDED = frozenset({Command.RAISE, Command.LOWER, Command.RELEASE})


@dataclass(frozen=True)
class CellLink:
    """What the lift reads from the cell supervisor (the previous tick's outputs)."""

    robot_clear: bool = False
    work_done: bool = False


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
