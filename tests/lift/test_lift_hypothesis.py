"""Hypothesis state machine over the real plant + interlock (emulator), checking the six invariants every scan."""

from __future__ import annotations

from dataclasses import replace

from hypothesis import settings, strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from lift_hydraulics import hydraulics
from lift_hydraulics.emulator import EmulatorState, ScanRecord, scan
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.interlock import LATCHED, Command, InterlockConfig, Mode
from lift_hydraulics.lift_params import LiftParams

# A coarser scan keeps each example short; the rules hold for any dt.
PARAMS = replace(LiftParams(), scan_dt_s=0.05)
CONFIG = InterlockConfig.from_params(PARAMS)
HOME_M = PARAMS.a1_made_below_m + PARAMS.home_tolerance_s * PARAMS.lower_speed_m_s


class LiftMachine(RuleBasedStateMachine):
    @initialize(kind=st.sampled_from([None, *Fault]))
    def start(self, kind: Fault | None) -> None:
        self.kind = kind  # the single-fault hypothesis: one fault kind per run, toggled at will
        self.emu = EmulatorState()
        self.faults: frozenset[Fault] = frozenset()
        self.estop = False
        self.needs_reset = False
        self.last: ScanRecord | None = None

    def _scan(self, command: Command) -> None:
        before = self.emu
        self.emu, rec = scan(self.emu, command, self.estop, self.faults, PARAMS, CONFIG, PARAMS.scan_dt_s)
        motion = rec.y1 or rec.yn1
        estop = rec.estop
        assert not (rec.y1 and rec.yn1), "1"
        if motion:
            assert rec.b2_debounced and rec.fault is None and not estop, "2"
        if hydraulics.clamped(before.plant, PARAMS) and not hydraulics.clamped(self.emu.plant, PARAMS):
            assert before.plant.position_m <= HOME_M, "3"
        latched = estop or rec.state == Mode.FAULT.value or Fault.POWER_LOSS in self.faults
        assert not (estop and motion), "4"
        assert not (motion and (self.needs_reset or Mode(rec.state) in LATCHED)), "5"
        reset_ok = command is Command.RESET and rec.refused is None and Fault.POWER_LOSS not in self.faults
        self.needs_reset = (self.needs_reset or latched) and not (reset_ok and not latched)
        if not rec.yn1:
            drop = before.plant.position_m - self.emu.plant.position_m
            assert drop <= PARAMS.check_valve_drift_m_s * PARAMS.scan_dt_s + 1e-12, "6"
        self.last = rec

    @rule(command=st.sampled_from(list(Command)), scans=st.integers(1, 120))
    def hold(self, command: Command, scans: int) -> None:
        for _ in range(scans):
            self._scan(command)

    @rule(command=st.sampled_from([Command.CLAMP, Command.RELEASE, Command.RESET, Command.STOP, Command.ESTOP]))
    def press(self, command: Command) -> None:
        self._scan(command)

    @rule(active=st.booleans())
    def fault(self, active: bool) -> None:
        if self.kind is not None:
            self.faults = frozenset({self.kind}) if active else frozenset()

    @rule(pressed=st.booleans())
    def estop_button(self, pressed: bool) -> None:
        self.estop = pressed

    @invariant()
    def position_within_stroke(self) -> None:
        assert 0.0 <= self.emu.plant.position_m <= PARAMS.stroke_m


LiftMachine.TestCase.settings = settings(max_examples=40, stateful_step_count=30, deadline=None)
TestLiftMachine = LiftMachine.TestCase
