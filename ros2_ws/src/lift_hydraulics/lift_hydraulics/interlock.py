"""The lift's interlock PLC: one pure :func:`step` per scan, driven by declared tables.

Every safety rule is a row of a declared table, checked by :func:`validate_table` at import:

* :data:`COILS` - what each mode drives (Y1 raise, YN1 lower, Y2 clamp, YN2 release, pump). Only
  RAISING drives Y1, only LOWERING (and FAULT_LOWERING) YN1, only RELEASING YN2; every stop, latched
  or waiting mode drives nothing at all (pump off, every valve in its spring position), except the
  holding faults (:data:`HOLDING`): FAULT_HOLD keeps Y2 and the pump feeding the clamps, and its lowering
  home FAULT_LOWERING adds YN1. There is no override after the table: the coils of a scan are
  ``COILS[mode]``.
* :data:`TRANSITIONS` - ``(mode, event) -> Rule(target, guards)``. A command is accepted only if
  its row exists and every guard holds; the first failing guard gives the refusal reason.
* :data:`MONITORS` - the fault monitors and the modes in which each watches; any of them
  latches FAULT.
* :data:`AUTOMATIC` - the automatic events of each mode (clamps confirmed, top, home, hold-to-run
  released, release done).

Signals and their plausibility (PLCopen SF_Equivalent style, two diverse channels each):

* **clamps**: pressure switch B2 and the clamp pressure transducer P2 (compared by the logic with
  B2's own set and reset points; they disagree when P2 is more than ``p2_tolerance_pa`` on the
  other side of them). Confirmed = both made for ``b2_on_delay_s``. Disagreement longer than
  ``clamp_discrepancy_s`` latches a channel error (a FAULT once, until a reset acknowledges it),
  which clears only once both read open; until then nothing counts as confirmed. Proof of open:
  both must read open before Y2 is energised from open clamps, and before clamping again once a
  release has begun; either made sooner than the shortest physical clamp stroke is a fault; not
  confirmed within the clamp watchdog is a fault (SF_EDM). Confirmed is not enough to raise: the clamp feed must
  be proven too (``clamp_feed_proven``: P2 at or above the fed monitor's point, the regulated pressure less
  ``clamp_feed_margin_pa``, for ``clamp_feed_time_s`` in a row while Y2 feeds), since a leak the pump makes up for
  above B2's set point confirms the clamps, and a stop with the load up would let it empty them.
* **home**: limit switch A1 and the stroke transducer X1, compared at A1's switch point with the
  transducer's tolerance as a dead band (X1 home = ``x1 <= a1_made_below_m + x1_tolerance_m``).
  Home for a release = both, with no discrepancy latched. Disagreement longer than
  ``home_discrepancy_s`` latches a channel error (a FAULT once), which clears only once both read
  not-home together. Lowering stops when both read home; if A1 never makes, the transducer
  reading clearly below A1's point is the discrepancy that stops it.
* **height** is X1, a measured channel; nothing is integrated from coil on-times. Raising stops
  at the top band of X1; a stall (less than ``stall_min_travel_m`` of measured motion for
  ``stall_time_s`` while raising or lowering) latches a fault.
* **unmeasured raise** (motion plausibility): Y1's on-time since X1 last measured progress
  accumulates across raises (retentive); one lowering undoes it once its YN1 time past the line
  lag, at the speed ratio, covers it all (a lowering cut short undoes nothing). It is a bound, not a height: a release
  needs it at 0 (both home channels failed reading
  home cannot tell a short raise from none), a raise needs it below the stall time (it is the
  raise's stall timer), and a lowering at home is possible while it is above 0.

Hold monitor (HOLD_MARGIN): with the clamps armed, P2 below the hold fault point (the load's need x
``clamp_hold_factor``), or B2 open while they are locked or confirmed (:data:`B2_WATCHED`), latches a fault at once.
B2's reset point lies above the hold fault point, so B2 is the diverse channel that a P2 frozen high cannot blind,
and it does not wait for the clamp discrepancy time (a fast leak would empty the clamps before that). Reported once
per locked period, and the report stands while they stay locked (a chattering B2 bouncing made again neither re-arms
it nor clears it): with the load off home a reset is refused until the clamps are fed again. The lowering home out of
FAULT_HOLD needs both channels to show the hold (``fed_hold``: B2 made and P2 at the hold fault point plus its
tolerance).

Holding fault (issue 27, attack findings 5 and 6): a clamp-pressure fault found with the load off home
while Y2 feeds (:data:`HOLD_KEEPING`) latches FAULT_HOLD instead of FAULT, since a stop would let a leak
the pump makes up for empty the locked clamps with the load up; only a lowering home (FAULT_LOWERING,
guarded by ``fed_hold``: B2 made and P2 at least the hold fault point plus its tolerance) leaves it, and home it
settles in FAULT.
A reset is refused while the hold is lost with the load off home (``hold_kept``); in ESTOP and
POWER_RESTORED it then acknowledges the stop only (``reset_hold_lost``, to FAULT), and a clamp command
in FAULT feeds the clamps again (``hold_lost``, to FAULT_HOLD).

Safe stops (ISO 13850 stop category 0, restart interlock): E-stop, a fault and power return all
lead to modes that drive nothing (the holding fault aside); the pilot-operated checks hold the clamps and the
counterbalance valve holds the load. Only a reset leaves them (refused while the button is
pressed, and in the scan the stop latched), and a reset leads to HELD or UNCLAMPED, which also
drive nothing: after a reset nothing moves until a new command.

A future permit (for example "robot clear": the lift may move or release only while no robot is
in its zone) is one more :class:`Guard` on the RAISE, LOWER and RELEASE rows, one more input field
and one more monitor for the motion modes; :func:`validate_table` would then require it there.

Timers are integer nanoseconds, so a scan sequence gives bit-identical states (the exhaustive
exploration relies on it).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from enum import Enum
from typing import NamedTuple

from lift_hydraulics.coils import OFF, Coils
from lift_hydraulics.lift_params import LiftParams

NS_PER_S = 1_000_000_000


def seconds_to_ns(seconds: float) -> int:
    """Integer nanoseconds of a duration in s (rounded once).

    >>> seconds_to_ns(0.01)
    10000000
    """
    return round(seconds * NS_PER_S)


class Mode(str, Enum):
    POWER_OFF = "POWER_OFF"
    POWER_RESTORED = "POWER_RESTORED"
    ESTOP = "ESTOP"
    FAULT = "FAULT"
    HELD = "HELD"
    UNCLAMPED = "UNCLAMPED"
    CLAMPING = "CLAMPING"
    CLAMPED = "CLAMPED"
    RAISING = "RAISING"
    LOWERING = "LOWERING"
    RELEASING = "RELEASING"
    FAULT_HOLD = "FAULT_HOLD"
    FAULT_LOWERING = "FAULT_LOWERING"


# --- mode groups, defined once (the node, the sequence and the verification use these) ---------------
#: A clamp-pressure fault found with the load off home while Y2 fed the clamps: the feed is kept (Y2 and the pump)
#: and only a lowering home is possible (FAULT_LOWERING), which ends in FAULT; never a raise, a release or a reset.
HOLDING: frozenset[Mode] = frozenset({Mode.FAULT_HOLD, Mode.FAULT_LOWERING})
#: Left only by a reset (FAULT_HOLD: only by its lowering home, or a lost supply, to FAULT).
LATCHED: frozenset[Mode] = frozenset({Mode.ESTOP, Mode.FAULT, Mode.POWER_RESTORED, Mode.FAULT_HOLD})
#: Stopped by a safety function: ERROR on the diagnostics, the automatic sequence aborts.
STOPPED: frozenset[Mode] = LATCHED | {Mode.POWER_OFF, Mode.FAULT_LOWERING}
POWERED: frozenset[Mode] = frozenset(Mode) - {Mode.POWER_OFF}
#: Normal operation: the fault monitors watch here.
WORKING: frozenset[Mode] = POWERED - LATCHED - HOLDING
MOTION: frozenset[Mode] = frozenset({Mode.RAISING, Mode.LOWERING, Mode.FAULT_LOWERING})
#: The lowering modes (YN1): the lowering's credit against the unmeasured raise, the lower watchdog.
LOWERINGS: frozenset[Mode] = frozenset({Mode.LOWERING, Mode.FAULT_LOWERING})
#: Modes that need the clamps confirmed by both channels in every scan.
CONFIRMED: frozenset[Mode] = frozenset({Mode.CLAMPED, Mode.RAISING, Mode.LOWERING})


class Command(str, Enum):
    """An operator command present in one scan. RAISE and LOWER are held (present every scan)."""

    NONE = "none"
    CLAMP = "clamp"
    RELEASE = "release"
    RAISE = "raise"
    LOWER = "lower"
    STOP = "stop"
    ESTOP = "estop"
    RESET = "reset"


class Event(str, Enum):
    POWER_LOST = "power_lost"
    HOLD_FAULT = "hold_fault"  # a fault that keeps the clamps fed (HOLD_KEEPING)
    POWER_ON = "power_on"
    ESTOP = "estop"
    FAULT = "fault"
    CONFIRMED = "confirmed"
    AT_TOP = "at_top"
    AT_HOME = "at_home"
    HOLD_RELEASED = "hold_released"
    RELEASE_DONE = "release_done"
    CLAMP = "clamp"
    RELEASE = "release"
    RAISE = "raise"
    LOWER = "lower"
    STOP = "stop"
    RESET_HELD = "reset_held"
    RESET_RELEASED = "reset_released"
    RESET_HOLD_LOST = "reset_hold_lost"  # a reset with the hold lost, the load off home: the stop is acknowledged


class Guard(str, Enum):
    """A condition a command's row requires; each has its refusal reason in :func:`_guard_reason`."""

    CLAMPS_OPEN = "clamps_open"  # proof of open: B2 open and P2 below the reset point
    OPEN_SINCE_RELEASE = "open_since_release"  # ... required once a release has begun (the chambers vented)
    CLAMPS_CONFIRMED = "clamps_confirmed"
    HOME_CONFIRMED = "home_confirmed"  # A1 and X1 both at home, no home discrepancy latched
    RAISE_ACCOUNTED = "raise_accounted"  # no Y1 on-time left that measured motion did not confirm nor a lowering undo
    RAISE_MEASURED = "raise_measured"  # the unmeasured Y1 on-time is below the stall time
    # P2 at or above the fed monitor's point (the regulated pressure less the feed margin) for the feed time, Y2
    # feeding: a leak present since the clamp (which B2 and P2 may still confirm) is found before the load leaves home
    CLAMP_FEED_PROVEN = "clamp_feed_proven"
    NOT_HOME = "not_home"  # not both A1 and X1 at home
    NOT_TOP = "not_top"
    ESTOP_RELEASED = "estop_released"
    HOLD_KEPT = "hold_kept"  # not (clamps armed, the load off home by A1 or X1, the hold low by P2 or B2)
    FED_HOLD = "fed_hold"  # B2 made, P2 at least the hold fault point plus its tolerance: the fed clamps hold
    HOLD_LOST = "hold_lost"  # the clamps armed, the load off home by A1 or X1, the hold low by P2 or B2


