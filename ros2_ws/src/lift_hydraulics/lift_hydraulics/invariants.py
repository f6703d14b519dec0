"""The safety invariants, judged every scan on the plant's physical fields and the operator's inputs alone.

They share no code with the plant or the interlock: the clamp force is worked out here, mu p A n
against m g, from the plant's clamp pressure and travel and the declared geometry; the E-stop, the
reset and the new commands are the operator's inputs, not what the logic made of them. The logic is
asked one thing only, for the rules on detection: whether it has reported a fault (a detection *is*
a report).

1. **clamped motion**: the main cylinder moves (beyond the declared drift) only while the clamps
   hold the load, before and after the scan;
2. **release at home**: the clamps travel back (open) only with the load at or below
   ``release_safe_height_m``;
3. **exclusive valves**: Y1 and YN1 are never driven together, nor Y2 and YN2;
4. **E-stop**: from an E-stop *input* (the button pressed, or the command) until a reset input with
   the button released, no coil and no pump is driven, the clamps do not travel and the load does
   not move; after that reset the same, until a new command (clamp, release, raise, lower);
5. **power return**: likewise from a loss of control power until a reset after it returned, then
   until a new command;
6. **no descent without YN1**: the load goes down (beyond the drift) only with YN1 driven and powered;
7. **hold at height**: the clamp force never falls below the load's weight with the load above
   ``release_safe_height_m`` unless a fault was reported once the margin was gone (the clamp
   pressure below the load's need times the declared ``clamp_hold_factor``) and before the hold
   was (with control power off then: by the first powered scan), and the report stands while the
   hold stays lost with the load up (a reset does not clear it): it is never lost unannounced;
8. **supply return**: from a return of the supply pressure until a new command, no coil and no
   pump is driven, the clamps do not travel and the load does not move (no unexpected start-up);
9. **detection**: with one component fault active (and a lost supply, whatever else), each of its
   demands (:data:`lift_hydraulics.detection.DEMANDS`) is met by a reported fault within its bound.

:func:`check` is the one implementation, for the scenarios and the Hypothesis machine (through
:class:`Checker`, on the real plant) and for the exhaustive exploration (on its abstract plant).
"""

from __future__ import annotations

import math
from collections.abc import Set
from dataclasses import dataclass

from lift_hydraulics.coils import Coils
from lift_hydraulics.detection import DEMANDS, Reading, holds
from lift_hydraulics.interlock import Command
from lift_hydraulics.lift_faults import INTERMITTENT, Fault
from lift_hydraulics.lift_params import LiftParams

#: A new command: after a reset (or a supply return) the lift may move again only once one of these is given.
NEW_COMMANDS = frozenset({Command.CLAMP, Command.RELEASE, Command.RAISE, Command.LOWER})
STANDARD_GRAVITY_M_S2 = 9.80665


@dataclass(frozen=True)
class Physics:
    """What the plant did in one scan, and what its sensors read at the scan's start."""

    position_before_m: float
    position_after_m: float
    travel_before: float  # clamp travel, 0 open .. 1 in contact
    travel_after: float
    clamp_before_pa: float
    clamp_after_pa: float
    coils: Coils  # what the PLC drives in this scan
    faults: frozenset[Fault]  # injected, as the plant has them
    b2: bool
    a1: bool
    x1_m: float
    p2_pa: float

    @property
    def powered(self) -> bool:
        return Fault.POWER_LOSS not in self.faults

    @property
    def supply(self) -> bool:
        return Fault.SUPPLY_PRESSURE_LOSS not in self.faults


@dataclass(frozen=True)
class Operator:
    """The operator's inputs in one scan: the E-stop (button pressed or E-stop command) and the command given."""

    estop: bool
    command: Command


@dataclass(frozen=True)
class Limits:
    """What the rules need of the parameters, worked out once: the clamp force per Pa, the load's weight, ..."""

    params: LiftParams
    dt_ns: int
    drift_m: float  # the most the held load may creep in a scan
    clamp_n_per_pa: float  # mu A n
    weight_n: float  # m g of the clamped workpiece
    bounds_ns: tuple[tuple[Fault, int, int], ...]  # (fault, demand index, bound ns)

    @classmethod
    def of(cls, params: LiftParams, dt_s: float) -> Limits:
        area_m2 = math.pi * params.clamp_bore_m**2 / 4.0
        bounds = tuple(
            (fault, i, round(bound.bound_s(params, dt_s) * 1e9))
            for fault, demands in DEMANDS.items()
            for i, bound in enumerate(demands)
        )
        return cls(
            params=params,
            dt_ns=round(dt_s * 1e9),
            drift_m=params.check_valve_drift_m_s * dt_s + 1e-12,
            clamp_n_per_pa=params.clamp_friction * area_m2 * params.clamp_count,
            weight_n=params.load_kg * STANDARD_GRAVITY_M_S2,
            bounds_ns=bounds,
        )

    def holding(self, travel: float, pressure_pa: float) -> bool:
        """The clamps in contact press hard enough that friction carries the workpiece: mu p A n >= m g."""
        return travel >= 1.0 and self.clamp_n_per_pa * pressure_pa >= self.weight_n


