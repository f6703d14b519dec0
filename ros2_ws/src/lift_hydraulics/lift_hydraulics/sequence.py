"""The automatic lift sequence, the "operator" of the demo: clamp, raise to working height, hold, lower, release.

Timed from sim time only (the scan records), so the same params give the same timeline in
every run. It issues the same commands a person would, through the same interlock, and
stops for good (``ABORTED``) on a fault, an E-stop or a power return: it never resumes by itself.

In a workcell (``cell`` given, :class:`lift_hydraulics.cell_link.CellLink`) the sequence waits:
it raises, lowers and releases only with robot clear (until then the phase waits, and
:func:`wants_motion` tells the supervisor it is asking), and it holds at working height until the
robot's work is done instead of for ``seq_hold_s``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from lift_hydraulics.cell_link import CellLink, guard
from lift_hydraulics.emulator import ScanRecord
from lift_hydraulics.interlock import STOPPED, Command, Mode
from lift_hydraulics.lift_params import LiftParams


class Phase(str, Enum):
    WAIT = "wait"
    CLAMP = "clamp"
    RAISE = "raise"
    HOLD = "hold"
    LOWER = "lower"
    RELEASE = "release"
    DONE = "done"
    ABORTED = "aborted"


@dataclass(frozen=True)
class SequenceState:
    phase: Phase = Phase.WAIT
    since_s: float = 0.0  # sim time at which the phase began
    waiting: bool = False  # in a cell: the phase waits for robot clear before its command goes out


#: The phases in which the sequence moves the platform or opens the clamps.
MOTION_PHASES = frozenset({Phase.RAISE, Phase.LOWER, Phase.RELEASE})
_PHASE_COMMAND = {Phase.RAISE: Command.RAISE, Phase.LOWER: Command.LOWER, Phase.RELEASE: Command.RELEASE}


def wants_motion(seq: SequenceState) -> bool:
    """Whether the sequence asks to raise, lower or release (the supervisor's motion request)."""
    return seq.phase in MOTION_PHASES


def next_command(
    seq: SequenceState, t: float, last: ScanRecord | None, params: LiftParams, cell: CellLink | None = None
) -> tuple[SequenceState, Command]:
    """The command for the scan at sim time ``t`` s, given the record of the previous scan (and, in a
    cell, the supervisor's last outputs)."""

    def enter(phase: Phase, command: Command) -> tuple[SequenceState, Command]:
        if cell is not None and not cell.robot_clear and phase in MOTION_PHASES:
            return SequenceState(phase, t, waiting=True), Command.NONE
        return SequenceState(phase, t), command

    if seq.phase in (Phase.DONE, Phase.ABORTED):
        return seq, Command.NONE
    if last is not None and Mode(last.state) in STOPPED and seq.phase is not Phase.WAIT:
        return SequenceState(Phase.ABORTED, t), Command.NONE
    if seq.phase is Phase.WAIT:
        if t >= params.seq_start_s:
            return SequenceState(Phase.CLAMP, t), Command.CLAMP
        return seq, Command.NONE
    assert last is not None  # every phase after WAIT has seen a scan
    lost = cell is not None and not cell.robot_clear and seq.phase in MOTION_PHASES  # the guard stopped it
    released = seq.phase is Phase.RELEASE and last.state == Mode.UNCLAMPED.value
    if (seq.waiting or lost) and not released:  # in a cell: (re)start the phase once robot clear is there
        return enter(seq.phase, _PHASE_COMMAND[seq.phase])
    if seq.phase is Phase.CLAMP:
        # Confirmed is not enough to raise: the clamp feed must be proven too (P2 at the regulated pressure).
        if last.state == Mode.CLAMPED.value and last.feed_proven:
            return enter(Phase.RAISE, Command.RAISE)
        return seq, Command.NONE
    if seq.phase is Phase.RAISE:
        if last.x1_m >= params.working_height_m:  # the operator reads the stroke transducer
            return SequenceState(Phase.HOLD, t), Command.STOP
        if t > seq.since_s and last.state != Mode.RAISING.value:
            return SequenceState(Phase.ABORTED, t), Command.NONE
        return seq, Command.RAISE
    if seq.phase is Phase.HOLD:
        if cell.work_done if cell is not None else t >= seq.since_s + params.seq_hold_s:
            return enter(Phase.LOWER, Command.LOWER)
        return seq, Command.NONE
    if seq.phase is Phase.LOWER:
        if last.state == Mode.CLAMPED.value and last.home:
            return enter(Phase.RELEASE, Command.RELEASE)
        if t > seq.since_s and last.state != Mode.LOWERING.value:
            return SequenceState(Phase.ABORTED, t), Command.NONE
        return seq, Command.LOWER
    # RELEASE: the command was sent in the scan that entered this phase
    if last.state == Mode.UNCLAMPED.value:
        return SequenceState(Phase.DONE, t), Command.NONE
    if last.refused is not None:
        return SequenceState(Phase.ABORTED, t), Command.NONE
    return seq, Command.NONE


def command_in_cell(
    operator: Command, seq: SequenceState, t: float, last: ScanRecord | None, params: LiftParams, cell: CellLink
) -> tuple[SequenceState, Command, str | None]:
    """A cell scan's command: the operator's request if the cell guard lets it through (the operator
    then takes over: the sequence stops for good), else the sequence's, guarded too; and a refusal.

    ``operator`` is NONE when nobody asked this scan. The lift node and the batch cell both call this.
    """
    mode = Mode(last.state) if last is not None else Mode.UNCLAMPED
    operator, refusal = guard(operator, mode, robot_clear=cell.robot_clear)
    if operator not in (Command.NONE, Command.STOP) or (operator is Command.STOP and refusal is None):
        if seq.phase not in (Phase.DONE, Phase.ABORTED):
            seq = SequenceState(Phase.ABORTED, t)
        return seq, operator, refusal
    seq, command = next_command(seq, t, last, params, cell)
    command, own = guard(command, mode, robot_clear=cell.robot_clear)
    return seq, Command.STOP if operator is Command.STOP else command, refusal or own