class Monitor(str, Enum):
    """A fault monitor; when it trips, FAULT latches with its reason (:func:`_monitor_reason`)."""

    MADE_WHILE_RELEASED = "made_while_released"
    SUPPLY_LOST = "supply_lost"
    MADE_TOO_SOON = "made_too_soon"
    CONFIRMATION_LOST = "confirmation_lost"
    CLAMP_FEED = "clamp_feed"
    CLAMP_DISCREPANCY = "clamp_discrepancy"
    HOLD_MARGIN = "hold_margin"
    HOME_DISCREPANCY = "home_discrepancy"
    STALL = "stall"
    CLAMP_WATCHDOG = "clamp_watchdog"
    LOWER_WATCHDOG = "lower_watchdog"
    RELEASE_WATCHDOG = "release_watchdog"


#: What each mode drives. Declared, validated, and applied as is.
COILS: dict[Mode, Coils] = {
    Mode.POWER_OFF: OFF,
    Mode.POWER_RESTORED: OFF,
    Mode.ESTOP: OFF,
    Mode.FAULT: OFF,
    Mode.HELD: OFF,
    Mode.UNCLAMPED: OFF,
    Mode.CLAMPING: Coils(y2=True, pump=True),
    Mode.CLAMPED: Coils(y2=True, pump=True),  # the pump keeps the clamp pressure up against leakage
    Mode.RAISING: Coils(y1=True, y2=True, pump=True),
    Mode.LOWERING: Coils(yn1=True, y2=True, pump=True),
    Mode.RELEASING: Coils(yn2=True, pump=True),
    Mode.FAULT_HOLD: Coils(y2=True, pump=True),  # the feed kept: fed, a leak the pump makes up for still holds
    Mode.FAULT_LOWERING: Coils(yn1=True, y2=True, pump=True),
}
#: Exactly what the holding fault modes drive: the clamp feed, and YN1 only in the lowering home.
HOLDING_COILS: dict[Mode, Coils] = {
    Mode.FAULT_HOLD: Coils(y2=True, pump=True),
    Mode.FAULT_LOWERING: Coils(yn1=True, y2=True, pump=True),
}

#: The modes that run the pump: B1 must read its delivery there.
PUMPED: frozenset[Mode] = frozenset(m for m, c in COILS.items() if c.pump)
#: The modes in which Y2 feeds the clamps (the pump running): the clamp feed is proven there.
FEEDING: frozenset[Mode] = frozenset(m for m, c in COILS.items() if c.y2 and c.pump)
#: Where the clamps are meant to hold with the clamp valve centred and the pump off (once they were confirmed), and
#: FAULT_HOLD (fed, but a latched stop: the hold margin reports there).
CENTRED: frozenset[Mode] = frozenset({Mode.HELD}) | LATCHED
#: Where the clamps are locked: the valve centred and the pump off, so their pressure can only fall (B2 opening there
#: is the hold going; FAULT_HOLD feeds them).
LOCKED: frozenset[Mode] = CENTRED - {Mode.FAULT_HOLD}
#: Where, with the clamps armed, B2 open says their pressure fell below B2's reset point: locked, or fed and confirmed
#: (there it is a lost confirmation too), and the scan of a power return (the clamps were locked while it was off).
#: Not in CLAMPING, FAULT_HOLD and FAULT_LOWERING, where the feed may be building the pressure up again.
B2_WATCHED: frozenset[Mode] = LOCKED | CONFIRMED | {Mode.POWER_OFF}
#: Where the hold monitor watches the clamps once confirmed: locked, or fed again without the confirmation (a
#: clamp from HELD: a leak may take the pressure down while the pump feeds it).
UNCONFIRMED_HOLD: frozenset[Mode] = CENTRED | {Mode.CLAMPING}


@dataclass(frozen=True)
class Rule:
    """The target of a ``(mode, event)`` row and the guards a command needs to take it."""

    target: Mode
    guards: tuple[Guard, ...] = ()


#: The guards of every row that starts a release.
RELEASE_GUARDS: tuple[Guard, ...] = (Guard.HOME_CONFIRMED, Guard.RAISE_ACCOUNTED)


def _rows(modes, event: Event, target: Mode | None = None, *guards: Guard) -> dict[tuple[Mode, Event], Rule]:
    return {(m, event): Rule(m if target is None else target, guards) for m in modes}


#: The declared transition table. A (mode, event) pair that is absent means: the event has no
#: effect in that mode (for a command: it is refused, with the reason from :func:`_absent_reason`).
TRANSITIONS: dict[tuple[Mode, Event], Rule] = {
    # safety and automatic events
    **_rows(POWERED, Event.POWER_LOST, Mode.POWER_OFF),
    (Mode.POWER_OFF, Event.POWER_ON): Rule(Mode.POWER_RESTORED),
    **_rows(POWERED, Event.ESTOP, Mode.ESTOP),
    **_rows(WORKING, Event.FAULT, Mode.FAULT),
    # A clamp-pressure fault found with the load off home while Y2 feeds: the feed is kept, only lowering home.
    **_rows(
        (Mode.CLAMPING, Mode.CLAMPED, Mode.RAISING, Mode.LOWERING, Mode.FAULT_LOWERING),
        Event.HOLD_FAULT,
        Mode.FAULT_HOLD,
    ),
    (Mode.FAULT_HOLD, Event.FAULT): Rule(Mode.FAULT),  # the supply lost: nothing feeds; the pump stops
    (Mode.FAULT_LOWERING, Event.FAULT): Rule(Mode.FAULT),
    # The clamps are not confirmed (the leak); the fed pressure on P2, its tolerance aside, must hold the load.
    (Mode.FAULT_HOLD, Event.LOWER): Rule(Mode.FAULT_LOWERING, (Guard.FED_HOLD, Guard.NOT_HOME)),
    (Mode.FAULT_LOWERING, Event.AT_HOME): Rule(Mode.FAULT),
    (Mode.FAULT_LOWERING, Event.HOLD_RELEASED): Rule(Mode.FAULT_HOLD),
    (Mode.CLAMPING, Event.CONFIRMED): Rule(Mode.CLAMPED),
    (Mode.RAISING, Event.AT_TOP): Rule(Mode.CLAMPED),
    (Mode.RAISING, Event.HOLD_RELEASED): Rule(Mode.CLAMPED),
    (Mode.LOWERING, Event.AT_HOME): Rule(Mode.CLAMPED),
    (Mode.LOWERING, Event.HOLD_RELEASED): Rule(Mode.CLAMPED),
    (Mode.RELEASING, Event.RELEASE_DONE): Rule(Mode.UNCLAMPED),
    # operator commands
    (Mode.UNCLAMPED, Event.CLAMP): Rule(Mode.CLAMPING, (Guard.CLAMPS_OPEN,)),
    # From HELD the clamps may still hold (a stop or an E-stop): no proof of open, unless a release had begun.
    (Mode.HELD, Event.CLAMP): Rule(Mode.CLAMPING, (Guard.OPEN_SINCE_RELEASE,)),
    (Mode.RELEASING, Event.CLAMP): Rule(Mode.CLAMPING, (Guard.OPEN_SINCE_RELEASE,)),
    (Mode.CLAMPING, Event.CLAMP): Rule(Mode.CLAMPING),
    (Mode.CLAMPED, Event.CLAMP): Rule(Mode.CLAMPED),
    # A raise needs the clamp feed proven, not only confirmed: a leak the pump still makes up for above B2's set
    # point confirms the clamps, and at height a stop (E-stop, power loss) would let it empty them.
    (Mode.CLAMPED, Event.RAISE): Rule(
        Mode.RAISING, (Guard.CLAMPS_CONFIRMED, Guard.CLAMP_FEED_PROVEN, Guard.NOT_TOP, Guard.RAISE_MEASURED)
    ),
    (Mode.CLAMPED, Event.LOWER): Rule(Mode.LOWERING, (Guard.CLAMPS_CONFIRMED, Guard.NOT_HOME)),
    # A release needs both home channels, and no raise left unaccounted: a raise shorter than the stall time with
    # both channels failed reading home (A1 stuck made, X1 frozen) lifts the load and leaves them reading home.
    **_rows((Mode.CLAMPED, Mode.CLAMPING, Mode.HELD), Event.RELEASE, Mode.RELEASING, *RELEASE_GUARDS),
    (Mode.RELEASING, Event.RELEASE): Rule(Mode.RELEASING),
    (Mode.UNCLAMPED, Event.RELEASE): Rule(Mode.UNCLAMPED),
    (Mode.CLAMPING, Event.STOP): Rule(Mode.HELD),  # stop halts the clamp travel too
    (Mode.RELEASING, Event.STOP): Rule(Mode.HELD),
    **_rows((Mode.UNCLAMPED, Mode.CLAMPED, Mode.HELD, *LATCHED), Event.STOP),
    # A reset never clears a stop while the hold it lost is still lost with the load up (FAULT_HOLD: no reset).
    **_rows(LATCHED - {Mode.FAULT_HOLD}, Event.RESET_HELD, Mode.HELD, Guard.ESTOP_RELEASED, Guard.HOLD_KEPT),
    **_rows(LATCHED - {Mode.FAULT_HOLD}, Event.RESET_RELEASED, Mode.UNCLAMPED, Guard.ESTOP_RELEASED, Guard.HOLD_KEPT),
    # ... the E-stop or the power return is acknowledged, and the hold fault stays latched (FAULT, nothing driven);
    # from there a new clamp command feeds the clamps again (FAULT_HOLD), from which only lowering home is possible.
    **_rows((Mode.ESTOP, Mode.POWER_RESTORED), Event.RESET_HOLD_LOST, Mode.FAULT, Guard.ESTOP_RELEASED),
    (Mode.FAULT, Event.CLAMP): Rule(Mode.FAULT_HOLD, (Guard.ESTOP_RELEASED, Guard.HOLD_LOST)),
}

