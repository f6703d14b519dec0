"""How soon the interlock must report each single fault: the bounds the fault table gives, from the parameters.

A fault may stay hidden until the lift does what shows it (ISO 13849-1 category 3: a single fault is
detected at or before the next demand of the safety function). Each fault kind has one or more
*demands*, each a condition on what the plant's sensors read and what the PLC drives, and the
longest the interlock may take, once the demand is there, to report a fault (latch one, or record
one in a stop). :mod:`lift_hydraulics.invariants` (rule 9) clocks every demand of the one component
fault active and fails a run in which a bound passes unreported; the fault table
(:mod:`lift_hydraulics.fault_table`) prints the bounds and measures the worst time to detect over
the declared ranges.

Every bound is in whole scans of ``dt``: two scans more than the monitor's own time (the scan that
reads the demand and the scan that latches). Nothing here imports the interlock or the plant.

>>> from lift_hydraulics.lift_params import LiftParams
>>> p = LiftParams()
>>> [round(d.bound_s(p, 0.01), 3) for d in DEMANDS[Fault.SUPPLY_PRESSURE_LOSS]]
[0.01]
>>> [round(d.bound_s(p, 0.01), 3) for d in DEMANDS[Fault.X1_FROZEN]]  # home channels: 0.2 s; motion: stall 0.5 s
[0.22, 0.52]
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

from lift_hydraulics import design
from lift_hydraulics.coils import Coils
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams


class Demand(str, Enum):
    """A condition that shows a fault to the interlock, on the sensors' readings and the coils driven."""

    PUMP_WITHOUT_SUPPLY = "the pump runs while the supply is lost"
    CLAMP_CHANNELS_CONTRADICT = "B2 made with P2 below its reset point, or open with P2 above its set point"
    HOME_CHANNELS_CONTRADICT = "A1 made with X1 above home, or open with X1 below A1's switch point"
    MOTION_DRIVEN = "Y1 or YN1 is driven"
    RAISE_DRIVEN = "Y1 is driven"
    CLAMPS_FED = "Y2 feeds the clamps in contact"
    CLAMPS_SHORT = "Y2 is driven with the clamps short of contact or of B2's set point"


@dataclass(frozen=True)
class Reading:
    """One scan as the demands see it: what the sensors read, the plant's clamps, the coils driven, and whether
    control power and the supply are there."""

    coils: Coils
    powered: bool
    supply: bool
    b2: bool
    a1: bool
    x1_m: float
    p2_pa: float
    clamp_travel: float  # 0 open .. 1 in contact
    clamp_pressure_pa: float


def holds(demand: Demand, r: Reading, p: LiftParams) -> bool:
    """Whether ``demand`` is there in the scan ``r``."""
    c = r.coils
    if not r.powered:
        return False  # the PLC is off: nothing can be demanded of it
    if demand is Demand.PUMP_WITHOUT_SUPPLY:
        return c.pump and not r.supply
    if demand is Demand.CLAMP_CHANNELS_CONTRADICT:
        return (r.p2_pa < p.b2_reset_pa - p.p2_tolerance_pa) if r.b2 else (r.p2_pa > p.b2_set_pa + p.p2_tolerance_pa)
    if demand is Demand.HOME_CHANNELS_CONTRADICT:
        return (
            (r.x1_m > p.a1_made_below_m + p.x1_tolerance_m) if r.a1 else (r.x1_m < p.a1_made_below_m - p.x1_tolerance_m)
        )
    if demand is Demand.MOTION_DRIVEN:
        return c.y1 or c.yn1
    if demand is Demand.RAISE_DRIVEN:
        return c.y1
    if demand is Demand.CLAMPS_FED:
        return c.y2 and c.pump and r.supply and r.clamp_travel >= 1.0
    if demand is Demand.CLAMPS_SHORT:
        return c.y2 and (r.clamp_travel < 1.0 or r.clamp_pressure_pa < p.b2_set_pa)
    raise AssertionError(demand)  # programming error


def leak_fed_s(p: LiftParams) -> float:
    """From full clamp pressure, fed through the leak towards its steady pressure at ``clamp_leak_tau_s``, to the fed
    clamps' least pressure, s (the steady pressure lies below it: a cross-check of :class:`LiftParams`)."""
    supply = p.clamp_supply_pressure_pa
    return design.lag_time(supply, p.clamp_leak_pressure_ratio * supply, p.clamp_feed_min_pa, p.clamp_leak_tau_s)


@dataclass(frozen=True)
class Bound:
    """A demand and the longest the interlock may take to report the fault once it is there."""

    demand: Demand
    monitor_s: Callable[[LiftParams], float]  # the monitor's own time, s
    text: str  # the bound as the fault table says it

    def bound_s(self, p: LiftParams, dt_s: float) -> float:
        """The bound in s for scans of ``dt_s``: whole scans, two more than the monitor's time (none for a one-scan
        check)."""
        own = self.monitor_s(p)
        return dt_s if own == 0.0 else (math.ceil(own / dt_s - 1e-9) + 2) * dt_s


def _zero(_: LiftParams) -> float:
    return 0.0


def _clamp_disc(p: LiftParams) -> float:
    return p.clamp_discrepancy_s


def _home_disc(p: LiftParams) -> float:
    return p.home_discrepancy_s


def _stall(p: LiftParams) -> float:
    return p.stall_time_s


_CHANNELS = Bound(Demand.CLAMP_CHANNELS_CONTRADICT, _clamp_disc, "clamp_discrepancy_s")
_HOME = Bound(Demand.HOME_CHANNELS_CONTRADICT, _home_disc, "home_discrepancy_s")

#: Every component fault's demands and bounds (power loss stops the PLC itself: nothing to detect).
DEMANDS: dict[Fault, tuple[Bound, ...]] = {
    Fault.SUPPLY_PRESSURE_LOSS: (Bound(Demand.PUMP_WITHOUT_SUPPLY, _zero, "the next scan"),),
    Fault.POWER_LOSS: (),
    Fault.B2_CHATTER: (_CHANNELS,),  # while it contradicts P2; chatter agreeing every other scan shows nothing
    Fault.B2_STUCK_OPEN: (_CHANNELS,),
    Fault.B2_STUCK_CLOSED: (_CHANNELS,),
    Fault.A1_STUCK_CLOSED: (_HOME,),
    Fault.A1_STUCK_OPEN: (_HOME,),
    Fault.X1_FROZEN: (_HOME, Bound(Demand.MOTION_DRIVEN, _stall, "stall_time_s")),
    Fault.P2_FROZEN: (_CHANNELS,),
    Fault.OVERLOAD: (Bound(Demand.RAISE_DRIVEN, _stall, "stall_time_s"),),
    Fault.CLAMP_LEAK: (
        Bound(
            Demand.CLAMPS_FED,
            lambda p: max(leak_fed_s(p), p.clamp_timeout_s) + p.clamp_feed_time_s,
            "the leak's fed decay to the feed monitor's point (or the clamp watchdog), plus clamp_feed_time_s",
        ),
    ),
    Fault.Y2_COIL_OPEN: (Bound(Demand.CLAMPS_SHORT, lambda p: p.clamp_timeout_s, "the clamp watchdog"),),
}
