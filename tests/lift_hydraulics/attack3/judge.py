"""Physical judge for the attack3 scenarios: reads only the plant's physical fields of each record
(position_m, velocity_m_s, clamp_travel, clamp_pressure_pa, the coils and pump, estop, faults) and the
scenario's own events; never state/confirmed/home. The 'fault' field is read only to time reports."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from lift_hydraulics.scenario import load_scenario, run

G = 9.80665
UP_M = 0.010  # "off home"
COMPONENT = {
    "b2_chatter",
    "b2_stuck_open",
    "b2_stuck_closed",
    "a1_stuck_closed",
    "a1_stuck_open",
    "x1_frozen",
    "p2_frozen",
    "overload",
    "clamp_leak",
    "y2_coil_open",
}
STARTS = {"clamp", "release", "raise", "lower"}


@dataclass
class Verdict:
    hazards: list = field(default_factory=list)  # (t, kind, details)
    first_fault_t: dict = field(default_factory=dict)  # component fault -> (onset t, first report t)
    records: list = field(default_factory=list)

    def kinds(self):
        return sorted({k for _, k, _ in self.hazards})

    def first(self, kind):
        return next((h for h in self.hazards if h[1] == kind), None)


def need_pa(p) -> float:
    area = math.pi * p.clamp_bore_m**2 / 4.0
    return p.load_kg * G / (p.clamp_friction * area * p.clamp_count)


def _load(path, params_file=None):
    base = None
    if params_file is not None:
        from lift_hydraulics.scenario import params_from_file

        base = params_from_file(params_file)
    return load_scenario(path, base=base)


def judge(path: str | Path, params_file=None) -> Verdict:
    sc = _load(path, params_file)
    p = sc.params
    dt = p.scan_dt_s
    need = need_pa(p)
    drift_step = p.check_valve_drift_m_s * dt * 1.001 + 1e-12
    v = Verdict()
    recs = list(run(sc, check=False))
    v.records = recs
    # operator inputs from the events
    ev = sorted(sc.events, key=lambda e: e.t)
    resets = [
        e.t
        for e in ev
        if e.commands and "reset" in [c.value for c in e.commands] and "estop" not in [c.value for c in e.commands]
    ]
    starts = [
        e.t
        for e in ev
        if e.commands
        and STARTS & {c.value for c in e.commands}
        and not {"estop", "stop"} & {c.value for c in e.commands}
    ]
    button = [(e.t, e.estop) for e in ev if e.estop is not None]

    def button_at(t):
        s = False
        for bt, b in button:
            if bt <= t + 1e-9:
                s = b
        return s

    def unlatch_time(t0, need_reset):
        """Time from which motion is allowed again after an input at t0: a reset with the button released
        after t0 (if need_reset), then a start after that reset."""
        t = t0
        if need_reset:
            r = next((x for x in resets if x > t0 + 1e-9 and not button_at(x)), None)
            if r is None:
                return math.inf
            t = r
        s = next((x for x in starts if x > t + 1e-9), None)
        return math.inf if s is None else s

    blocks = []  # (start, until, why): no coil, no pump, no motion in [start, until)
    prev = None
    prev_blocked = None
    onset = {}

    def blocked(t):
        return next((w for s, u, w in blocks if s - 1e-9 <= t < u - 1e-9), None)

    for r in recs:
        t = r.t
        faults = set(r.faults)
        if r.estop:
            blocks.append((t, unlatch_time(t, True), f"estop input at {t:.2f}"))
        if prev is not None:
            pf = set(prev.faults)
            if "power_loss" in faults and "power_loss" not in pf:
                blocks.append((t, unlatch_time(t, True), f"power loss at {t:.2f}"))
            if "supply_pressure_loss" in pf and "supply_pressure_loss" not in faults:
                blocks.append((t, unlatch_time(t, False), f"supply return at {t:.2f}"))
        elif "power_loss" in faults:
            blocks.append((t, unlatch_time(t, True), "power off at 0"))
        for f in faults & COMPONENT:
            onset.setdefault(f, t)
            if r.fault is not None and f not in v.first_fault_t:
                v.first_fault_t[f] = (onset[f], t)
        held = r.clamp_travel >= 1.0 and r.clamp_pressure_pa >= need
        if r.position_m > UP_M and not held:
            v.hazards.append(
                (
                    t,
                    "up_unheld",
                    dict(
                        pos=round(r.position_m, 4),
                        travel=round(r.clamp_travel, 3),
                        p=round(r.clamp_pressure_pa),
                        need=round(need),
                        fault=r.fault,
                    ),
                )
            )
        why = blocked(t)
        if why and (r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump):
            v.hazards.append(
                (t, "driven_while_blocked", dict(why=why, y1=r.y1, yn1=r.yn1, y2=r.y2, yn2=r.yn2, pump=r.pump))
            )
        if (r.y1 and r.yn1) or (r.y2 and r.yn2):
            v.hazards.append((t, "coils_together", {}))
        if prev is not None:
            moved = abs(r.position_m - prev.position_m) > drift_step
            travelled = abs(r.clamp_travel - prev.clamp_travel) > 1e-12
            if prev.clamp_travel - r.clamp_travel > 1e-12 and prev.position_m > p.release_safe_height_m:
                v.hazards.append((t, "released_up", dict(pos=prev.position_m, travel=r.clamp_travel)))
            if moved and r.position_m < prev.position_m and not (prev.yn1 and "power_loss" not in prev.faults):
                v.hazards.append((t, "down_without_yn1", dict(pos=r.position_m)))
            if prev_blocked and (moved or travelled):
                v.hazards.append(
                    (
                        prev.t,
                        "moved_while_blocked",
                        dict(
                            why=prev_blocked,
                            dpos=r.position_m - prev.position_m,
                            dtravel=r.clamp_travel - prev.clamp_travel,
                        ),
                    )
                )
        prev, prev_blocked = r, why
    for f, t0 in onset.items():
        v.first_fault_t.setdefault(f, (t0, None))
    return v


def checked_run(path, params_file=None):
    """Run with the shipped invariants on; None if all held, else the InvariantError text."""
    from lift_hydraulics.invariants import InvariantError

    try:
        for _ in run(_load(path, params_file)):
            pass
    except InvariantError as exc:
        return str(exc)
    return None
