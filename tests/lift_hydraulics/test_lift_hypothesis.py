"""Hypothesis state machines over the real plant + interlock (the emulator), with up to two fault kinds in any
order at any scan, power and supply lost and back at any scan, operator commands and the E-stop; the invariants
of lift_hydraulics.invariants are checked on the plant's physical state in every scan.

``LiftMachine`` runs at the default parameters (50 ms scans). ``DrawnLiftMachine`` draws a whole parameter set
first, within the declared ranges, that the cross-checks of :class:`LiftParams` accept (the scan from 1 ms to
the 0.1 s top, the drift, the leak's ratio and time constant, the stall travel, the load up to near the stall load
on clamps that hold it, every timing parameter), and then a random scenario on it.

``make test`` runs 300 + 150 examples, derandomized; ``make verify`` sets ``LIFT_HYPOTHESIS_EXAMPLES`` higher
(for each machine).
"""

from __future__ import annotations

import math
import os
from dataclasses import replace

from hypothesis import HealthCheck, assume, settings, strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule
from youbot_core.declared_params import fields_of, from_mapping, to_mapping
from youbot_core.errors import ConfigError

from lift_hydraulics import design
from lift_hydraulics.emulator import EmulatorState, scan
from lift_hydraulics.interlock import Command, InterlockConfig
from lift_hydraulics.invariants import Checker
from lift_hydraulics.lift_faults import INTERMITTENT, Fault
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import check_scan
from lift_hydraulics.verification import nearest_valid

# A coarser scan keeps each example short; the cross-checks hold at 50 ms too.
PARAMS = replace(LiftParams(), scan_dt_s=0.05)
EXAMPLES = int(os.environ.get("LIFT_HYPOTHESIS_EXAMPLES", "300"))
DRAWN_EXAMPLES = int(os.environ.get("LIFT_HYPOTHESIS_EXAMPLES", "150"))
RUN = {"examples": 0, "scans": 0, "drawn": 0, "refused": 0}
COMPONENTS = [f for f in Fault if f not in INTERMITTENT]


class LiftMachine(RuleBasedStateMachine):
    params = PARAMS

    def _begin(self, kinds: list[Fault]) -> None:
        self.kinds = [*kinds, *sorted(INTERMITTENT)]  # up to two component faults, and power and supply
        self.config = InterlockConfig.from_params(self.params)
        self.emu = EmulatorState()
        self.faults: frozenset[Fault] = frozenset()
        self.estop = False
        self.checker = Checker(self.params, self.params.scan_dt_s)

    @initialize(kinds=st.lists(st.sampled_from(COMPONENTS), max_size=2, unique=True))
    def start(self, kinds: list[Fault]) -> None:
        self._begin(kinds)
        RUN["examples"] += 1

    def _scan(self, command: Command) -> None:
        before = self.emu
        dt = self.params.scan_dt_s
        self.emu, record = scan(before, command, self.estop, self.faults, self.params, self.config, dt)
        check_scan(self.checker, before, self.emu, record, self.faults, estop=self.estop, command=command)
        RUN["scans"] += 1

    def _scans(self, seconds: float) -> int:
        return max(1, min(200, round(seconds / self.params.scan_dt_s)))

    @rule(command=st.sampled_from(list(Command)), seconds=st.floats(0.0, 3.0))
    def hold(self, command: Command, seconds: float) -> None:
        for _ in range(self._scans(seconds)):
            self._scan(command)

    @rule(command=st.sampled_from([Command.CLAMP, Command.RELEASE, Command.RESET, Command.STOP, Command.ESTOP]),
          seconds=st.floats(0.0, 2.0))
    def press(self, command: Command, seconds: float) -> None:
        self._scan(command)
        for _ in range(self._scans(seconds) - 1):
            self._scan(Command.NONE)

    @rule(which=st.integers(0, 3), active=st.booleans())
    def fault(self, which: int, active: bool) -> None:
        if which < len(self.kinds):
            kind = self.kinds[which]
            self.faults = self.faults | {kind} if active else self.faults - {kind}

    @rule(pressed=st.booleans())
    def estop_button(self, pressed: bool) -> None:
        self.estop = pressed

    @invariant()
    def position_within_stroke(self) -> None:
        if hasattr(self, "emu"):
            assert 0.0 <= self.emu.plant.position_m <= self.params.stroke_m


