"""The exploration's abstract plant against the physical one (lift_hydraulics.hydraulics), scan by scan, where the
abstraction is delicate: a clamp pressure whose decay changes rate part-way through a pressure level."""

from __future__ import annotations

import bisect
from dataclasses import replace

import pytest

from lift_hydraulics import hydraulics, verification
from lift_hydraulics.coils import Coils
from lift_hydraulics.lift_faults import Fault

Q = 0.1  # the exploration's scan
CLAMPING = Coils(y2=True, pump=True)


def _level(ab: verification.Abstraction, pressure_pa: float) -> int:
    """The abstract level a physical pressure lies in."""
    return bisect.bisect_right(ab.levels_pa, pressure_pa) - 1


def _fed_then_locked(params, fed_scans: int, locked_scans: int) -> list[tuple[int, int]]:
    """Clamps in contact at full pressure with a leaking seal: ``fed_scans`` with Y2 on (fed through the leak),
    then the Y2 coil opens (locked, leaking). (abstract level, level of the physical pressure) after every scan."""
    ab = verification.abstraction(params, Q)
    a = verification.Plant(travel=ab.clamp_units, level=ab.top_level, b2_contact=True)
    r = hydraulics.PlantState(clamp_travel=1.0, clamp_pressure_pa=params.clamp_supply_pressure_pa, b2_contact=True)
    out = []
    for i in range(fed_scans + locked_scans):
        faults = frozenset({Fault.CLAMP_LEAK} | ({Fault.Y2_COIL_OPEN} if i >= fed_scans else set()))
        a = verification.plant_step(ab, a, CLAMPING, faults)
        r = hydraulics.step(r, CLAMPING, faults, params, Q)
        out.append((a.level, _level(ab, r.clamp_pressure_pa)))
    return out


def _mismatches(params) -> list[str]:
    """Every switch scan at which the abstraction departs from the physical plant: an abstract level more than one
    away from the physical pressure's, the hold pressure lost more than a scan earlier or later, or a fall from at
    or above B2's reset point to below the hold pressure in one scan (physically tau ln(2.8 / 2.44) = 0.138 s at
    the fastest leak, more than a scan)."""
    ab = verification.abstraction(params, Q)
    found = []
    for fed in range(1, 40):
        trace = _fed_then_locked(params, fed, 60)
        found += [f"fed {fed}, scan {i}: abstract level {a}, physical {r}" for i, (a, r) in enumerate(trace)
                  if abs(a - r) > 1]
        abstract = next(i for i, (a, _) in enumerate(trace) if a < ab.level_hold)
        physical = next(i for i, (_, r) in enumerate(trace) if r < ab.level_hold)
        if abs(abstract - physical) > 1:
            found.append(f"fed {fed}: hold lost at abstract scan {abstract}, physical {physical}")
        levels = [ab.top_level] + [a for a, _ in trace]
        found += [f"fed {fed}, scan {i}: from level {a} to {b} in one scan" for i, (a, b) in
                  enumerate(zip(levels, levels[1:])) if a >= ab.level_reset and b < ab.level_hold]
    return found


@pytest.mark.parametrize("leak_tau_s", [1.0, 5.0])  # the fastest seal leak of the range, and the default
def test_a_decay_changing_rate_tracks_the_physical_plant(leak_tau_s: float) -> None:
    """Y2's coil opens while the pump feeds a leaking clamp, after any number of scans: the pressure goes on from
    where the fed decay left it, at the locked leak's rate, scan by scan like the physical plant's."""
    params = replace(verification.configurations()["default"], clamp_leak_tau_s=leak_tau_s,
                     clamp_hold_factor=1.11)  # one 0.1 s scan into the fastest leak: exp(0.1) = 1.105
    assert _mismatches(params) == []


def test_the_comparison_fails_on_a_dwell_carried_over(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without the rescaling (the fed decay's dwell carried over unchanged, as before), the comparison fails."""
    params = replace(verification.configurations()["default"], clamp_leak_tau_s=1.0, clamp_hold_factor=1.11)
    monkeypatch.setattr(verification, "rescale_dwell", lambda ab, level, scans, old, new: scans)
    assert _mismatches(params)
