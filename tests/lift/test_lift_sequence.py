"""The automatic sequence's default timeline on sim time, on the pure emulator (what the node runs)."""

from __future__ import annotations

import pytest

from lift_hydraulics.emulator import EmulatorState, scan
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.interlock import InterlockConfig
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
    # clamp at 1.0 s; 1.57 s clamp travel + 0.2 s to the B2 set point + 0.1 s on-delay -> raise at 2.88 s;
    # 0.40 m at 0.0509 m/s = 7.85 s -> hold at 10.75 s; 10 s hold -> lower at 20.75 s;
    # 0.40 m at 0.0679 m/s = 5.9 s -> release at 26.65 s
    assert started[Phase.CLAMP] == pytest.approx(1.0)
    assert started[Phase.RAISE] == pytest.approx(2.88, abs=0.02)
    assert started[Phase.HOLD] == pytest.approx(10.75, abs=0.02)
    assert started[Phase.LOWER] == pytest.approx(started[Phase.HOLD] + P.seq_hold_s, abs=1e-6)
    assert started[Phase.RELEASE] == pytest.approx(26.65, abs=0.02)
    assert started[Phase.DONE] == pytest.approx(26.66, abs=0.02)


def test_sequence_aborts_on_a_fault_and_never_resumes() -> None:
    started = run_sequence(20.0, frozenset({Fault.A1_STUCK_CLOSED}))
    assert Phase.ABORTED in started and Phase.HOLD not in started