#: The fault monitors in priority order, with the modes each watches. A monitor of :data:`REPORTING` may also
#: watch the latched stops: there it records its fault (the diagnostics say it) and the stop stays.
MONITORS: dict[Monitor, frozenset[Mode]] = {
    Monitor.MADE_WHILE_RELEASED: frozenset({Mode.UNCLAMPED}),
    Monitor.SUPPLY_LOST: PUMPED,
    Monitor.MADE_TOO_SOON: frozenset({Mode.CLAMPING}),
    Monitor.CONFIRMATION_LOST: CONFIRMED,
    Monitor.CLAMP_FEED: CONFIRMED,
    Monitor.CLAMP_DISCREPANCY: POWERED,
    Monitor.HOLD_MARGIN: UNCONFIRMED_HOLD,
    Monitor.HOME_DISCREPANCY: POWERED,
    Monitor.STALL: MOTION,
    Monitor.CLAMP_WATCHDOG: frozenset({Mode.CLAMPING}),
    Monitor.LOWER_WATCHDOG: LOWERINGS,
    Monitor.RELEASE_WATCHDOG: frozenset({Mode.RELEASING}),
}
#: The monitors that also report in a latched stop: the clamps must hold there too, and a channel fault found
#: there (after a power return, say) is reported before the reset, not only after it.
REPORTING: frozenset[Monitor] = frozenset({Monitor.HOLD_MARGIN, Monitor.CLAMP_DISCREPANCY, Monitor.HOME_DISCREPANCY})
#: The faults that keep the clamps fed (Event.HOLD_FAULT, to FAULT_HOLD) when found in these modes with the load off
#: home (by A1 or X1): a clamp-pressure fault while Y2 feeds, and whatever stops the lowering home from FAULT_HOLD.
#: Elsewhere (at home, the supply lost, another monitor) a fault leads to FAULT.
HOLD_KEEPING: dict[Monitor, frozenset[Mode]] = {
    Monitor.CLAMP_FEED: CONFIRMED,
    Monitor.HOLD_MARGIN: frozenset({Mode.CLAMPING}),
    Monitor.CLAMP_DISCREPANCY: frozenset({Mode.FAULT_LOWERING}),
    Monitor.HOME_DISCREPANCY: frozenset({Mode.FAULT_LOWERING}),
    Monitor.STALL: frozenset({Mode.FAULT_LOWERING}),
    Monitor.LOWER_WATCHDOG: frozenset({Mode.FAULT_LOWERING}),
}

#: The automatic (non-fault) events each mode watches for, in priority order.
AUTOMATIC: dict[Mode, tuple[Event, ...]] = {
    Mode.CLAMPING: (Event.CONFIRMED,),
    Mode.RAISING: (Event.AT_TOP, Event.HOLD_RELEASED),
    Mode.LOWERING: (Event.AT_HOME, Event.HOLD_RELEASED),
    Mode.FAULT_LOWERING: (Event.AT_HOME, Event.HOLD_RELEASED),
    Mode.RELEASING: (Event.RELEASE_DONE,),
}

_COMMAND_EVENTS = {
    Command.CLAMP: Event.CLAMP,
    Command.RELEASE: Event.RELEASE,
    Command.RAISE: Event.RAISE,
    Command.LOWER: Event.LOWER,
    Command.STOP: Event.STOP,
}
_RESETS = (Event.RESET_HELD, Event.RESET_RELEASED)
_ALL_RESETS = (*_RESETS, Event.RESET_HOLD_LOST)


class TransitionTableError(Exception):
    """A declared table breaks one of the safety rules (a programming error)."""


def _check_coils(coils: Mapping[Mode, Coils]) -> None:
    for mode in Mode:
        if mode not in coils:
            raise TransitionTableError(f"{mode.value}: no coils declared")
    for mode, c in coils.items():
        if c.y1 and c.yn1:
            raise TransitionTableError(f"{mode.value}: Y1 and YN1 together")
        if c.y2 and c.yn2:
            raise TransitionTableError(f"{mode.value}: Y2 and YN2 together")
        if c.y1 and mode is not Mode.RAISING or c.yn1 and mode not in LOWERINGS:
            raise TransitionTableError(f"{mode.value}: a motion valve outside RAISING/LOWERING/FAULT_LOWERING")
        if c.yn2 and mode is not Mode.RELEASING:
            raise TransitionTableError(f"{mode.value}: the release valve YN2 outside RELEASING")
        if (c.y1 or c.yn1) and not c.y2:
            raise TransitionTableError(f"{mode.value}: motion without Y2 holding the clamps")
        if c.pump != (c.y1 or c.yn1 or c.y2 or c.yn2):
            raise TransitionTableError(f"{mode.value}: the pump runs exactly when a valve needs it")
        if mode in HOLDING and c != HOLDING_COILS[mode]:
            raise TransitionTableError(
                f"{mode.value}: a holding fault keeps Y2 and the pump feeding the clamps, YN1 only to lower home, "
                "and drives nothing else (never a raise, never a release)"
            )
        if mode in (STOPPED - HOLDING) | {Mode.HELD, Mode.UNCLAMPED} and c.any:
            raise TransitionTableError(f"{mode.value}: a stopped or waiting mode drives nothing")


