"""The faults that can be injected into the lift emulator, and what each does to the plant.

=====================  ==========================================================================
fault                  effect in :mod:`lift_hydraulics.hydraulics`
=====================  ==========================================================================
supply_pressure_loss   the pump delivers no flow: no cylinder moves, the check valves lock
b2_chatter             the B2 contact bounces: its signal toggles every scan
b2_stuck_open          B2 reads open whatever the clamp pressure
b2_stuck_closed        B2 reads made whatever the clamp pressure
a1_stuck_closed        A1 reads made whatever the position
a1_stuck_open          A1 reads open whatever the position
power_loss             control power and pump are off: every coil drops, no flow, the PLC stops
overload               the load grows to ``overload_kg``: raising stalls at the relief pressure
clamp_leak             a clamp seal leaks: fed clamp pressure settles below the B2 reset point,
                       and unfed (locked) clamp pressure decays
=====================  ==========================================================================
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import Enum

from lift_hydraulics.errors import FaultNameError


class Fault(str, Enum):
    """An injectable fault; the value is the name used in scenarios, parameters and JSON."""

    SUPPLY_PRESSURE_LOSS = "supply_pressure_loss"
    B2_CHATTER = "b2_chatter"
    B2_STUCK_OPEN = "b2_stuck_open"
    B2_STUCK_CLOSED = "b2_stuck_closed"
    A1_STUCK_CLOSED = "a1_stuck_closed"
    A1_STUCK_OPEN = "a1_stuck_open"
    POWER_LOSS = "power_loss"
    OVERLOAD = "overload"
    CLAMP_LEAK = "clamp_leak"


FAULT_NAMES: tuple[str, ...] = tuple(f.value for f in Fault)


def parse_fault(name: object, *, where: str = "fault") -> Fault:
    """The :class:`Fault` named ``name``; an unknown name raises :class:`FaultNameError` listing the known ones.

    >>> parse_fault("overload")
    <Fault.OVERLOAD: 'overload'>
    """
    try:
        return Fault(name)
    except ValueError:
        raise FaultNameError(f"{where} {name!r} is not a known fault: must be one of {', '.join(FAULT_NAMES)}") from None


def parse_fault_list(text: str, *, where: str = "inject_faults") -> frozenset[Fault]:
    """Comma-separated fault names (blank allowed) -> a fault set.

    >>> sorted(f.value for f in parse_fault_list("overload, clamp_leak"))
    ['clamp_leak', 'overload']
    >>> parse_fault_list("")
    frozenset()
    """
    names = [part.strip() for part in text.split(",") if part.strip()]
    return frozenset(parse_fault(n, where=where) for n in names)


def fault_names(faults: Iterable[Fault]) -> list[str]:
    """Sorted names, as written to JSON and diagnostics."""
    return sorted(f.value for f in faults)
