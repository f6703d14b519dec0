"""The automatic sequence's default timeline on sim time, on the pure emulator (what the node runs)."""

from __future__ import annotations

import pytest

from lift_hydraulics import design
from lift_hydraulics.emulator import EmulatorState, scan
from lift_hydraulics.interlock import InterlockConfig
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.sequence import Phase, SequenceState, next_command

P = LiftParams()


def run_sequence(seconds: float, faults: frozenset[Fault] = frozenset()) -> dict[Phase, float]:
    config = InterlockConfig.from_params(P)
    emu, seq, last = EmulatorState(), SequenceState(), None
    started: dict[Phase, float] = {}
    for k in range(int(round(seconds / P.scan_dt_s))):
        t = k * P.scan_dt_s
        seq, command = next_command(seq, t, last, P)
        started.setdefault(seq.phase, t)
        emu, last = scan(emu, command, False, faults, P, config, P.scan_dt_s)
    return started


def test_default_timeline() -> None:
    started = run_sequence(30.0)
    # clamp at 1.0 s; 1.571 s clamp stroke + 0.246 s to the 3.2 MPa B2 set point + 0.1 s on-delay -> confirmed at
    # 2.92 s; the raise waits for the clamp feed proven: 0.315 s from contact to the fed monitor's 3.35 MPa, then
    # 0.2 s (clamp_feed_time_s) -> raise at 3.09 s; 0.40 m at 0.0509 m/s = 7.85 s -> hold at 10.94 s; 10 s hold ->
    # lower at 20.94 s; 0.40 m at 0.0679 m/s = 5.89 s -> release at 26.9 s; vent 29 ms + 1.178 s release stroke
    confirm = 1.0 + P.clamps.extend_s + P.clamp_build_s + P.b2_on_delay_s
    fed = 1.0 + P.clamps.extend_s + design.lag_time(0.0, P.clamp_supply_pressure_pa, P.clamp_feed_min_pa, P.clamp_tau_s)
    assert started[Phase.CLAMP] == pytest.approx(1.0)
    assert started[Phase.RAISE] == pytest.approx(max(confirm, fed + P.clamp_feed_time_s), abs=0.02)
    hold = started[Phase.RAISE] + P.working_height_m / P.main.extend_speed_m_s
    assert started[Phase.HOLD] == pytest.approx(hold, abs=0.02)
    assert started[Phase.LOWER] == pytest.approx(started[Phase.HOLD] + P.seq_hold_s, abs=1e-6)
    # lowering starts once the line reaches the 1.78 MPa counterbalance pilot pressure (25 ms), stops the scan
    # after A1 makes, and the sequence releases in the scan after that
    rise = design.lag_time(0.0, P.relief_pressure_pa, P.lower_pressure_pa(P.load_kg), P.line_tau_s)
    release = started[Phase.LOWER] + rise + (P.working_height_m - P.a1_made_below_m) / P.main.retract_speed_m_s
    assert started[Phase.RELEASE] == pytest.approx(release + 2 * P.scan_dt_s, abs=0.015)
    assert started[Phase.DONE] == pytest.approx(started[Phase.RELEASE] + P.release_s, abs=0.02)


def test_sequence_aborts_on_a_fault_and_never_resumes() -> None:
    started = run_sequence(20.0, frozenset({Fault.A1_STUCK_CLOSED}))
    assert Phase.ABORTED in started and Phase.HOLD not in started