def _check_rows(table: Mapping[tuple[Mode, Event], Rule]) -> None:
    for (mode, event), rule in table.items():
        if not (isinstance(mode, Mode) and isinstance(event, Event) and isinstance(rule, Rule)):
            raise TransitionTableError(
                f"entry {(mode, event)!r} -> {rule!r}: mode, event and rule must be declared types"
            )
    for mode in POWERED:
        if getattr(table.get((mode, Event.POWER_LOST)), "target", None) is not Mode.POWER_OFF:
            raise TransitionTableError(f"{mode.value}: power loss must lead to POWER_OFF")
        if getattr(table.get((mode, Event.ESTOP)), "target", None) is not Mode.ESTOP:
            raise TransitionTableError(f"{mode.value}: E-stop must lead to ESTOP")
    for mode in WORKING:
        if getattr(table.get((mode, Event.FAULT)), "target", None) is not Mode.FAULT:
            raise TransitionTableError(f"{mode.value}: a fault must lead to FAULT")
    # The lowering out of a holding fault: the clamps are not confirmed (the leak), so FED_HOLD (B2 made, and P2, its
    # tolerance aside, at least the hold fault point while Y2 feeds) stands in for CLAMPS_CONFIRMED.
    need = {
        Mode.RAISING: (
            Mode.CLAMPED,
            Event.RAISE,
            {Guard.CLAMPS_CONFIRMED, Guard.CLAMP_FEED_PROVEN, Guard.NOT_TOP, Guard.RAISE_MEASURED},
        ),
        Mode.LOWERING: (Mode.CLAMPED, Event.LOWER, {Guard.CLAMPS_CONFIRMED, Guard.NOT_HOME}),
        Mode.FAULT_LOWERING: (Mode.FAULT_HOLD, Event.LOWER, {Guard.FED_HOLD, Guard.NOT_HOME}),
    }
    # The ways out of FAULT_HOLD: its lowering home, a lost supply (to FAULT), an E-stop, a power loss.
    holding_exits = {Event.LOWER: Mode.FAULT_LOWERING, Event.FAULT: Mode.FAULT}
    for (mode, event), rule in table.items():
        arrow = f"{mode.value} --{event.value}--> {rule.target.value}"
        if event is Event.HOLD_FAULT and (rule.target is not Mode.FAULT_HOLD or mode in (LATCHED | {Mode.HELD})):
            raise TransitionTableError(f"{arrow}: a holding fault leads only to FAULT_HOLD, from a mode that feeds")
        if rule.target is mode:
            continue
        if rule.target in MOTION:
            source, command, guards = need[rule.target]
            if mode is not source or event is not command:
                raise TransitionTableError(f"{arrow}: motion may start only from {source.value} on its command")
            if not guards <= set(rule.guards):
                missing = ", ".join(sorted(g.value for g in guards - set(rule.guards)))
                raise TransitionTableError(f"{arrow}: motion needs the guards {missing}")
        if mode is Mode.FAULT_HOLD and event not in (Event.POWER_LOST, Event.ESTOP):
            if holding_exits.get(event) is not rule.target:
                raise TransitionTableError(
                    f"{arrow}: FAULT_HOLD is left only by its lowering home, a lost supply, an E-stop or power loss "
                    "(never a raise, a release or a reset while the load is up)"
                )
        elif (mode, event, rule.target) == (Mode.FAULT, Event.CLAMP, Mode.FAULT_HOLD):
            if not {Guard.ESTOP_RELEASED, Guard.HOLD_LOST} <= set(rule.guards):
                raise TransitionTableError(
                    f"{arrow}: clamping again out of FAULT only with the hold lost up and the E-stop released"
                )
        elif mode in LATCHED and event not in (*_ALL_RESETS, Event.POWER_LOST, Event.ESTOP):
            raise TransitionTableError(f"{arrow}: a latched mode is left only by reset")
        if event is Event.RESET_HOLD_LOST and (
            rule.target is not Mode.FAULT or Guard.ESTOP_RELEASED not in rule.guards
        ):
            raise TransitionTableError(
                f"{arrow}: a reset with the hold lost up only acknowledges the stop: FAULT, with the E-stop released"
            )
        if rule.target is Mode.FAULT_HOLD and event not in (Event.HOLD_FAULT, Event.CLAMP, Event.HOLD_RELEASED):
            raise TransitionTableError(f"{arrow}: FAULT_HOLD is entered only by a holding fault or clamping again")
        if mode is Mode.FAULT_LOWERING and rule.target not in (Mode.FAULT_HOLD, Mode.FAULT, Mode.ESTOP, Mode.POWER_OFF):
            raise TransitionTableError(f"{arrow}: a lowering out of a holding fault ends only in a fault or a stop")
        if mode is Mode.FAULT_LOWERING and event is Event.AT_HOME and rule.target is not Mode.FAULT:
            raise TransitionTableError(f"{arrow}: a lowering out of a holding fault settles home in FAULT")
        if event in _RESETS and (
            rule.target not in (Mode.HELD, Mode.UNCLAMPED)
            or Guard.ESTOP_RELEASED not in rule.guards
            or Guard.HOLD_KEPT not in rule.guards
        ):
            raise TransitionTableError(
                f"{arrow}: a reset leads only to HELD or UNCLAMPED, with the E-stop released and the hold kept"
            )
        if rule.target is Mode.RELEASING:
            if event is not Event.RELEASE:
                raise TransitionTableError(f"{arrow}: a release starts only on its command")
            lacking = [g.value for g in RELEASE_GUARDS if g not in rule.guards]
            if lacking:
                raise TransitionTableError(f"{arrow}: a release needs the guards {', '.join(lacking)}")
        if (
            rule.target is Mode.UNCLAMPED
            and not (mode is Mode.RELEASING and event is Event.RELEASE_DONE)
            and event is not Event.RESET_RELEASED
        ):
            raise TransitionTableError(f"{arrow}: clamps count as released only after a completed release")
        if rule.target is Mode.CLAMPING and mode is Mode.UNCLAMPED and Guard.CLAMPS_OPEN not in rule.guards:
            raise TransitionTableError(f"{arrow}: clamping from open clamps needs the guard clamps_open")
        if (
            rule.target is Mode.CLAMPING
            and mode in (Mode.HELD, Mode.RELEASING)
            and Guard.OPEN_SINCE_RELEASE not in rule.guards
        ):
            raise TransitionTableError(f"{arrow}: clamping after a release began needs the guard open_since_release")


def _check_holding(
    holding: Mapping[Monitor, frozenset[Mode]],
    monitors: Mapping[Monitor, frozenset[Mode]],
    table: Mapping[tuple[Mode, Event], Rule],
    coils: Mapping[Mode, Coils],
) -> None:
    """The fault reaction that keeps the hold: a clamp-pressure fault found with the load up while Y2 feeds keeps
    the feed (finding 5 of the attack on issue 27: a stop empties a leaking clamp with the load up), and a fault in
    the lowering home out of it goes back to feeding, never to a stop that drops the feed (the lost supply aside:
    then nothing feeds)."""
    for monitor, modes in holding.items():
        for mode in modes:
            if mode not in monitors.get(monitor, frozenset()):
                raise TransitionTableError(
                    f"monitor {monitor.value} keeps the hold in {mode.value} but does not watch it"
                )
            if (
                not coils[mode].y2
                or getattr(table.get((mode, Event.HOLD_FAULT)), "target", None) is not Mode.FAULT_HOLD
            ):
                raise TransitionTableError(
                    f"{mode.value}: a fault that keeps the hold needs Y2 feeding and a hold_fault row to FAULT_HOLD"
                )
    feeding = frozenset(m for m, c in coils.items() if c.y2)
    for monitor, modes in {Monitor.CLAMP_FEED: CONFIRMED, Monitor.HOLD_MARGIN: frozenset({Mode.CLAMPING})}.items():
        missing = (modes & feeding & monitors.get(monitor, frozenset())) - holding.get(monitor, frozenset())
        if missing:
            raise TransitionTableError(
                f"monitor {monitor.value}: a clamp-pressure fault found with the load up while fed must keep the feed "
                f"(FAULT_HOLD) in {', '.join(sorted(m.value for m in missing))}"
            )
    for monitor, modes in monitors.items():
        if (
            Mode.FAULT_LOWERING in modes
            and monitor is not Monitor.SUPPLY_LOST
            and Mode.FAULT_LOWERING not in holding.get(monitor, frozenset())
        ):
            raise TransitionTableError(
                f"monitor {monitor.value}: a fault in FAULT_LOWERING must go back to FAULT_HOLD (the feed kept)"
            )


def _check_monitors(
    monitors: Mapping[Monitor, frozenset[Mode]],
    automatic: Mapping[Mode, tuple[Event, ...]],
    table: Mapping[tuple[Mode, Event], Rule],
    coils: Mapping[Mode, Coils],
    holding: Mapping[Monitor, frozenset[Mode]] = HOLD_KEEPING,
) -> None:
    for monitor in Monitor:
        if not monitors.get(monitor):
            raise TransitionTableError(f"monitor {monitor.value} is not declared")
    # The monitors whose reach is a safety rule: confirmation and the fed pressure wherever the clamps must be
    # confirmed, stall wherever the lift moves, both plausibility checks in every working mode, the supply wherever
    # the pump runs (a lost supply cancels what is under way), the hold margin wherever the clamps are locked.
    required = {
        Monitor.CONFIRMATION_LOST: CONFIRMED,
        Monitor.CLAMP_FEED: CONFIRMED,
        Monitor.STALL: MOTION,
        Monitor.CLAMP_DISCREPANCY: WORKING,
        Monitor.HOME_DISCREPANCY: WORKING,
        Monitor.SUPPLY_LOST: frozenset(m for m, c in coils.items() if c.pump),
        Monitor.HOLD_MARGIN: UNCONFIRMED_HOLD,
        Monitor.LOWER_WATCHDOG: LOWERINGS,
    }
    for monitor, modes in required.items():
        missing = modes - monitors.get(monitor, frozenset())
        if missing:
            raise TransitionTableError(
                f"monitor {monitor.value} must watch {', '.join(sorted(m.value for m in missing))}"
            )
    pumped = frozenset(m for m, c in coils.items() if c.pump)
    for monitor, modes in monitors.items():
        if monitor in REPORTING:
            allowed = POWERED
        elif monitor is Monitor.SUPPLY_LOST:
            allowed = WORKING | pumped  # FAULT_HOLD runs the pump: a lost supply there leads to FAULT
        else:
            allowed = WORKING | {Mode.FAULT_LOWERING}
        if not modes <= allowed:
            raise TransitionTableError(f"monitor {monitor.value} watches outside the working modes")
    _check_holding(holding, monitors, table, coils)
    for mode in MOTION:
        if Event.HOLD_RELEASED not in automatic.get(mode, ()):
            raise TransitionTableError(f"{mode.value}: motion is hold-to-run (HOLD_RELEASED must end it)")
    for mode, events in automatic.items():
        for event in events:
            if (mode, event) not in table:
                raise TransitionTableError(f"{mode.value}: automatic event {event.value} has no row")


def validate_table(
    table: Mapping[tuple[Mode, Event], Rule],
    coils: Mapping[Mode, Coils] = COILS,
    monitors: Mapping[Monitor, frozenset[Mode]] = MONITORS,
    automatic: Mapping[Mode, tuple[Event, ...]] = AUTOMATIC,
    holding: Mapping[Monitor, frozenset[Mode]] = HOLD_KEEPING,
) -> None:
    """Check the declared tables against the safety rules; raise :class:`TransitionTableError` naming the rule."""
    _check_coils(coils)
    _check_rows(table)
    _check_monitors(monitors, automatic, table, coils, holding)
    reached, frontier = {Mode.POWER_OFF}, [Mode.POWER_OFF]
    while frontier:
        here = frontier.pop()
        for (mode, _), rule in table.items():
            if mode is here and rule.target not in reached:
                reached.add(rule.target)
                frontier.append(rule.target)
    missing = [m.value for m in Mode if m not in reached]
    if missing:
        raise TransitionTableError(f"modes unreachable from POWER_OFF: {', '.join(missing)}")


validate_table(TRANSITIONS)


