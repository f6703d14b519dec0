"""The faults that can be injected into the lift emulator, and what each does to the plant.

=====================  ==========================================================================
fault                  effect in :mod:`lift_hydraulics.hydraulics`
=====================  ==========================================================================
supply_pressure_loss   the pump runs but delivers no flow: no cylinder moves, the check valves lock
power_loss             control power is off: the PLC stops, every coil drops, the pump contactor opens
b2_chatter             the B2 contact bounces: its signal toggles every scan
b2_stuck_open          B2 reads open whatever the clamp pressure
b2_stuck_closed        B2 reads made whatever the clamp pressure
a1_stuck_closed        A1 reads made whatever the position
a1_stuck_open          A1 reads open whatever the position
x1_frozen              the stroke transducer keeps reading the position it had when the fault began
p2_frozen              the clamp pressure transducer keeps reading the pressure it had when the fault began
overload               the platform carries ``overload_kg``: raising stalls at the relief pressure
clamp_leak             a clamp seal leaks: fed clamp pressure settles below the B2 reset point,
                       and locked clamp pressure decays
y2_coil_open           the Y2 (clamp) coil or its wire is open: the clamp valve stays centred whatever the PLC
                       drives, so the pilot checks keep the clamps where they are
=====================  ==========================================================================

Faults of the two analog transducers freeze their reading rather than break the wire: a broken
4-20 mA loop reads below 4 mA and is caught by any range check, a frozen but plausible reading
is the case the logic has to find by comparing channels.
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import Enum

from lift_hydraulics.errors import FaultNameError


class Fault(str, Enum):
    """An injectable fault; the value is the name used in scenarios, parameters and JSON."""

    SUPPLY_PRESSURE_LOSS = "supply_pressure_loss"
    POWER_LOSS = "power_loss"
    B2_CHATTER = "b2_chatter"
    B2_STUCK_OPEN = "b2_stuck_open"
    B2_STUCK_CLOSED = "b2_stuck_closed"
    A1_STUCK_CLOSED = "a1_stuck_closed"
    A1_STUCK_OPEN = "a1_stuck_open"
    X1_FROZEN = "x1_frozen"
    P2_FROZEN = "p2_frozen"
    OVERLOAD = "overload"
    CLAMP_LEAK = "clamp_leak"
    Y2_COIL_OPEN = "y2_coil_open"


FAULT_NAMES: tuple[str, ...] = tuple(f.value for f in Fault)

#: Faults of the machine's surroundings, which come and go (the supply returns, power returns); the
#: others are component faults that stay once they appear.
INTERMITTENT: frozenset[Fault] = frozenset({Fault.SUPPLY_PRESSURE_LOSS, Fault.POWER_LOSS})


def parse_fault(name: object, *, where: str = "fault") -> Fault:
    """The :class:`Fault` named ``name``; an unknown name raises :class:`FaultNameError` listing the known ones.

    >>> parse_fault("overload")
    <Fault.OVERLOAD: 'overload'>
    """
    try:
        return Fault(name)
    except ValueError:
        raise FaultNameError(
            f"{where} {name!r} is not a known fault: must be one of {', '.join(FAULT_NAMES)}"
        ) from None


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
