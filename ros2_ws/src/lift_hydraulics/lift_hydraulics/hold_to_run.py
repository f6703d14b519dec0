"""Hold-to-run arbitration of the raise and lower buttons: the one implementation the node and the scenario
runner both use.

A raise or lower request holds its button, until a deadline (the node: ``hold_to_run_window_s``
of scan time after the call; a scenario: until its next command) or until the interlock ends or
refuses the motion. Requesting raise while lower is held, or the reverse, is a conflict: both
are refused, the buttons are released and the scan's command is STOP, so the lift stops.

>>> h, cmd, why = press(HoldToRun(), Command.RAISE, now_ns=0, window_ns=500_000_000)
>>> cmd, why, current(h, 400_000_000), current(h, 600_000_000)
(<Command.RAISE: 'raise'>, None, <Command.RAISE: 'raise'>, <Command.NONE: 'none'>)
>>> h, cmd, why = press(h, Command.LOWER, now_ns=100_000_000, window_ns=500_000_000)
>>> cmd, why
(<Command.STOP: 'stop'>, 'lower refused: raise is held; raise and lower together are refused')
"""

from __future__ import annotations

from dataclasses import dataclass

from lift_hydraulics.interlock import LOWERINGS, Command, Mode

HELD_COMMANDS = (Command.RAISE, Command.LOWER)
_MOTION_OF = {Command.RAISE: frozenset({Mode.RAISING}), Command.LOWER: LOWERINGS}


@dataclass(frozen=True)
class HoldToRun:
    """The button being held (NONE if neither) and until when, ns; ``until_ns`` None = until released."""

    held: Command = Command.NONE
    until_ns: int | None = None


def current(hold: HoldToRun, now_ns: int) -> Command:
    """The held command at scan time ``now_ns``, or NONE once its window has passed."""
    if hold.held is Command.NONE or (hold.until_ns is not None and now_ns > hold.until_ns):
        return Command.NONE
    return hold.held


def press(
    hold: HoldToRun, command: Command, *, now_ns: int, window_ns: int | None
) -> tuple[HoldToRun, Command, str | None]:
    """A request at ``now_ns``: the new hold state, the command to issue in the next scan, and a refusal.

    Raise or lower holds its button for ``window_ns`` (None: until the next request). Any other
    command releases the buttons and is issued as it is.
    """
    if command not in HELD_COMMANDS:
        return HoldToRun(), command, None
    other = Command.LOWER if command is Command.RAISE else Command.RAISE
    if current(hold, now_ns) is other:
        reason = f"{command.value} refused: {other.value} is held; raise and lower together are refused"
        return HoldToRun(), Command.STOP, reason
    until = None if window_ns is None else now_ns + window_ns
    return HoldToRun(command, until), command, None


def after_scan(hold: HoldToRun, mode: Mode) -> HoldToRun:
    """Release the button once the interlock has ended or refused its motion (end of stroke, home, fault)."""
    if hold.held is not Command.NONE and mode not in _MOTION_OF[hold.held]:
        return HoldToRun()
    return hold
