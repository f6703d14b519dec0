"""The automatic lift sequence, the "operator" of the demo: clamp, raise to working height, hold, lower, release.

Timed from sim time only (the scan records), so the same params give the same timeline in
every run. It issues the same commands a person would, through the same interlock, and
stops for good (``ABORTED``) on a fault, an E-stop or a power return: it never resumes by itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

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


def next_command(seq: SequenceState, t: float, last: ScanRecord | None, params: LiftParams
                 ) -> tuple[SequenceState, Command]:
    """The command for the scan at sim time ``t`` s, given the record of the previous scan."""
    if seq.phase in (Phase.DONE, Phase.ABORTED):
        return seq, Command.NONE
    if last is not None and Mode(last.state) in STOPPED and seq.phase is not Phase.WAIT:
        return SequenceState(Phase.ABORTED, t), Command.NONE
    if seq.phase is Phase.WAIT:
        if t >= params.seq_start_s:
            return SequenceState(Phase.CLAMP, t), Command.CLAMP
        return seq, Command.NONE
    assert last is not None  # every phase after WAIT has seen a scan
    if seq.phase is Phase.CLAMP:
        if last.state == Mode.CLAMPED.value:
            return SequenceState(Phase.RAISE, t), Command.RAISE
        return seq, Command.NONE
    if seq.phase is Phase.RAISE:
        if last.x1_m >= params.working_height_m:  # the operator reads the stroke transducer
            return SequenceState(Phase.HOLD, t), Command.STOP
        if t > seq.since_s and last.state != Mode.RAISING.value:
            return SequenceState(Phase.ABORTED, t), Command.NONE
        return seq, Command.RAISE
    if seq.phase is Phase.HOLD:
        if t >= seq.since_s + params.seq_hold_s:
            return SequenceState(Phase.LOWER, t), Command.LOWER
        return seq, Command.NONE
    if seq.phase is Phase.LOWER:
        if last.state == Mode.CLAMPED.value and last.home:
            return SequenceState(Phase.RELEASE, t), Command.RELEASE
        if t > seq.since_s and last.state != Mode.LOWERING.value:
            return SequenceState(Phase.ABORTED, t), Command.NONE
        return seq, Command.LOWER
    # RELEASE: the command was sent in the scan that entered this phase
    if last.state == Mode.UNCLAMPED.value:
        return SequenceState(Phase.DONE, t), Command.NONE
    if last.refused is not None:
        return SequenceState(Phase.ABORTED, t), Command.NONE
    return seq, Command.NONE