@dataclass(frozen=True)
class InterlockConfig:
    """Timing (integer ns) and thresholds of the interlock, derived from :class:`LiftParams`."""

    confirm_delay_ns: int
    clamp_discrepancy_ns: int
    home_discrepancy_ns: int
    clamp_stroke_min_ns: int
    clamp_timeout_ns: int
    release_time_ns: int
    release_timeout_ns: int
    lower_timeout_ns: int
    stall_time_ns: int
    stall_min_travel_m: float
    x1_home_m: float  # X1 at or below: home (A1's switch point plus the transducer's tolerance)
    x1_below_m: float  # X1 below: clearly below A1's switch point
    top_m: float
    b2_set_pa: float
    b2_reset_pa: float
    p2_tolerance_pa: float
    lower_lag_ns: int = 0  # the longest a lowering waits for the line to reach its pilot pressure (empty platform)
    lower_raise_ratio: float = 1.0  # lowering speed / raising speed
    feed_min_pa: float = 0.0  # fed, confirmed clamps read at least this on P2 (the regulated pressure less a margin)
    feed_time_ns: int = 0  # ... or a fault latches after this long
    hold_need_pa: float = 0.0  # the clamp pressure the load needs
    hold_fault_pa: float = 0.0  # locked clamps (valve centred, pump off) below this on P2: a fault (the need x factor)

    @classmethod
    def from_params(cls, p: LiftParams) -> InterlockConfig:
        return cls(
            confirm_delay_ns=seconds_to_ns(p.b2_on_delay_s),
            clamp_discrepancy_ns=seconds_to_ns(p.clamp_discrepancy_s),
            home_discrepancy_ns=seconds_to_ns(p.home_discrepancy_s),
            clamp_stroke_min_ns=seconds_to_ns(p.clamps.extend_s),
            clamp_timeout_ns=seconds_to_ns(p.clamp_timeout_s),
            release_time_ns=seconds_to_ns(p.release_s),
            release_timeout_ns=seconds_to_ns(p.release_timeout_s),
            lower_timeout_ns=seconds_to_ns(p.lower_timeout_factor * p.main.retract_s),
            stall_time_ns=seconds_to_ns(p.stall_time_s),
            stall_min_travel_m=p.stall_min_travel_m,
            x1_home_m=p.a1_made_below_m + p.x1_tolerance_m,
            x1_below_m=p.a1_made_below_m - p.x1_tolerance_m,
            top_m=p.stroke_m - p.top_band_m,
            b2_set_pa=p.b2_set_pa,
            b2_reset_pa=p.b2_reset_pa,
            p2_tolerance_pa=p.p2_tolerance_pa,
            lower_lag_ns=seconds_to_ns(p.lower_lag_s),
            lower_raise_ratio=p.main.speed_ratio,
            feed_min_pa=p.clamp_feed_min_pa,
            feed_time_ns=seconds_to_ns(p.clamp_feed_time_s),
            hold_need_pa=p.clamp_hold_pressure_pa,
            hold_fault_pa=p.clamp_hold_fault_pa,
        )

    def mode_timer_cap_ns(self, mode: Mode) -> int:
        """The longest time in ``mode`` that matters (timers saturate there, so the state stays finite); 0: not
        timed."""
        if mode is Mode.CLAMPING:
            return self.clamp_timeout_ns
        if mode is Mode.RELEASING:
            return self.release_timeout_ns
        return self.lower_timeout_ns if mode in LOWERINGS else 0


@dataclass(frozen=True)
class InterlockState:
    """The PLC's memory. ``clamp_request``, ``fault`` and the channel error latches are retentive (survive power
    loss)."""

    mode: Mode = Mode.UNCLAMPED  # as commissioned: powered, at home, clamps open
    clamp_request: bool = False  # clamping was commanded and no release has completed since
    release_begun: bool = False  # a release began and the clamps were not confirmed again since
    unmeasured_ns: int = 0  # Y1 on-time since X1 last measured progress, less what lowering has undone (capped)
    fault: str | None = None
    fault_monitor: Monitor | None = None  # the monitor that latched ``fault``
    stroke_check: bool = False  # CLAMPING from open clamps: B2 may not make before the shortest stroke
    p2_made: bool = False  # the logic's comparator on P2, with B2's set and reset points
    confirm_ns: int = 0  # how long both clamp channels have been made, capped at the on-delay
    clamp_disc_ns: int = 0  # how long B2 and P2 have disagreed, capped at the discrepancy time
    clamp_error: bool = False  # clamp discrepancy latched; clears once both channels read open
    clamp_ack: bool = False  # ... and a reset has acknowledged it (the monitor trips once per error)
    home_disc_ns: int = 0  # how long A1 and X1 have disagreed about home, capped likewise
    home_error: bool = False  # home discrepancy latched; clears once both channels read not-home
    home_ack: bool = False
    mode_ns: int = 0  # time in the current mode, for the modes with a watchdog (capped)
    stall_ref_m: float = 0.0  # X1 at the last measured progress of the current motion
    stall_ns: int = 0  # time since that progress, capped at the stall time
    lower_flow_ns: int = 0  # YN1 time with the pump delivering (B1) in a row, this lowering (capped at the line lag)
    lower_credit_ns: int = 0  # YN1 time of this lowering that surely moved the load (B1, past the lag; capped)
    feed_low_ns: int = 0  # how long P2 has read below the fed clamps' least pressure (capped at the feed time)
    feed_ok_ns: int = 0  # how long P2 has read at least that while Y2 feeds, in a row (capped at the feed time)
    hold_armed: bool = False  # the clamps were confirmed and no release began since: they must hold when locked
    hold_reported: bool = False  # the hold monitor reported the hold low, and it still is (or the clamps stay locked)


@dataclass(frozen=True)
class Inputs:
    """One scan's inputs: operator command, E-stop button, switches, transducers and control power."""

    command: Command = Command.NONE
    estop: bool = False
    b2: bool = False
    a1: bool = True
    x1_m: float = 0.0
    p2_pa: float = 0.0
    powered: bool = True
    b1: bool = False  # the pump delivered during the last scan (the pump delivery switch)


@dataclass(frozen=True)
class Outputs:
    """The coils decided in a scan, plus what the logic concluded (for records and diagnostics)."""

    coils: Coils = OFF
    confirmed: bool = False  # clamps confirmed by both channels
    feed_proven: bool = False  # ... and the clamp feed proven (P2 at the regulated pressure for the feed time)
    home: bool = False  # home confirmed by both channels
    refused: str | None = None
    warning: str | None = None  # a falling hold margin (locked clamps, P2 below B2's reset point)

    y1 = property(lambda self: self.coils.y1)
    yn1 = property(lambda self: self.coils.yn1)
    y2 = property(lambda self: self.coils.y2)
    yn2 = property(lambda self: self.coils.yn2)
    pump = property(lambda self: self.coils.pump)


class Signals(NamedTuple):
    """What the logic derives from one scan's inputs and its memory (timers already advanced by the scan)."""

    estop: bool
    release_begun: bool
    unmeasured_ns: int
    raise_stalled: bool  # unmeasured_ns has reached the stall time: no raise until a lowering undoes it
    b2: bool
    p2_pa: float
    p2_made: bool
    clamps_made: bool
    clamps_open: bool
    confirm_ns: int
    confirmed: bool
    clamp_disc_ns: int
    clamp_error: bool
    clamp_ack: bool
    a1: bool
    x1_m: float
    x1_home: bool
    x1_top: bool
    home_disc_ns: int
    home_error: bool
    home_ack: bool
    home_confirmed: bool
    home_both: bool  # A1 and X1 both read home (the error latch aside): lowering stops here
    mode_ns: int
    stall_ref_m: float
    stall_ns: int
    b1: bool
    lower_flow_ns: int
    lower_credit_ns: int
    feed_low_ns: int
    feed_ok_ns: int
    feed_proven: bool  # feed_ok_ns has reached the feed time: a raise may start
    hold_low: bool  # the clamps armed, and P2 below the hold monitor's fault point or B2 open with them locked
    hold_reported: bool
    hold_lost_up: bool  # hold_low (or reported, the clamps locked) with the load off home (A1 or X1)
    fed_hold: bool  # B2 made and P2 at least the hold fault point plus its tolerance


