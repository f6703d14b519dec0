"""The lift's scan as a stepper that owns its state: what ``lift_node`` and the cell's batch simulator both run.

One :meth:`LiftScan.step` is one PLC scan at time ``t``: the operator's command (NONE for none) passes the cell's
guard when the lift is in a cell (the cell's reset resets the lift; the cell's E-stop stops it), or, outside a cell
and with no command, the automatic sequence proposes one; then the interlock and the emulated machine advance by
``dt``, and a refusal is kept on the scan's record. The node adds what only it has (hold-to-run buttons, queued
service calls, publishing); the batch simulator adds the scripted actions; neither restates the scan.

>>> from lift_hydraulics.interlock import Command
>>> from lift_hydraulics.lift_params import LiftParams
>>> lift = LiftScan.at_rest(LiftParams(), automatic=False)
>>> record = lift.step(0.0, 0.01, Command.CLAMP, estop=False, faults=frozenset())
>>> record.state, lift.last is record
('CLAMPING', True)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from lift_hydraulics.cell_link import CellLink, cell_io_values
from lift_hydraulics.emulator import EmulatorState, ScanRecord, scan
from lift_hydraulics.interlock import Command, InterlockConfig
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.sequence import Phase, SequenceState, command_in_cell, next_command, wants_motion

#: The sequence's phases in which it asks for nothing more.
SEQUENCE_OVER = (Phase.DONE, Phase.ABORTED)


@dataclass
class LiftScan:
    """The emulated machine, the automatic sequence and the last scan's record (None before the first scan)."""

    params: LiftParams
    config: InterlockConfig
    emu: EmulatorState = field(default_factory=EmulatorState)
    seq: SequenceState = field(default_factory=SequenceState)
    last: ScanRecord | None = None

    @classmethod
    def at_rest(cls, params: LiftParams, *, automatic: bool | None = None) -> LiftScan:
        """The lift at home, unclamped, before its first scan; its sequence waits to run when ``automatic``
        (``params.auto_sequence`` when None), else is over before it began."""
        automatic = params.auto_sequence if automatic is None else automatic
        return cls(
            params, InterlockConfig.from_params(params), seq=SequenceState() if automatic else SequenceState(Phase.DONE)
        )

    def step(
        self,
        t_s: float,
        dt_s: float,
        command: Command,
        *,
        estop: bool,
        faults: frozenset[Fault],
        link: CellLink | None = None,
        refusal: str | None = None,
    ) -> ScanRecord:
        """One scan at ``t_s`` (s) advancing ``dt_s`` (s): ``command`` from the operator, ``estop`` the lift's own
        E-stop, ``link`` the cell's outputs of the previous tick (None outside a cell), ``refusal`` a reason
        the caller refused a command for (kept on the record)."""
        if link is not None:
            if link.reset:
                command = Command.RESET  # the cell's reset resets the lift
            self.seq, command, cell_refusal = command_in_cell(command, self.seq, t_s, self.last, self.params, link)
            refusal = refusal or cell_refusal
            estop = estop or link.estop
        elif command is Command.NONE:
            self.seq, command = next_command(self.seq, t_s, self.last, self.params)
        self.emu, record = scan(replace(self.emu, t=t_s), command, estop, faults, self.params, self.config, dt_s)
        if refusal is not None:
            record = replace(record, refused=refusal)
        self.last = record
        return record

    def cell_io(self, asked: bool) -> list[float]:
        """The lift's ``lift/cell_io`` values after a scan (:func:`cell_link.cell_io_values`); ``asked``: the
        operator asked for motion this scan."""
        assert self.last is not None, "cell_io before the first scan"
        return cell_io_values(
            self.last, wants_motion(self.seq) or asked, self.seq.phase in SEQUENCE_OVER, self.emu.plant.position_m
        )