@dataclass(frozen=True)
class Watch:
    """The monitor's memory from scan to scan."""

    estop_stop: bool = False  # an E-stop input, not yet followed by a reset input with the button released
    estop_pending: bool = False  # ... reset, no new command since
    power_stop: bool = False  # control power lost, no reset since it returned
    power_pending: bool = False
    supply_lost: bool = False  # the supply was lost in the last scan
    supply_pending: bool = False  # the supply returned, no new command since
    margin_reported: bool = False  # the load is up, its hold margin gone, and a fault was reported since
    clocks: tuple[tuple[Fault, int, int], ...] = ()  # (fault, demand index, ns the demand has been there unreported)
    shown: frozenset[Fault] = frozenset()  # component faults whose demand has been there since they became active
    detected: frozenset[Fault] = frozenset()  # ... and reported since (a channel fault is reported once)


def _clocks(
    watch: Watch, physics: Physics, reported: bool, stopped: bool, limits: Limits
) -> tuple[tuple[tuple[Fault, int, int], ...], frozenset[Fault], frozenset[Fault], str | None]:
    """Rule 9: the demand clocks, the faults shown and detected, and a bound passed. Clocked: the one component
    fault active (two at once are beyond what a two-channel design must find), and a lost supply whatever else.

    A fault counts as detected once a fault is reported after its demand was first there (the interlock reports a
    channel fault once: its reset acknowledges it for as long as it lasts)."""
    components = physics.faults - INTERMITTENT
    checked = (components if len(components) == 1 else frozenset()) | (physics.faults & {Fault.SUPPLY_PRESSURE_LOSS})
    shown, detected = watch.shown & physics.faults, watch.detected & physics.faults
    checked -= detected
    if not checked:
        return (), shown, detected, None
    p = limits.params
    reading = Reading(
        coils=physics.coils,
        powered=physics.powered,
        supply=physics.supply,
        b2=physics.b2,
        a1=physics.a1,
        x1_m=physics.x1_m,
        p2_pa=physics.p2_pa,
        clamp_travel=physics.travel_before,
        clamp_pressure_pa=physics.clamp_before_pa,
    )
    before = {(f, i): ns for f, i, ns in watch.clocks}
    clocks = []
    for f, i, bound_ns in limits.bounds_ns:
        if f in checked and holds(DEMANDS[f][i].demand, reading, p):  # a demand that lapses starts from nothing
            shown |= {f}
            ns = before.get((f, i), 0) + (0 if stopped else limits.dt_ns)  # a stop pauses the clock
            if ns > bound_ns and not reported:
                return (
                    (),
                    shown,
                    detected,
                    (
                        f"9 detection: {f.value} not reported within {bound_ns / 1e9:.2f} s of "
                        f"its demand ({DEMANDS[f][i].demand.value})"
                    ),
                )
            clocks.append((f, i, ns))
    if reported:
        detected |= checked & shown
        clocks = [c for c in clocks if c[0] not in detected]
    return tuple(clocks), shown, detected, None