def _signals(state: InterlockState, inputs: Inputs, dt_ns: int, cfg: InterlockConfig) -> Signals:
    b2, p2 = inputs.b2, inputs.p2_pa
    p2_made = True if p2 >= cfg.b2_set_pa else False if p2 <= cfg.b2_reset_pa else state.p2_made
    made = b2 and p2_made
    confirm_ns = min(cfg.confirm_delay_ns, state.confirm_ns + dt_ns) if made else 0
    # The channels disagree when one is clearly on the other side of B2's switch points (P2's tolerance aside).
    clamp_disagree = p2 < cfg.b2_reset_pa - cfg.p2_tolerance_pa if b2 else p2 > cfg.b2_set_pa + cfg.p2_tolerance_pa
    clamp_disc = min(cfg.clamp_discrepancy_ns, state.clamp_disc_ns + dt_ns) if clamp_disagree else 0
    # SF_Equivalent: an error latches on a discrepancy and clears only with both channels in their safe
    # state (clamps: both open; home: both not-home); only then can both count as made again.
    clamp_error = (state.clamp_error or clamp_disc >= cfg.clamp_discrepancy_ns) and (b2 or p2_made)
    a1, x1 = inputs.a1, inputs.x1_m
    x1_home = x1 <= cfg.x1_home_m
    # Compared at A1's own switch point, with the transducer's tolerance as a dead band on both sides.
    home_disagree = not x1_home if a1 else x1 < cfg.x1_below_m
    home_disc = min(cfg.home_discrepancy_ns, state.home_disc_ns + dt_ns) if home_disagree else 0
    home_error = (state.home_error or home_disc >= cfg.home_discrepancy_ns) and (a1 or x1_home)
    cap = cfg.mode_timer_cap_ns(state.mode)
    mode_ns = min(cap, state.mode_ns + dt_ns) if cap else 0
    stall_ref, stall_ns = 0.0, 0
    if state.mode in MOTION:
        progress = x1 - state.stall_ref_m if state.mode is Mode.RAISING else state.stall_ref_m - x1
        if progress >= cfg.stall_min_travel_m:
            stall_ref, stall_ns = x1, 0
        else:
            stall_ref, stall_ns = state.stall_ref_m, min(cfg.stall_time_ns, state.stall_ns + dt_ns)
    # Motion plausibility across raises: Y1 on-time that X1 has not confirmed by measured progress accumulates
    # (retentive, over stops, faults and power loss; it is the raise's stall timer). Every scan that drives Y1 is
    # counted when it is decided (:func:`step`), so a scan a power loss, a lost supply or an E-stop cuts short
    # counts too; measured progress of the raise clears it. A lowering credits only YN1 time during which the pump
    # delivered (B1), from a line lag after the flow began (the counterbalance valve's pilot pressure for the empty
    # platform, the longest): descent that must have happened, whatever X1 reads (a pause of the flow starts the
    # lag again). Once this lowering's credit, at the lower/raise speed ratio, covers the count, the count is
    # undone; a lowering cut short undoes nothing.
    unmeasured, flow_ns, credit_ns = state.unmeasured_ns, 0, 0
    if state.mode is Mode.RAISING and stall_ns == 0:
        unmeasured = 0
    elif state.mode in LOWERINGS:
        credit_ns = state.lower_credit_ns
        if inputs.b1:
            moving_ns = max(0, min(dt_ns, state.lower_flow_ns + dt_ns - cfg.lower_lag_ns))
            credit_ns = min(cfg.stall_time_ns, credit_ns + moving_ns)
            flow_ns = min(cfg.lower_lag_ns, state.lower_flow_ns + dt_ns)
        if credit_ns * cfg.lower_raise_ratio >= unmeasured:
            unmeasured = 0
    # The fed clamps must stay near the regulated pressure (a leak the pump still makes up for shows here).
    feed_low = (
        min(cfg.feed_time_ns, state.feed_low_ns + dt_ns) if state.mode in CONFIRMED and p2 < cfg.feed_min_pa else 0
    )
    # ... and a raise needs them proven there: P2 at or above that point, Y2 feeding, for the feed time in a row.
    feed_ok = min(cfg.feed_time_ns, state.feed_ok_ns + dt_ns) if state.mode in FEEDING and p2 >= cfg.feed_min_pa else 0
    # The hold is watched on both clamp channels. P2 below the hold fault point says it is going; so does B2 opening
    # while the clamps are locked (valve centred, pump off: their pressure can only fall), since B2's reset point lies
    # above the hold fault point (a cross-check of the parameters). B2 is then the diverse channel that a P2 frozen
    # high cannot blind, and it reports at once, not after the clamp discrepancy time.
    hold_low = state.hold_armed and (p2 < cfg.hold_fault_pa or (state.mode in B2_WATCHED and not b2))
    # Once reported, a locked hold stays reported: their pressure does not come back, and a chattering B2 that
    # bounces made again does not re-arm the report, nor make a reset's fate depend on the scan it falls in.
    hold_reported = state.hold_reported and (hold_low or state.mode in LOCKED)
    # The cause of a hold fault, present: the clamps armed, the load off home by either channel, the hold low (P2
    # below the hold fault point, the need x clamp_hold_factor, or B2 open with the clamps locked). A reset is
    # refused then.
    hold_lost_up = (hold_low or hold_reported) and not (a1 and x1_home)
    # For a motion with the hold in doubt (the lowering out of FAULT_HOLD) both channels must show the hold: B2 made
    # (the pressure above its reset point, which lies above the hold fault point) and P2 at least the hold fault
    # point plus its tolerance (the need x clamp_hold_factor, which covers one scan of the fastest leak's decay: a
    # scan's motion decided on this reading ends with the clamps still holding, a B2 failed made included). P2
    # alone, frozen anywhere above the need, would lower a load the leaking clamps no longer hold; and B2 open in its
    # switching band cannot tell a refill from a frozen P2 (a P2 comparator reset by a power loss, or frozen during
    # the refill), so it is no permit either.
    fed_hold = b2 and p2 >= cfg.hold_fault_pa + cfg.p2_tolerance_pa
    return Signals(
        estop=inputs.estop or inputs.command is Command.ESTOP,
        release_begun=state.release_begun,
        unmeasured_ns=unmeasured,
        raise_stalled=unmeasured >= cfg.stall_time_ns,
        b2=b2,
        p2_pa=p2,
        p2_made=p2_made,
        clamps_made=made,
        clamps_open=not b2 and not p2_made,
        confirm_ns=confirm_ns,
        confirmed=made and confirm_ns >= cfg.confirm_delay_ns and not clamp_error,
        clamp_disc_ns=clamp_disc,
        clamp_error=clamp_error,
        clamp_ack=state.clamp_ack and clamp_error,
        a1=a1,
        x1_m=x1,
        x1_home=x1_home,
        x1_top=x1 >= cfg.top_m,
        home_disc_ns=home_disc,
        home_error=home_error,
        home_ack=state.home_ack and home_error,
        home_confirmed=a1 and x1_home and not home_error,
        home_both=a1 and x1_home,
        mode_ns=mode_ns,
        stall_ref_m=stall_ref,
        stall_ns=stall_ns,
        b1=inputs.b1,
        lower_flow_ns=flow_ns,
        lower_credit_ns=credit_ns,
        feed_low_ns=feed_low,
        feed_ok_ns=feed_ok,
        feed_proven=feed_ok >= cfg.feed_time_ns,
        hold_low=hold_low,
        hold_reported=hold_reported,
        hold_lost_up=hold_lost_up,
        fed_hold=fed_hold,
    )


# --- reasons ----------------------------------------------------------------------------------------------
def _s(ns: int) -> str:
    return f"{ns / NS_PER_S:.2f} s"


def _clamp_detail(sig: Signals) -> str:
    if sig.clamp_error:
        return "clamp channels disagreed; both must read open before they count again"
    if not sig.b2:
        return "B2 open"
    if not sig.p2_made:
        return f"P2 reads {sig.p2_pa / 1e6:.2f} MPa"
    return "debouncing"


def _verb(mode: Mode) -> str:
    return {Mode.RAISING: "raising", Mode.LOWERING: "lowering", Mode.FAULT_LOWERING: "lowering"}.get(mode, "holding")


def _doing(mode: Mode) -> str:
    return {Mode.CLAMPING: "clamping", Mode.RELEASING: "releasing"}.get(mode, _verb(mode))


def _monitor_reason(
    monitor: Monitor, mode: Mode, state: InterlockState, sig: Signals, cfg: InterlockConfig
) -> str | None:
    """The fault text if ``monitor`` trips in this scan, else None."""
    if monitor is Monitor.MADE_WHILE_RELEASED:
        if sig.b2:
            return "B2 made while clamps released (switch stuck closed?)"
        if sig.p2_made:
            return f"P2 reads {sig.p2_pa / 1e6:.2f} MPa while clamps released (transducer fault?)"
    elif monitor is Monitor.SUPPLY_LOST:
        if not sig.b1:
            return (
                f"supply lost: the pump delivered nothing (B1 open) while {_doing(mode)}; it is cancelled, "
                "and nothing moves until a reset and a new command"
            )
    elif monitor is Monitor.MADE_TOO_SOON:
        if state.stroke_check and (sig.b2 or sig.p2_made) and sig.mode_ns < cfg.clamp_stroke_min_ns:
            which = "B2" if sig.b2 else "P2"
            return (
                f"{which} made {_s(sig.mode_ns)} after clamping began, sooner than the shortest clamp stroke "
                f"{_s(cfg.clamp_stroke_min_ns)}"
            )
    elif monitor is Monitor.CONFIRMATION_LOST:
        if not sig.confirmed:
            return f"clamp confirmation lost while {_verb(mode)} ({_clamp_detail(sig)})"
    elif monitor is Monitor.CLAMP_FEED:
        if sig.feed_low_ns >= cfg.feed_time_ns:
            return (
                f"clamp pressure low while fed: P2 {sig.p2_pa / 1e6:.2f} MPa, below {cfg.feed_min_pa / 1e6:.2f} "
                f"MPa for {_s(cfg.feed_time_ns)} or longer (a leak?)"
            )
    elif monitor is Monitor.HOLD_MARGIN:
        if sig.hold_low and not sig.hold_reported:
            if sig.p2_pa >= cfg.hold_fault_pa:
                return (
                    f"clamp hold margin gone: B2 opened with the clamps locked (P2 reads {sig.p2_pa / 1e6:.3f} MPa); "
                    f"by B2 the pressure is below its reset point {cfg.b2_reset_pa / 1e6:.3f} MPa and falling (the "
                    f"load needs {cfg.hold_need_pa / 1e6:.3f} MPa; a leak, or P2 or B2 failed?)"
                )
            return (
                f"clamp hold margin gone: P2 {sig.p2_pa / 1e6:.3f} MPa, below {cfg.hold_fault_pa / 1e6:.3f} MPa "
                f"(the load needs {cfg.hold_need_pa / 1e6:.3f} MPa; a leak?)"
            )
    elif monitor is Monitor.CLAMP_DISCREPANCY:
        if sig.clamp_error and not sig.clamp_ack:
            return (
                f"clamp channels disagree: B2 {'made' if sig.b2 else 'open'}, P2 {sig.p2_pa / 1e6:.2f} MPa, "
                f"for {_s(cfg.clamp_discrepancy_ns)} or longer"
            )
    elif monitor is Monitor.HOME_DISCREPANCY:
        if sig.home_error and not sig.home_ack:
            return (
                f"home channels disagree: A1 {'made' if sig.a1 else 'open'}, transducer {sig.x1_m:.3f} m, "
                f"for {_s(cfg.home_discrepancy_ns)} or longer"
            )
    elif monitor is Monitor.STALL:
        stalled_ns = sig.unmeasured_ns if mode is Mode.RAISING else sig.stall_ns
        if stalled_ns >= cfg.stall_time_ns:
            return (
                f"stall: less than {cfg.stall_min_travel_m * 1e3:g} mm of measured motion in "
                f"{_s(stalled_ns)} while {_verb(mode)} (transducer {sig.x1_m:.3f} m)"
            )
    elif monitor is Monitor.CLAMP_WATCHDOG:
        if sig.mode_ns >= cfg.clamp_timeout_ns:
            return f"clamp watchdog: clamps not confirmed within {_s(cfg.clamp_timeout_ns)} ({_clamp_detail(sig)})"
    elif monitor is Monitor.LOWER_WATCHDOG:
        if sig.mode_ns >= cfg.lower_timeout_ns:
            return f"lower watchdog: home not reached within {_s(cfg.lower_timeout_ns)}"
    elif monitor is Monitor.RELEASE_WATCHDOG:
        if sig.mode_ns >= cfg.release_timeout_ns and not sig.clamps_open:
            return (
                f"release watchdog: {'B2' if sig.b2 else 'P2'} still made {_s(cfg.release_timeout_ns)} after "
                "the release began"
            )
    return None