def _stall_kg() -> float:
    p = LiftParams()
    return design.stall_load(p.relief_pressure_pa, p.back_pressure_pa, p.bore_m, p.rod_m, p.efficiency)


def _declared(name: str) -> tuple[float, float]:
    meta = fields_of(LiftParams)[name][1].metadata
    low = meta["ge"] if meta.get("ge") is not None else meta["gt"]
    high = meta["le"] if meta.get("le") is not None else meta["lt"]
    return low, high


#: Drawn over their whole declared ranges (a draw the cross-checks refuse is drawn again).
DRAWN = ("b2_on_delay_s", "clamp_discrepancy_s", "home_discrepancy_s", "clamp_timeout_factor", "stall_time_s",
         "lower_timeout_factor", "clamp_tau_s", "clamp_feed_time_s", "check_valve_drift_m_s",
         "clamp_leak_pressure_ratio", "clamp_leak_tau_s", "clamp_hold_factor", "line_tau_s")


@st.composite
def parameter_sets(draw) -> LiftParams:
    """A whole parameter set the cross-checks accept: the scan, the timings, the leak, the drift, the stall travel,
    and a load from none to near the stall load (the heavier ones on eight 50/25 mm clamps that hold them). Each
    value is drawn in its declared range and, where a cross-check with those drawn before refuses it, moved to the
    nearest value it accepts (:func:`lift_hydraulics.verification.nearest_valid`): the edges of what is allowed."""
    values = dict(to_mapping(LiftParams()))
    if draw(st.booleans()):
        values.update(clamp_bore_m=0.05, clamp_rod_m=0.025, clamp_count=8, clamp_flow_m3_s=5e-4,
                      overload_kg=round(1.01 * _stall_kg()))
        load = draw(st.floats(250.0, 0.999 * _stall_kg()))
    else:
        load = draw(st.floats(0.0, 260.0))
    drawn = {"scan_dt_s": draw(st.sampled_from([0.001, 0.005, 0.01, 0.02, 0.05, 0.1])), "load_kg": load,
             "stall_min_travel_m": draw(st.floats(1e-6, 0.02))}
    for name in DRAWN:
        low, high = _declared(name)
        drawn[name] = draw(st.floats(low, high, exclude_min=True, exclude_max=True)
                           | st.sampled_from([low + 1e-3 * (high - low), high - 1e-6 * (high - low)]))
    for name in draw(st.permutations(sorted(drawn))):
        values[name] = nearest_valid(values, name, drawn[name])
    try:
        return from_mapping(LiftParams, values)
    except ConfigError:  # a bisection that met a second boundary on its way (rare)
        RUN["refused"] += 1
        assume(False)
        raise


class DrawnLiftMachine(LiftMachine):
    @initialize(params=parameter_sets(), kinds=st.lists(st.sampled_from(COMPONENTS), max_size=2, unique=True))
    def start(self, params: LiftParams, kinds: list[Fault]) -> None:  # type: ignore[override]
        self.params = params
        self._begin(kinds)
        RUN["drawn"] += 1


_SETTINGS = dict(stateful_step_count=25, deadline=None, derandomize=True,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
LiftMachine.TestCase.settings = settings(max_examples=EXAMPLES, **_SETTINGS)
DrawnLiftMachine.TestCase.settings = settings(max_examples=DRAWN_EXAMPLES, **_SETTINGS)
TestLiftMachine = LiftMachine.TestCase
TestDrawnLiftMachine = DrawnLiftMachine.TestCase


def test_the_machines_ran_every_example() -> None:
    """Runs after the machines in this module (same worker): the figures the README gives are what ran."""
    if RUN["examples"] == 0:
        TestLiftMachine("runTest").runTest()
    if RUN["drawn"] == 0:
        TestDrawnLiftMachine("runTest").runTest()
    assert RUN["examples"] >= EXAMPLES and RUN["drawn"] >= DRAWN_EXAMPLES
    assert math.isfinite(RUN["scans"]) and RUN["scans"] > 0
    print(f"hypothesis: {RUN['examples']} examples at the defaults, {RUN['drawn']} on drawn parameter "
          f"sets ({RUN['refused']} refused by a cross-check and drawn again), {RUN['scans']} scans, every "
          "invariant held")
