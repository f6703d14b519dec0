"""Hypothesis state machine over the real plant + interlock (the emulator), with up to two fault kinds in any
order at any scan, operator commands and the E-stop; the invariants of lift_hydraulics.invariants are checked on
the plant's physical state in every scan.

``make test`` runs 500 examples, derandomized; ``make verify`` sets ``LIFT_HYPOTHESIS_EXAMPLES`` higher.
"""

from __future__ import annotations

import os
from dataclasses import replace

from hypothesis import HealthCheck, settings, strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from lift_hydraulics.emulator import EmulatorState, scan
from lift_hydraulics.interlock import Command, InterlockConfig
from lift_hydraulics.invariants import Checker
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams

# A coarser scan keeps each example short; the cross-checks hold at 50 ms too.
PARAMS = replace(LiftParams(), scan_dt_s=0.05)
CONFIG = InterlockConfig.from_params(PARAMS)
EXAMPLES = int(os.environ.get("LIFT_HYPOTHESIS_EXAMPLES", "500"))
RUN = {"examples": 0, "scans": 0}


class LiftMachine(RuleBasedStateMachine):
    @initialize(kinds=st.lists(st.sampled_from(list(Fault)), max_size=2, unique=True))
    def start(self, kinds: list[Fault]) -> None:
        self.kinds = kinds  # up to two fault kinds per run, each switched on and off at will
        self.emu = EmulatorState()
        self.faults: frozenset[Fault] = frozenset()
        self.estop = False
        self.checker = Checker(PARAMS, PARAMS.scan_dt_s)
        RUN["examples"] += 1

    def _scan(self, command: Command) -> None:
        before = self.emu
        self.emu, record = scan(before, command, self.estop, self.faults, PARAMS, CONFIG, PARAMS.scan_dt_s)
        self.checker.scan(before, self.emu, record, command, self.faults)
        RUN["scans"] += 1

    @rule(command=st.sampled_from(list(Command)), scans=st.integers(1, 60))
    def hold(self, command: Command, scans: int) -> None:
        for _ in range(scans):
            self._scan(command)

    @rule(command=st.sampled_from([Command.CLAMP, Command.RELEASE, Command.RESET, Command.STOP, Command.ESTOP]),
          then=st.integers(0, 40))
    def press(self, command: Command, then: int) -> None:
        self._scan(command)
        for _ in range(then):
            self._scan(Command.NONE)

    @rule(which=st.integers(0, 1), active=st.booleans())
    def fault(self, which: int, active: bool) -> None:
        if which < len(self.kinds):
            kind = self.kinds[which]
            self.faults = self.faults | {kind} if active else self.faults - {kind}

    @rule(pressed=st.booleans())
    def estop_button(self, pressed: bool) -> None:
        self.estop = pressed

    @invariant()
    def position_within_stroke(self) -> None:
        assert 0.0 <= self.emu.plant.position_m <= PARAMS.stroke_m


LiftMachine.TestCase.settings = settings(max_examples=EXAMPLES, stateful_step_count=25, deadline=None,
                                         derandomize=True, suppress_health_check=[HealthCheck.too_slow])
TestLiftMachine = LiftMachine.TestCase


def test_the_machine_ran_every_example() -> None:
    """Runs after the machine in this module (same worker): the figure the README gives is what ran."""
    if RUN["examples"] == 0:
        TestLiftMachine("runTest").runTest()
    assert RUN["examples"] >= EXAMPLES
    print(f"hypothesis: {RUN['examples']} examples, {RUN['scans']} scans, every invariant held")