def _automatic(
    event: Event, mode: Mode, state: InterlockState, inputs: Inputs, sig: Signals, cfg: InterlockConfig
) -> bool:
    if event is Event.CONFIRMED:
        return sig.confirmed and (not state.stroke_check or sig.mode_ns >= cfg.clamp_stroke_min_ns)
    if event is Event.AT_TOP:
        return sig.x1_top
    if event is Event.AT_HOME:
        return sig.home_both and not sig.unmeasured_ns
    if event is Event.HOLD_RELEASED:
        # Out of a holding fault the lowering also ends once P2 no longer says the fed clamps hold the load.
        held = inputs.command is (Command.RAISE if mode is Mode.RAISING else Command.LOWER)
        return not held or mode is Mode.FAULT_LOWERING and not sig.fed_hold
    if event is Event.RELEASE_DONE:
        return sig.mode_ns >= cfg.release_time_ns and sig.clamps_open
    raise AssertionError(f"{event} is not an automatic event")  # programming error


def _hold_reason(mode: Mode, fault: str | None) -> str:
    if mode is Mode.ESTOP:
        return "E-stop active; reset required"
    if mode is Mode.FAULT:
        return f"fault latched ({fault}); reset required"
    if mode is Mode.FAULT_HOLD:
        return f"fault latched ({fault}); the clamps are kept fed with the load up: only lowering home, then reset"
    return "power returned; reset required"


def _guard_holds(guard: Guard, sig: Signals) -> bool:
    return {
        Guard.CLAMPS_OPEN: sig.clamps_open,
        Guard.OPEN_SINCE_RELEASE: sig.clamps_open or not sig.release_begun,
        Guard.CLAMPS_CONFIRMED: sig.confirmed,
        Guard.HOME_CONFIRMED: sig.home_confirmed,
        Guard.RAISE_ACCOUNTED: not sig.unmeasured_ns,
        Guard.RAISE_MEASURED: not sig.raise_stalled,
        Guard.CLAMP_FEED_PROVEN: sig.feed_proven,
        Guard.NOT_HOME: not sig.home_both or sig.unmeasured_ns > 0,
        Guard.NOT_TOP: not sig.x1_top,
        Guard.ESTOP_RELEASED: not sig.estop,
        Guard.HOLD_KEPT: not sig.hold_lost_up,
        Guard.FED_HOLD: sig.fed_hold,
        Guard.HOLD_LOST: sig.hold_lost_up,
    }[guard]


def _guard_reason(guard: Guard, sig: Signals, cfg: InterlockConfig) -> str:
    if guard is Guard.OPEN_SINCE_RELEASE:
        return f"a release has begun: the clamp channels must read open first ({'B2' if sig.b2 else 'P2'} made)"
    if guard is Guard.CLAMPS_OPEN:
        if sig.b2:
            return "B2 made while clamps released (switch stuck closed?)"
        return f"P2 reads {sig.p2_pa / 1e6:.2f} MPa while clamps released (transducer fault?)"
    if guard is Guard.CLAMPS_CONFIRMED:
        return f"clamps not confirmed ({_clamp_detail(sig)})"
    if guard is Guard.HOME_CONFIRMED:
        if not sig.a1:
            return "lift not at home (A1 open)"
        if not sig.x1_home:
            return f"lift not at home (transducer reads {sig.x1_m:.3f} m)"
        return "lift not at home (home channels disagreed; both must read not-home before home counts again)"
    if guard is Guard.RAISE_ACCOUNTED:
        return f"Y1 ran {_s(sig.unmeasured_ns)} with no measured motion on X1 since the last lowering; lower first"
    if guard is Guard.RAISE_MEASURED:
        return f"Y1 ran {_s(sig.unmeasured_ns)} with no measured motion on X1 (stall); lower first"
    if guard is Guard.CLAMP_FEED_PROVEN:
        return (
            f"clamp feed not proven: P2 reads {sig.p2_pa / 1e6:.3f} MPa; it must read at least "
            f"{cfg.feed_min_pa / 1e6:.3f} MPa (the regulated pressure less the feed margin) for "
            f"{_s(cfg.feed_time_ns)} while Y2 feeds, {_s(sig.feed_ok_ns)} so far (a leak?)"
        )
    if guard is Guard.NOT_HOME:
        return f"already at home (A1 made, transducer reads {sig.x1_m:.3f} m)"
    if guard is Guard.NOT_TOP:
        return f"at end of stroke (transducer reads {sig.x1_m:.3f} m)"
    if guard is Guard.HOLD_KEPT:
        return (
            f"the clamp hold is lost with the load off home (P2 {sig.p2_pa / 1e6:.3f} MPa, B2 "
            f"{'made' if sig.b2 else 'open'}: below the hold fault point; A1 {'made' if sig.a1 else 'open'}, "
            f"transducer {sig.x1_m:.3f} m): the fault's cause is present"
        )
    if guard is Guard.HOLD_LOST:
        return "the clamps are not losing their hold with the load up (a fault latched; reset required)"
    if guard is Guard.FED_HOLD:
        return (
            f"P2 reads {sig.p2_pa / 1e6:.3f} MPa, B2 {'made' if sig.b2 else 'open'}: the fed clamps do not surely "
            f"hold the load (both channels must show it: B2 made, P2 at least "
            f"{(cfg.hold_fault_pa + cfg.p2_tolerance_pa) / 1e6:.3f} MPa)"
        )
    return "E-stop still pressed"


def _absent_reason(mode: Mode, command: Command, fault: str | None, sig: Signals) -> str:
    name = command.value
    if mode in LATCHED:
        return f"{name} refused: {_hold_reason(mode, fault)}"
    if command is Command.RESET:
        return "reset refused: nothing to reset"
    if mode in MOTION:
        return f"{name} refused: {_verb(mode)} in progress; stop first"
    if command in (Command.RAISE, Command.LOWER):
        if mode in (Mode.UNCLAMPED, Mode.RELEASING):
            return f"{name} refused: clamps not confirmed (clamps released)"
        if mode is Mode.HELD:
            return f"{name} refused: clamps not confirmed (held after a stop or reset; clamp first)"
        return f"{name} refused: clamps not confirmed ({_clamp_detail(sig)})"
    return f"{name} refused: not possible in {mode.value}"


def _command_event(command: Command, state: InterlockState, sig: Signals) -> Event | None:
    if command is Command.RESET:
        if sig.hold_lost_up and (state.mode, Event.RESET_HOLD_LOST) in TRANSITIONS:
            return Event.RESET_HOLD_LOST
        return Event.RESET_HELD if state.clamp_request else Event.RESET_RELEASED
    return _COMMAND_EVENTS.get(command)


def _decide(
    mode: Mode, command: Command, state: InterlockState, fault: str | None, sig: Signals, cfg: InterlockConfig
) -> tuple[Event | None, str | None]:
    """The event a command raises in ``mode`` if its row exists and its guards hold, else its refusal."""
    event = _command_event(command, state, sig)
    if event is None:
        return None, None
    rule = TRANSITIONS.get((mode, event))
    if rule is None:
        return None, _absent_reason(mode, command, fault, sig)
    for guard in rule.guards:
        if not _guard_holds(guard, sig):
            return None, f"{command.value} refused: {_guard_reason(guard, sig, cfg)}"
    return event, None


def _safety_event(
    mode: Mode, state: InterlockState, inputs: Inputs, sig: Signals, cfg: InterlockConfig
) -> tuple[Event | None, Monitor | None, str | None]:
    """The highest-priority automatic event of this scan and, for a fault, its monitor and reason."""
    if sig.estop:
        return Event.ESTOP, None, None
    for monitor, modes in MONITORS.items():
        # In a latched stop a reporting monitor only reports (_report): the stop stays; FAULT_HOLD runs the pump,
        # so its lost supply acts.
        if mode in modes and (mode not in LATCHED or monitor not in REPORTING):
            reason = _monitor_reason(monitor, mode, state, sig, cfg)
            if reason is not None:
                keep = mode in HOLD_KEEPING.get(monitor, ()) and not sig.home_both
                return (Event.HOLD_FAULT if keep else Event.FAULT), monitor, reason
    for event in AUTOMATIC.get(mode, ()):
        if _automatic(event, mode, state, inputs, sig, cfg):
            return event, None, None
    return None, None, None


