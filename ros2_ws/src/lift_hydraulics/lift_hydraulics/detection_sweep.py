"""The worst time to detect each fault over the declared parameter ranges, measured on the real plant.

For every configuration of :func:`configurations` (the defaults, and each parameter of :data:`SWEPT` at
the low and at the high end of its declared range, one at a time, moved to the nearest value the
cross-checks accept) and every fault kind, the automatic sequence (:mod:`lift_hydraulics.sequence`:
clamp, raise, hold, lower, release) runs on the emulator with the fault injected in each phase of
:data:`PHASES`; the invariants (:mod:`lift_hydraulics.invariants`) check every scan, and their
detection clocks (rule 9) give the longest a demand of the fault stood unreported. The worst over all
of them is the fault table's column (``lift-verify detection --json results/detection.json``, then
``lift-verify table --detection results/detection.json``); rule 9 holds it under the bound in every run.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from pathlib import Path

from lift_hydraulics.detection import DEMANDS
from lift_hydraulics.emulator import EmulatorState, scan
from lift_hydraulics.interlock import InterlockConfig
from lift_hydraulics.invariants import Checker
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import check_scan
from lift_hydraulics.sequence import Phase, SequenceState, next_command
from lift_hydraulics.verification import TIMING, _code_of, _range_end, nearest_valid
from youbot_core.declared_params import from_mapping, to_mapping

#: The parameters whose declared ranges are swept, one end at a time: the scan, every timing, the clamp and home
#: channels' points and tolerances, the leak, the line, the drift, the stall travel, the load and the flows. The
#: timings are the exploration's (:data:`~lift_hydraulics.verification.TIMING`).
SWEPT: tuple[str, ...] = (
    "scan_dt_s",
    *TIMING,
    "clamp_feed_margin_pa",
    "clamp_hold_factor",
    "clamp_leak_pressure_ratio",
    "clamp_leak_tau_s",
    "p2_tolerance_pa",
    "b2_set_pa",
    "b2_reset_pa",
    "x1_tolerance_m",
    "line_tau_s",
    "stall_min_travel_m",
    "check_valve_drift_m_s",
    "load_kg",
    "clamp_travel_m",
    "clamp_flow_m3_s",
    "supply_flow_m3_s",
)
#: Where in the cycle the fault begins: (phase, delay into it as a fraction of the phase's nominal time).
PHASES: tuple[tuple[Phase, float], ...] = (
    (Phase.WAIT, 0.0),
    (Phase.CLAMP, 0.5),
    (Phase.RAISE, 0.5),
    (Phase.HOLD, 0.0),
    (Phase.LOWER, 0.5),
    (Phase.RELEASE, 0.5),
)
#: The fault kinds measured (power loss stops the PLC itself: nothing to detect).
MEASURED: tuple[Fault, ...] = tuple(f for f in Fault if DEMANDS[f])


def configurations() -> dict[str, LiftParams]:
    """The defaults, and each parameter of :data:`SWEPT` at each end of its range (or the nearest valid value)."""
    base = to_mapping(LiftParams())
    out = {"defaults": LiftParams()}
    for name in SWEPT:
        for upper in (False, True):
            value = nearest_valid(base, name, _range_end(name, upper))
            if value != base[name]:
                out[f"{name} = {value:.6g}"] = from_mapping(LiftParams, {**base, name: value})
    return out


def _phase_s(params: LiftParams, phase: Phase) -> float:
    """A phase's nominal time, s."""
    return {
        Phase.WAIT: params.seq_start_s,
        Phase.CLAMP: params.clamps.extend_s,
        Phase.RAISE: params.working_height_m / params.main.extend_speed_m_s,
        Phase.HOLD: params.seq_hold_s,
        Phase.LOWER: params.working_height_m / params.main.retract_speed_m_s,
        Phase.RELEASE: params.release_s,
    }[phase]


@dataclass(frozen=True)
class Run:
    """One driven cycle: the fault, where it began, and the longest one of its demands stood unreported."""

    config: str
    fault: Fault
    phase: Phase
    worst_s: float
    bound_s: float  # the largest bound of the fault's demands in this configuration
    scans: int


def drive(params: LiftParams, fault: Fault, phase: Phase, delay: float, config: str = "") -> Run:
    """The automatic sequence with ``fault`` injected ``delay`` (a fraction of the phase's time) into ``phase``;
    the cycle holds at height for longer than the fault's bounds, and the run goes on that long after the
    sequence ends (done or aborted), so a demand has the time to be reported."""
    dt = params.scan_dt_s
    bounds = [b.bound_s(params, dt) for b in DEMANDS[fault]]
    params = replace(params, seq_hold_s=max(params.seq_hold_s, max(bounds) + 2.0), auto_sequence=True)
    config_ = InterlockConfig.from_params(params)
    checker = Checker(params, dt)
    emu, seq, last = EmulatorState(), SequenceState(), None
    faults: frozenset[Fault] = frozenset()
    injected_at, ended_at, worst_ns, k = None, None, 0, 0
    while ended_at is None or k * dt < ended_at + max(bounds) + 2.0:
        t = k * dt
        if injected_at is None and seq.phase is phase and t >= seq.since_s + delay * _phase_s(params, phase) - 1e-9:
            faults, injected_at = frozenset({fault}), t
        seq, command = next_command(seq, t, last, params)
        before = replace(emu, t=t)
        emu, last = scan(before, command, False, faults, params, config_, dt)
        check_scan(checker, before, emu, last, faults, estop=False, command=command)
        worst_ns = max([worst_ns, *(ns for f, _, ns in checker.watch.clocks if f is fault)])
        if ended_at is None and seq.phase in (Phase.DONE, Phase.ABORTED):
            ended_at = t
        k += 1
        if k * dt > 3600.0:  # a cycle that never ends: the sequence waits on something that never comes
            break
    return Run(config, fault, phase, worst_ns / 1e9, max(bounds), k)


def fingerprint() -> str:
    """A hash of the code the measurement runs (docstrings and comments aside), as for the exploration."""
    here = Path(__file__).parent
    modules = (
        "interlock",
        "invariants",
        "detection",
        "lift_params",
        "lift_faults",
        "coils",
        "design",
        "hydraulics",
        "emulator",
        "sequence",
        "scenario",
        "detection_sweep",
    )
    return hashlib.sha256(
        "\n".join(_code_of((here / f"{m}.py").read_text(encoding="utf-8")) for m in modules).encode()
    ).hexdigest()[:16]


def row_of(r: Run) -> dict:
    return {
        "config": r.config,
        "fault": r.fault.value,
        "phase": r.phase.value,
        "worst_s": round(r.worst_s, 6),
        "bound_s": round(r.bound_s, 6),
        "scans": r.scans,
        "code": fingerprint(),
    }
