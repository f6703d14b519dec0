"""The safety invariants, checked every scan on the plant's physical state (never on what the logic believes).

1. **clamped motion**: the main cylinder moves (beyond the check valve's drift) only while the
   clamps physically hold the workpiece, before and after the scan (mu p A n >= m g);
2. **release at home**: the clamps open (release line pressurised, or clamp travel going back)
   only with the load physically at or below ``release_safe_height_m``;
3. **exclusive valves**: Y1 and YN1 are never driven together, nor Y2 and YN2;
4. **E-stop**: from an E-stop until a reset no coil and no pump is driven, the clamps do not
   travel and the load does not move; after the reset the same until a new command;
5. **power return**: likewise from a loss of control power until a reset, then until a new command;
6. **no descent without YN1**: the load goes down (beyond the drift) only with YN1 physically open.

:class:`Truth` is what the plant did in one scan; :func:`truth_of_scan` takes it from the real
emulator, the exhaustive exploration builds it from its abstract plant. :func:`check` is the one
implementation of the invariants for both.
"""

from __future__ import annotations

from collections.abc import Set
from dataclasses import dataclass
from typing import NamedTuple

from lift_hydraulics import hydraulics
from lift_hydraulics.coils import Coils
from lift_hydraulics.emulator import EmulatorState, ScanRecord, coils_of
from lift_hydraulics.interlock import Command, Mode
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams

#: A new command: after a reset the lift may move again only once one of these is accepted.
NEW_COMMANDS = frozenset({Command.CLAMP, Command.RELEASE, Command.RAISE, Command.LOWER})


@dataclass(frozen=True)
class Truth:
    """The physical facts of one scan."""

    position_before_m: float
    position_after_m: float
    clamps_hold_before: bool
    clamps_hold_after: bool
    releasing: bool  # the release line pilots the clamp checks open
    clamp_travel_before: float
    clamp_travel_after: float
    yn1_acting: bool  # the lowering valve is physically open (coil driven, powered)
    drift_m: float  # the most the held load may creep in this scan
    release_safe_height_m: float


@dataclass(frozen=True)
class ScanFacts:
    """What the PLC did in the scan: its coils, the operator's inputs and its answer."""

    coils: Coils
    estop: bool
    powered: bool
    command: Command
    refused: str | None
    mode: Mode  # after the scan


@dataclass(frozen=True)
class Watch:
    """The invariant monitor's memory: a stop (E-stop or power loss) not yet reset, and a reset not yet
    followed by a new command."""

    stopped: bool = False
    reset_pending: bool = False


class FactsKey(NamedTuple):
    """All that :func:`check` uses of a scan's :class:`ScanFacts`: two scans with equal keys (and equal truth and
    memory) are checked alike, so the exhaustive exploration checks one input of each class."""

    y1: bool
    yn1: bool
    y2: bool
    yn2: bool
    pump: bool
    estop: bool
    powered: bool
    new_command: bool  # a new command was accepted (it ends a pending reset)
    reset: bool  # a reset was accepted into HELD or UNCLAMPED


def facts_key(facts: ScanFacts) -> FactsKey:
    """The class of ``facts`` for :func:`check`."""
    accepted = facts.refused is None and facts.powered
    c = facts.coils
    return FactsKey(c.y1, c.yn1, c.y2, c.yn2, c.pump, facts.estop, facts.powered,
                    accepted and facts.command in NEW_COMMANDS,
                    accepted and facts.command is Command.RESET and facts.mode in (Mode.HELD, Mode.UNCLAMPED))


def check(truth: Truth, facts: ScanFacts | FactsKey, watch: Watch) -> tuple[Watch, str | None]:
    """The monitor's next memory, and the first invariant the scan breaks (None if it breaks none)."""
    f = facts if isinstance(facts, FactsKey) else facts_key(facts)
    moved = abs(truth.position_after_m - truth.position_before_m) > truth.drift_m
    descended = truth.position_before_m - truth.position_after_m > truth.drift_m
    travelled = truth.clamp_travel_after != truth.clamp_travel_before
    stopped = watch.stopped or f.estop or not f.powered
    pending = watch.reset_pending and not f.new_command
    broken = None
    if moved and not (truth.clamps_hold_before and truth.clamps_hold_after):
        broken = "1 clamped motion: the main cylinder moved while the clamps did not hold"
    elif (truth.releasing or truth.clamp_travel_after < truth.clamp_travel_before) \
            and truth.position_before_m > truth.release_safe_height_m:
        broken = f"2 release at home: the clamps opened {truth.position_before_m:.4f} m up"
    elif (f.y1 and f.yn1) or (f.y2 and f.yn2):
        broken = "3 exclusive valves: Y1 with YN1, or Y2 with YN2"
    elif (stopped or pending) and (f.y1 or f.yn1 or f.y2 or f.yn2 or f.pump or travelled or moved):
        what = "an E-stop or power loss" if stopped else "a reset, before a new command"
        broken = f"4/5 restart: a coil, the pump, the clamps or the load moved after {what}"
    elif descended and not truth.yn1_acting:
        broken = "6 no descent without YN1: the load went down with YN1 closed"
    if stopped and f.reset and not f.estop:
        return Watch(stopped=False, reset_pending=True), broken
    return Watch(stopped=stopped, reset_pending=pending and not stopped), broken


def truth_of_scan(before: EmulatorState, after: EmulatorState, record: ScanRecord, faults: Set[Fault],
                  params: LiftParams, dt: float) -> Truth:
    """The physical facts of one emulator scan."""
    valves = coils_of(record)
    return Truth(
        position_before_m=before.plant.position_m,
        position_after_m=after.plant.position_m,
        clamps_hold_before=hydraulics.clamps_hold(before.plant, params),
        clamps_hold_after=hydraulics.clamps_hold(after.plant, params),
        releasing=hydraulics.releasing(valves, faults),
        clamp_travel_before=before.plant.clamp_travel,
        clamp_travel_after=after.plant.clamp_travel,
        yn1_acting=hydraulics.acting(valves, faults).yn1,
        drift_m=params.check_valve_drift_m_s * dt + 1e-12,
        release_safe_height_m=params.release_safe_height_m,
    )


def facts_of_scan(record: ScanRecord, command: Command, powered: bool) -> ScanFacts:
    """The PLC's side of one emulator scan."""
    return ScanFacts(coils=coils_of(record), estop=record.estop, powered=powered, command=command, refused=record.refused,
                     mode=Mode(record.state))


class InvariantError(AssertionError):
    """An invariant broke: the message names it, the scan time and the scan."""


class Checker:
    """Checks every scan of an emulator run: ``checker.scan(before, after, record, command, faults)``."""

    def __init__(self, params: LiftParams, dt: float) -> None:
        self.params, self.dt = params, dt
        self.watch = Watch()
        self.scans = 0

    def scan(self, before: EmulatorState, after: EmulatorState, record: ScanRecord, command: Command,
             faults: Set[Fault]) -> None:
        truth = truth_of_scan(before, after, record, faults, self.params, self.dt)
        self.watch, broken = check(truth, facts_of_scan(record, command, Fault.POWER_LOSS not in faults), self.watch)
        self.scans += 1
        if broken is not None:
            raise InvariantError(f"invariant {broken} at t = {record.t:.3f} s: {record}")