def check(
    physics: Physics, operator: Operator, reported: bool, watch: Watch, limits: Limits
) -> tuple[Watch, str | None]:
    """The monitor's next memory, and the first invariant the scan breaks (None if it breaks none).

    ``reported``: the PLC has a fault reported after this scan (latched, or recorded in a stop)."""
    c, p = physics.coils, limits.params
    moved = abs(physics.position_after_m - physics.position_before_m) > limits.drift_m
    descended = physics.position_before_m - physics.position_after_m > limits.drift_m
    travelled = physics.travel_after != physics.travel_before
    driven = c.y1 or c.yn1 or c.y2 or c.yn2 or c.pump
    anything = driven or travelled or moved
    new_command = physics.powered and operator.command in NEW_COMMANDS
    reset = physics.powered and operator.command is Command.RESET and not operator.estop
    # Rules 4, 5, 8: the restart interlocks, from the inputs and the plant alone.
    estop_stop = watch.estop_stop or operator.estop
    power_stop = watch.power_stop or not physics.powered
    supply_return = watch.supply_lost and physics.supply
    estop_pending = watch.estop_pending and not new_command
    power_pending = watch.power_pending and not new_command
    supply_pending = (watch.supply_pending or supply_return) and physics.supply and not new_command
    holding_before = limits.holding(physics.travel_before, physics.clamp_before_pa)
    holding_after = limits.holding(physics.travel_after, physics.clamp_after_pa)
    up = physics.position_after_m > p.release_safe_height_m
    unheld = up and not holding_after
    margin_gone = up and not limits.holding(physics.travel_after, physics.clamp_after_pa / p.clamp_hold_factor)
    broken = None
    if moved and not (holding_before and holding_after):
        broken = "1 clamped motion: the main cylinder moved while the clamps did not hold"
    elif physics.travel_after < physics.travel_before and physics.position_before_m > p.release_safe_height_m:
        broken = f"2 release at home: the clamps opened {physics.position_before_m:.4f} m up"
    elif (c.y1 and c.yn1) or (c.y2 and c.yn2):
        broken = "3 exclusive valves: Y1 with YN1, or Y2 with YN2"
    elif (estop_stop or estop_pending) and anything:
        broken = "4 E-stop: a coil, the pump, the clamps or the load moved after an E-stop input" + (
            ", before a new command" if not estop_stop else ""
        )
    elif (power_stop or power_pending) and anything:
        broken = "5 power return: a coil, the pump, the clamps or the load moved after a loss of control power" + (
            ", before a new command" if not power_stop else ""
        )
    elif descended and not (c.yn1 and physics.powered):
        broken = "6 no descent without YN1: the load went down with YN1 closed"
    elif unheld and not reported and physics.powered:  # reported before the hold went, and the report stands
        broken = (
            f"7 hold at height: the clamps stopped holding the load {physics.position_after_m:.4f} m up "
            f"({physics.clamp_after_pa / 1e6:.3f} MPa) and no fault was reported"
        )
    elif supply_pending and anything:
        broken = (
            "8 supply return: a coil, the pump, the clamps or the load moved after the supply returned, "
            "before a new command"
        )
    clocks, shown, detected, late = _clocks(watch, physics, reported, estop_stop or power_stop, limits)
    broken = broken or late
    if estop_stop and reset and watch.estop_stop:
        estop_stop, estop_pending = False, True
    if power_stop and physics.powered and reset and watch.power_stop:
        power_stop, power_pending = False, True
    return Watch(
        estop_stop=estop_stop,
        estop_pending=estop_pending and not estop_stop,
        power_stop=power_stop,
        power_pending=power_pending and not power_stop,
        supply_lost=not physics.supply,
        supply_pending=supply_pending,
        margin_reported=margin_gone and (watch.margin_reported or reported),
        clocks=clocks,
        shown=shown,
        detected=detected,
    ), broken


class InvariantError(AssertionError):
    """An invariant broke: the message names it, the scan time and the scan."""


class Checker:
    """Checks every scan of an emulator run: ``checker.scan(physics, operator, reported, t)``."""

    def __init__(self, params: LiftParams, dt: float) -> None:
        self.limits = Limits.of(params, dt)
        self.watch = Watch()
        self.scans = 0

    def scan(self, physics: Physics, operator: Operator, reported: bool, t: float, detail: object = "") -> None:
        self.watch, broken = check(physics, operator, reported, self.watch, self.limits)
        self.scans += 1
        if broken is not None:
            raise InvariantError(f"invariant {broken} at t = {t:.3f} s: {detail}")


def physics_of_scan(
    before_plant, after_plant, coils: Coils, faults: Set[Fault], b2: bool, a1: bool, x1_m: float, p2_pa: float
) -> Physics:
    """The physical facts of one scan of the real plant (:class:`lift_hydraulics.hydraulics.PlantState` fields)."""
    return Physics(
        position_before_m=before_plant.position_m,
        position_after_m=after_plant.position_m,
        travel_before=before_plant.clamp_travel,
        travel_after=after_plant.clamp_travel,
        clamp_before_pa=before_plant.clamp_pressure_pa,
        clamp_after_pa=after_plant.clamp_pressure_pa,
        coils=coils,
        faults=frozenset(faults),
        b2=b2,
        a1=a1,
        x1_m=x1_m,
        p2_pa=p2_pa,
    )
