"""The cell supervisor: who may be in the lift zone, and when the lift may move. A pure, declared table.

Two machines share the lift zone (:mod:`youbot_cell.zone`). The supervisor owns the two
cross-interlocks, computed every tick from *measured* signals only:

- **permit**: the robot (base or arm) may be in the zone. Given only while the lift is *ready*:
  clamped (B2 made), stationary at working height (its stroke transducer), no fault, no E-stop.
- **robot clear**: the lift may energise Y1 or YN1 or release the clamps (it de-energises them
  the tick it loses it). Given only while the robot is measured wholly outside the zone and the
  permit is off.

The two are never given together, and one never follows the other directly. Every consumer reads
them late (a node acts on the previous tick's message; ``delay_ticks``), so between the two the
supervisor passes through a mode that gives neither, and stays there until the other side can have
seen it: :class:`Mode.WITHDRAWN` (permit off, the robot outside) before the lift is cleared, and
:class:`Mode.LOCKING` (clear off, the lift still ready) before the robot is permitted. A lift that is not ready while the robot is inside, or any E-stop, makes the robot hold
still (``robot_hold``); both latch until a ``reset``. After a reset with the robot still inside,
the robot may only leave (:class:`Mode.RETREAT`): it gets no permit to work until the lift is ready
again, and the lift stays locked until the robot is out.

The table is :data:`TRANSITIONS` (mode, event) -> mode, and :data:`OUTPUTS` says what each mode
gives. :func:`step` derives one event per tick from the inputs, in :data:`PRIORITY` order, and
looks it up; an event a mode has no row for leaves it where it is. :func:`validate_table` checks
the safety rules on the table itself, and ``tests/youbot_cell/test_supervisor.py`` explores every input
sequence on an abstract robot and lift with the real one-tick delays.

At start-up the robot is seen outside (one tick's delay), the lift is cleared, reports ready, is
locked, and the robot is permitted:

>>> s, seen = CellState(), []
>>> for tick in range(5):
...     s, out = step(s, CellInputs(lift_ready=tick >= 2, robot_inside=False))
...     seen.append(s.mode.value)
>>> seen
['retreat', 'lift_busy', 'locking', 'permit', 'permit']
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum

from youbot_core.errors import InputError


class Mode(str, Enum):
    LIFT_BUSY = "lift_busy"  #: the lift may move; the robot stays out
    LOCKING = "locking"  #: the lift is ready; waiting until it has seen robot clear withdrawn
    PERMIT = "permit"  #: the lift is ready and locked; the robot may enter
    ROBOT_IN = "robot_in"  #: the robot is in the zone; the lift is locked
    WITHDRAWN = "withdrawn"  #: the lift asked to move; waiting until the robot has seen it and is out
    HOLD = "hold"  #: the lift stopped being ready with the robot inside: the robot holds (latched)
    RETREAT = "retreat"  #: after a reset in the zone: the robot may only leave; the lift stays locked
    ESTOP = "estop"  #: cell E-stop: both machines stopped (latched)


class Event(str, Enum):
    ESTOP = "estop"  #: the cell E-stop is pressed, or the lift reports its own E-stop
    LIFT_LOST = "lift_lost"  #: the lift is not ready while the robot is inside
    RESET = "reset"  #: the operator's reset (only with no E-stop pressed)
    ROBOT_LEFT = "robot_left"  #: the robot is measured wholly outside the zone
    ROBOT_ENTERED = "robot_entered"  #: some part of the robot is measured inside the zone
    MOTION_REQUEST = "motion_request"  #: the lift wants to raise, lower or release
    SETTLED = "settled"  #: neither permit nor robot clear given, the robot outside, for the consumers' delay
    LIFT_READY = "lift_ready"  #: clamped, still at working height, no fault, no E-stop, and not asking to move
    LIFT_NOT_READY = "lift_not_ready"


@dataclass(frozen=True)
class Outputs:
    """What a mode gives: ``permit`` (the robot may be in the zone), ``robot_clear`` (the lift may
    move or release), ``robot_hold`` (the robot holds still), ``fault`` (an ERROR to report)."""

    permit: bool = False
    robot_clear: bool = False
    robot_hold: bool = False
    fault: str = ""


OUTPUTS: dict[Mode, Outputs] = {
    Mode.LIFT_BUSY: Outputs(robot_clear=True),
    Mode.LOCKING: Outputs(),
    Mode.PERMIT: Outputs(permit=True),
    Mode.ROBOT_IN: Outputs(permit=True),
    Mode.WITHDRAWN: Outputs(),
    Mode.HOLD: Outputs(robot_hold=True, fault="the lift stopped being ready with the robot in the zone"),
    Mode.RETREAT: Outputs(),
    Mode.ESTOP: Outputs(robot_hold=True, fault="cell E-stop"),
}

#: Modes in which the robot may be inside the zone (by the table's own account).
ROBOT_MAY_BE_INSIDE = frozenset({Mode.PERMIT, Mode.ROBOT_IN, Mode.WITHDRAWN, Mode.HOLD, Mode.RETREAT, Mode.ESTOP})

TRANSITIONS: dict[tuple[Mode, Event], Mode] = {
    **{(m, Event.ESTOP): Mode.ESTOP for m in Mode},
    (Mode.ESTOP, Event.RESET): Mode.RETREAT,  # out of an E-stop the robot first leaves (or is already out)
    (Mode.ROBOT_IN, Event.LIFT_LOST): Mode.HOLD,
    (Mode.WITHDRAWN, Event.LIFT_LOST): Mode.HOLD,
    (Mode.PERMIT, Event.LIFT_LOST): Mode.HOLD,
    (Mode.HOLD, Event.RESET): Mode.RETREAT,
    (Mode.LIFT_BUSY, Event.LIFT_READY): Mode.LOCKING,
    (Mode.LIFT_BUSY, Event.ROBOT_ENTERED): Mode.HOLD,  # entered without a permit: stop it there
    (Mode.LOCKING, Event.ROBOT_ENTERED): Mode.HOLD,
    (Mode.LOCKING, Event.LIFT_NOT_READY): Mode.LIFT_BUSY,  # it moved on the old robot clear
    (Mode.LOCKING, Event.SETTLED): Mode.PERMIT,
    (Mode.PERMIT, Event.ROBOT_ENTERED): Mode.ROBOT_IN,
    (Mode.PERMIT, Event.LIFT_NOT_READY): Mode.WITHDRAWN,
    (Mode.PERMIT, Event.MOTION_REQUEST): Mode.WITHDRAWN,
    (Mode.ROBOT_IN, Event.ROBOT_LEFT): Mode.PERMIT,
    (Mode.WITHDRAWN, Event.ROBOT_ENTERED): Mode.ROBOT_IN,  # it was on its way in, with the old permit
    (Mode.WITHDRAWN, Event.SETTLED): Mode.LIFT_BUSY,
    (Mode.RETREAT, Event.SETTLED): Mode.LIFT_BUSY,
}

#: The order in which the inputs of one tick are turned into its one event.
PRIORITY = (Event.ESTOP, Event.LIFT_LOST, Event.RESET, Event.ROBOT_ENTERED, Event.ROBOT_LEFT,
            Event.LIFT_NOT_READY, Event.MOTION_REQUEST, Event.SETTLED, Event.LIFT_READY)


@dataclass(frozen=True)
class CellInputs:
    """One tick's measured signals: ``lift_ready`` (clamped, still at working height, no fault:
    from the lift's B2, stroke transducer and diagnostics), ``robot_inside`` (from the robot's
    joint states and odometry, :func:`youbot_cell.zone.clearance`), ``lift_wants_motion`` (the
    lift's sequence or operator asks to raise, lower or release), ``estop`` (the cell E-stop or the
    lift's own), ``reset`` (the operator's reset)."""

    lift_ready: bool = False
    robot_inside: bool = False
    lift_wants_motion: bool = False
    estop: bool = False
    reset: bool = False


@dataclass(frozen=True)
class CellState:
    """The mode, and for how many ticks of it neither output was given with the robot outside."""

    mode: Mode = Mode.RETREAT  # at start-up nothing is trusted: the lift waits until the robot is seen out
    quiet_ticks: int = 0


def events(state: CellState, inputs: CellInputs, delay_ticks: int) -> list[Event]:
    """Every event the inputs raise this tick, in :data:`PRIORITY` order."""
    raised = {
        Event.ESTOP: inputs.estop,
        Event.LIFT_LOST: inputs.robot_inside and not inputs.lift_ready,
        Event.RESET: inputs.reset and not inputs.estop,
        Event.ROBOT_ENTERED: inputs.robot_inside,
        Event.ROBOT_LEFT: not inputs.robot_inside,
        Event.SETTLED: not inputs.robot_inside and state.quiet_ticks >= delay_ticks,
        Event.MOTION_REQUEST: inputs.lift_wants_motion,
        Event.LIFT_NOT_READY: not inputs.lift_ready,
        # A lift that is cleared and asking to move is still "ready" until its motion shows: locking
        # it then would take the clearance away the tick it starts (and it would never get going).
        Event.LIFT_READY: inputs.lift_ready and not inputs.lift_wants_motion,
    }
    return [e for e in PRIORITY if raised[e]]


def step(state: CellState, inputs: CellInputs, delay_ticks: int = 1) -> tuple[CellState, Outputs]:
    """One tick: the first raised event the mode has a row for moves it; the new mode's outputs.

    ``delay_ticks`` (≥ 1): how many ticks late the robot's nodes act on the permit.
    """
    if delay_ticks < 1:
        raise InputError(f"delay_ticks must be >= 1 (consumers read the previous tick), got {delay_ticks}")
    mode = state.mode
    for event in events(state, inputs, delay_ticks):
        target = TRANSITIONS.get((mode, event))
        if target is not None:
            mode = target
            break
    out = OUTPUTS[mode]
    quiet = not out.permit and not out.robot_clear and not inputs.robot_inside
    counted = (state.quiet_ticks + 1 if mode == state.mode else 1) if quiet else 0
    return replace(state, mode=mode, quiet_ticks=counted), out


def validate_table() -> list[str]:
    """The safety rules, checked on the table itself; the problems found (none expected)."""
    problems = []
    for mode, out in OUTPUTS.items():
        if out.permit and out.robot_clear:
            problems.append(f"{mode.value}: permit and robot clear together")
        if out.robot_clear and mode in ROBOT_MAY_BE_INSIDE:
            problems.append(f"{mode.value}: robot clear where the robot may be inside")
    for (mode, event), target in TRANSITIONS.items():
        before, after = OUTPUTS[mode], OUTPUTS[target]
        quiet_before = not before.permit and not before.robot_clear
        # The lift is cleared after a settled withdrawal, or when a lock it never finished is abandoned.
        if after.robot_clear and not before.robot_clear and not (
                quiet_before and (event is Event.SETTLED or mode is Mode.LOCKING)):
            problems.append(f"{mode.value} --{event.value}--> {target.value}: clears the lift other than "
                            "after a settled mode that gives neither")
        if target is Mode.LOCKING and mode is not Mode.LOCKING and before.permit:
            problems.append(f"{mode.value} --{event.value}--> locking: a lock starts without a permit out")
        # A permit follows a settled lock, or the withdrawal of one (the lift has been locked throughout).
        if after.permit and not before.permit and not (
                quiet_before and (event is Event.SETTLED or mode is Mode.WITHDRAWN)):
            problems.append(f"{mode.value} --{event.value}--> {target.value}: permits the robot other than "
                            "after a settled lock")
        if target is Mode.WITHDRAWN and mode is not Mode.WITHDRAWN and not before.permit:
            problems.append(f"{mode.value} --{event.value}--> withdrawn: only a permit is withdrawn")
        if mode in (Mode.ESTOP, Mode.HOLD) and event not in (Event.RESET, Event.ESTOP):
            problems.append(f"{mode.value} is left by {event.value}, not only by a reset")
        if OUTPUTS[mode].robot_hold and OUTPUTS[target].permit:
            problems.append(f"{mode.value} --{event.value}--> {target.value}: a hold ends in a permit")
    problems += [f"{m.value} has no E-stop row" for m in Mode if (m, Event.ESTOP) not in TRANSITIONS]
    return problems