def _report(mode: Mode, state: InterlockState, sig: Signals, cfg: InterlockConfig) -> tuple[Monitor, str] | None:
    """In a latched stop: the first reporting monitor that trips, and its fault text. A channel fault is reported
    where no fault is yet; the hold margin whatever was reported before (the load may be losing its hold)."""
    for monitor in MONITORS:
        if (
            monitor in REPORTING
            and mode in MONITORS[monitor]
            and (monitor is Monitor.HOLD_MARGIN or state.fault is None)
        ):
            reason = _monitor_reason(monitor, mode, state, sig, cfg)
            if reason is not None:
                return monitor, reason
    return None


def _warning(mode: Mode, sig: Signals, cfg: InterlockConfig, hold_armed: bool) -> str | None:
    """A falling hold margin: the clamps locked and armed, P2 below B2's reset point (a fault latches lower)."""
    if mode in UNCONFIRMED_HOLD and hold_armed and sig.p2_pa <= cfg.b2_reset_pa:
        return (
            f"clamp hold margin falling: P2 below B2's reset point ({cfg.b2_reset_pa / 1e6:.3f} MPa) with the "
            f"clamps not fed; a fault latches below {cfg.hold_fault_pa / 1e6:.3f} MPa (the load needs "
            f"{cfg.hold_need_pa / 1e6:.3f} MPa)"
        )
    return None


_LATCHING = (Event.FAULT, Event.HOLD_FAULT, Event.ESTOP, Event.POWER_ON)
_ENDS_MOTION = (Event.HOLD_RELEASED, Event.AT_TOP, Event.AT_HOME)


def step(state: InterlockState, inputs: Inputs, dt_ns: int, config: InterlockConfig) -> tuple[InterlockState, Outputs]:
    """One PLC scan of ``dt_ns`` ns: read the inputs, take at most one automatic event and one command, set the
    coils."""
    if not inputs.powered:
        # The PLC is off: only the retentive memory survives, and every coil is dead.
        rule = TRANSITIONS.get((state.mode, Event.POWER_LOST))
        off = rule.target if rule is not None else state.mode
        return InterlockState(
            mode=off,
            clamp_request=state.clamp_request,
            release_begun=state.release_begun,
            unmeasured_ns=state.unmeasured_ns,
            fault=state.fault,
            fault_monitor=state.fault_monitor,
            clamp_error=state.clamp_error,
            clamp_ack=state.clamp_ack,
            home_error=state.home_error,
            home_ack=state.home_ack,
            hold_armed=state.hold_armed,
            hold_reported=state.hold_reported,
        ), Outputs(COILS[off])
    sig = _signals(state, inputs, dt_ns, config)
    mode = state.mode
    event: Event | None
    monitor: Monitor | None
    reason: str | None
    if mode is Mode.POWER_OFF:
        event, monitor, reason = Event.POWER_ON, None, None
    else:
        event, monitor, reason = _safety_event(mode, state, inputs, sig, config)
    if event is not None:
        mode = TRANSITIONS[(mode, event)].target
    faulted = event in (Event.FAULT, Event.HOLD_FAULT)
    fault, fault_monitor = (reason, monitor) if faulted else (state.fault, state.fault_monitor)
    # A latched stop stays, but a reporting monitor records what it finds there (the clamps losing their hold),
    # from the stop's first scan on (power return included).
    report = _report(mode, state, sig, config) if mode in LATCHED and not faulted else None
    if report is not None:
        fault_monitor, fault = report
    refused = None
    accepted: Event | None = None
    # A command that ended a motion (or was present when it ended) is not also executed; in a motion
    # mode the only command is the one being held.
    if mode not in MOTION and event not in _ENDS_MOTION:
        if inputs.command is Command.RESET and event in _LATCHING and mode is not state.mode:
            refused = f"reset refused: {mode.value} latched in this scan; reset again"
        elif (
            mode is Mode.FAULT_HOLD
            and event in _LATCHING
            and state.mode is not mode
            and inputs.command is not Command.NONE
        ):
            refused = f"{inputs.command.value} refused: FAULT_HOLD latched in this scan; command again"
        elif inputs.command is Command.RESET and report is not None:
            refused = "reset refused: a fault was reported in this scan; reset again"
        else:
            accepted, refused = _decide(mode, inputs.command, state, fault, sig, config)
            if accepted is not None:
                mode = TRANSITIONS[(mode, accepted)].target
    clamp_request = True if mode is Mode.CLAMPING else False if mode is Mode.UNCLAMPED else state.clamp_request
    release_begun = (
        True if mode is Mode.RELEASING else False if mode in (Mode.CLAMPED, Mode.UNCLAMPED) else state.release_begun
    )
    hold_armed = True if mode in CONFIRMED else False if mode in (Mode.RELEASING, Mode.UNCLAMPED) else state.hold_armed
    reported = sig.hold_reported or Monitor.HOLD_MARGIN in (monitor, fault_monitor)
    # ... until the clamps leave the locked modes (a reset to HELD keeps it: at home, where a reset is accepted, a
    # chattering B2 would otherwise latch the fault again at its next open bounce).
    hold_reported = reported and (sig.hold_low or (mode in LOCKED and sig.hold_reported))
    if mode is Mode.CLAMPING:
        stroke_check = state.stroke_check if state.mode is Mode.CLAMPING else state.mode is Mode.UNCLAMPED
    else:
        stroke_check = False
    clamp_ack, home_ack = sig.clamp_ack, sig.home_ack
    if accepted in _RESETS:
        # The reset acknowledges the fault it clears, a channel error included; a channel error latched
        # meanwhile (in a stop, or behind another fault) still trips its monitor once after the reset.
        clamp_ack = clamp_ack or (sig.clamp_error and fault_monitor is Monitor.CLAMP_DISCREPANCY)
        home_ack = home_ack or (sig.home_error and fault_monitor is Monitor.HOME_DISCREPANCY)
        fault, fault_monitor = None, None
    elif accepted is Event.RESET_HOLD_LOST:
        # The stop is acknowledged, its cause (the hold lost with the load up) is not: the fault stays latched.
        refused = (
            f"reset refused: {_guard_reason(Guard.HOLD_KEPT, sig, config)}; the {state.mode.value} is acknowledged "
            "and the fault stays: clamp to feed the clamps again, then lower home"
        )
        if fault is None:
            fault, fault_monitor = _monitor_reason(Monitor.HOLD_MARGIN, mode, state, sig, config), Monitor.HOLD_MARGIN
    if mode in MOTION and state.mode is not mode:
        stall_ref, stall_ns = sig.x1_m, 0
    elif mode in MOTION:
        stall_ref, stall_ns = sig.stall_ref_m, sig.stall_ns
    else:
        stall_ref, stall_ns = 0.0, 0
    # Y1's scan is counted when it is decided: a power loss, a lost supply or an E-stop may cut it short.
    unmeasured = min(config.stall_time_ns, sig.unmeasured_ns + dt_ns) if mode is Mode.RAISING else sig.unmeasured_ns
    new_state = InterlockState(
        mode=mode,
        clamp_request=clamp_request,
        release_begun=release_begun,
        unmeasured_ns=unmeasured,
        fault=fault,
        fault_monitor=fault_monitor,
        stroke_check=stroke_check,
        p2_made=sig.p2_made,
        confirm_ns=sig.confirm_ns,
        clamp_disc_ns=sig.clamp_disc_ns,
        clamp_error=sig.clamp_error,
        clamp_ack=clamp_ack,
        home_disc_ns=sig.home_disc_ns,
        home_error=sig.home_error,
        home_ack=home_ack,
        mode_ns=sig.mode_ns if mode is state.mode else 0,
        stall_ref_m=stall_ref,
        stall_ns=stall_ns,
        lower_flow_ns=sig.lower_flow_ns if mode in LOWERINGS else 0,
        lower_credit_ns=sig.lower_credit_ns if mode in LOWERINGS else 0,
        feed_low_ns=sig.feed_low_ns if mode in CONFIRMED else 0,
        feed_ok_ns=sig.feed_ok_ns if mode in FEEDING else 0,
        hold_armed=hold_armed,
        hold_reported=hold_reported,
    )
    return new_state, Outputs(
        COILS[mode],
        confirmed=sig.confirmed,
        feed_proven=sig.confirmed and sig.feed_proven,
        home=sig.home_confirmed,
        refused=refused,
        warning=_warning(mode, sig, config, hold_armed),
    )


def check_command(state: InterlockState, command: Command, inputs: Inputs, config: InterlockConfig) -> str | None:
    """Why ``command`` would be refused now (None if it would be accepted), to answer a service call before
    the next scan. Uses the same rows, guards and reasons as :func:`step`."""
    if state.mode is Mode.POWER_OFF or not inputs.powered:
        return f"{command.value} refused: no control power"
    sig = _signals(state, replace(inputs, command=command), 0, config)
    if command in (Command.NONE, Command.STOP, Command.ESTOP):
        return None
    if state.mode in MOTION and command is (Command.RAISE if state.mode is Mode.RAISING else Command.LOWER):
        return None  # a hold-to-run refresh
    return _decide(state.mode, command, state, state.fault, sig, config)[1]


#: Callable type of :func:`step`, for the verification that runs it unchanged.
StepFunction = Callable[[InterlockState, Inputs, int, InterlockConfig], tuple[InterlockState, Outputs]]
