"""The lift's interlock PLC: one pure :func:`step` per scan, driven by a declared transition table.

The design's relay logic, made into a scan-deterministic state machine:

1. Y2 energised clamps; the clamp request is latched (retentive across power loss).
2. Y1 (raise) or YN1 (lower) only while the debounced B2 confirms clamp pressure, no fault is
   latched and no E-stop is active. Y1 and YN1 are never energised together.
3. Raise and lower are hold-to-run: the command must be present every scan. Any other command,
   the end of the stroke (raise) or home (lower) stops the motion.
4. Y2 may drop (release) only at home. *Home* is A1 made **and** the logic's own estimate of
   the lowering time still needed is within ``home_tolerance_s``; the estimate integrates the
   Y1/YN1 on-times at nominal speeds, so it is never below the true height under any single
   fault, and a stuck-closed A1 alone cannot make the lift release its load in the air.

Safety reactions, evaluated before any command:

* E-stop (pressed, or the ``estop`` command) drops Y1/YN1 in the same scan, keeps Y2 as it
  is, and latches until ``reset`` (refused while the button is still pressed);
* B2 lost while moving stops the motion in the same scan and latches a fault;
* watchdogs: A1 still made ``raise_a1_timeout_s`` after raising started, or home not
  reached within ``lower_timeout_s`` of lowering, latch a fault;
* power loss: every output drops (the PLC is off); on power return the lift is stopped in
  ``POWER_RESTORED`` with Y2 as it was, and requires a reset. Reset never starts motion.

The overrides in :func:`_safety_overrides` are applied last, whatever the table says.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from enum import Enum

from lift_hydraulics.lift_params import LiftParams

_EPS = 1e-9  # timers accumulate float dt; compare with this slack so 10 x 0.01 s reaches 0.1 s


class Mode(str, Enum):
    POWER_OFF = "POWER_OFF"
    POWER_RESTORED = "POWER_RESTORED"
    UNCLAMPED = "UNCLAMPED"
    CLAMPING = "CLAMPING"
    CLAMPED = "CLAMPED"
    RAISING = "RAISING"
    LOWERING = "LOWERING"
    ESTOP = "ESTOP"
    FAULT = "FAULT"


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
    POWER_ON = "power_on"
    ESTOP = "estop"
    FAULT = "fault"
    B2_CONFIRMED = "b2_confirmed"
    B2_LOST = "b2_lost"
    AT_HOME = "at_home"
    END_OF_STROKE = "end_of_stroke"
    HOLD_RELEASED = "hold_released"
    CLAMP = "clamp"
    RELEASE = "release"
    RAISE = "raise"
    LOWER = "lower"
    STOP = "stop"
    RESET_CLAMPED = "reset_clamped"
    RESET_RELEASED = "reset_released"


POWERED = tuple(m for m in Mode if m is not Mode.POWER_OFF)
MOTION = (Mode.RAISING, Mode.LOWERING)
LATCHED = (Mode.ESTOP, Mode.FAULT, Mode.POWER_RESTORED)

#: The declared transition table. A (mode, event) pair that is absent means: the event has no
#: effect in that mode (for a command: it is refused, with the reason from :func:`refusal`).
TRANSITIONS: dict[tuple[Mode, Event], Mode] = {
    **{(m, Event.POWER_LOST): Mode.POWER_OFF for m in POWERED},
    (Mode.POWER_OFF, Event.POWER_ON): Mode.POWER_RESTORED,
    **{(m, Event.ESTOP): Mode.ESTOP for m in POWERED},
    (Mode.RAISING, Event.FAULT): Mode.FAULT,
    (Mode.LOWERING, Event.FAULT): Mode.FAULT,
    (Mode.UNCLAMPED, Event.CLAMP): Mode.CLAMPING,
    (Mode.UNCLAMPED, Event.RELEASE): Mode.UNCLAMPED,
    (Mode.UNCLAMPED, Event.STOP): Mode.UNCLAMPED,
    (Mode.CLAMPING, Event.CLAMP): Mode.CLAMPING,
    (Mode.CLAMPING, Event.B2_CONFIRMED): Mode.CLAMPED,
    (Mode.CLAMPING, Event.RELEASE): Mode.UNCLAMPED,
    (Mode.CLAMPING, Event.STOP): Mode.CLAMPING,
    (Mode.CLAMPED, Event.CLAMP): Mode.CLAMPED,
    (Mode.CLAMPED, Event.B2_LOST): Mode.CLAMPING,
    (Mode.CLAMPED, Event.RAISE): Mode.RAISING,
    (Mode.CLAMPED, Event.LOWER): Mode.LOWERING,
    (Mode.CLAMPED, Event.RELEASE): Mode.UNCLAMPED,
    (Mode.CLAMPED, Event.STOP): Mode.CLAMPED,
    (Mode.RAISING, Event.END_OF_STROKE): Mode.CLAMPED,
    (Mode.RAISING, Event.HOLD_RELEASED): Mode.CLAMPED,
    (Mode.LOWERING, Event.AT_HOME): Mode.CLAMPED,
    (Mode.LOWERING, Event.HOLD_RELEASED): Mode.CLAMPED,
    **{(m, Event.STOP): m for m in LATCHED},
    **{(m, Event.RESET_CLAMPED): Mode.CLAMPING for m in LATCHED},
    **{(m, Event.RESET_RELEASED): Mode.UNCLAMPED for m in LATCHED},
}

_COMMAND_EVENTS = {
    Command.CLAMP: Event.CLAMP,
    Command.RELEASE: Event.RELEASE,
    Command.RAISE: Event.RAISE,
    Command.LOWER: Event.LOWER,
    Command.STOP: Event.STOP,
}


class TransitionTableError(Exception):
    """The declared transition table breaks one of the structural safety rules (a programming error)."""


def validate_table(table: Mapping[tuple[Mode, Event], Mode]) -> None:
    """Check the structural rules of a transition table; raise :class:`TransitionTableError` naming the rule."""
    for (mode, event), target in table.items():
        if not (isinstance(mode, Mode) and isinstance(event, Event) and isinstance(target, Mode)):
            raise TransitionTableError(f"entry {(mode, event)!r} -> {target!r}: mode, event and target must be enums")
    for mode in POWERED:
        if table.get((mode, Event.POWER_LOST)) is not Mode.POWER_OFF:
            raise TransitionTableError(f"{mode.value}: power loss must lead to POWER_OFF")
        if table.get((mode, Event.ESTOP)) is not Mode.ESTOP:
            raise TransitionTableError(f"{mode.value}: E-stop must lead to ESTOP")
    for (mode, event), target in table.items():
        if target in MOTION and target is not mode and (mode, event) not in (
            (Mode.CLAMPED, Event.RAISE), (Mode.CLAMPED, Event.LOWER)
        ):
            raise TransitionTableError(
                f"{mode.value} --{event.value}--> {target.value}: motion may start only from CLAMPED on its command"
            )
        if mode in LATCHED and target is not mode and event not in (
            Event.RESET_CLAMPED, Event.RESET_RELEASED, Event.POWER_LOST, Event.ESTOP
        ):
            raise TransitionTableError(f"{mode.value} --{event.value}--> {target.value}: a latched mode is left only by reset")
        if target is Mode.UNCLAMPED and mode is not Mode.UNCLAMPED and event not in (Event.RELEASE, Event.RESET_RELEASED):
            raise TransitionTableError(f"{mode.value} --{event.value}--> UNCLAMPED: clamps release only on a release command")
    reached, frontier = {Mode.POWER_OFF}, [Mode.POWER_OFF]
    while frontier:
        here = frontier.pop()
        for (mode, _), target in table.items():
            if mode is here and target not in reached:
                reached.add(target)
                frontier.append(target)
    missing = [m.value for m in Mode if m not in reached]
    if missing:
        raise TransitionTableError(f"modes unreachable from POWER_OFF: {', '.join(missing)}")


validate_table(TRANSITIONS)


@dataclass(frozen=True)
class InterlockConfig:
    """Timing of the interlock, s. ``full_lower_s`` is the nominal full-stroke lowering time."""

    b2_on_delay_s: float
    raise_a1_timeout_s: float
    lower_timeout_s: float
    full_lower_s: float
    raise_to_lower_ratio: float  # lowering time per unit of raising time (A_annulus / A_piston)
    home_tolerance_s: float

    @classmethod
    def from_params(cls, params: LiftParams) -> "InterlockConfig":
        return cls(
            b2_on_delay_s=params.b2_on_delay_s,
            raise_a1_timeout_s=params.raise_a1_timeout_s,
            lower_timeout_s=params.lower_timeout_factor * params.nominal_lower_s,
            full_lower_s=params.nominal_lower_s,
            raise_to_lower_ratio=params.nominal_lower_s / params.nominal_raise_s,
            home_tolerance_s=params.home_tolerance_s,
        )


@dataclass(frozen=True)
class InterlockState:
    """The PLC's memory. ``clamp_request`` and ``height_s`` are retentive (survive power loss).

    ``height_s`` is never reset from A1: it only falls by lowering, so it stays at or above the
    true height (in lowering seconds) whenever the cylinder moved no faster than nominal.
    """

    mode: Mode = Mode.UNCLAMPED  # as commissioned: powered, at home, clamps open
    clamp_request: bool = False
    b2_made_s: float = 0.0  # how long raw B2 has been made, capped at the on-delay
    motion_s: float = 0.0  # time since the current raise/lower started, capped at the watchdog limit
    height_s: float = 0.0  # estimated nominal lowering time left to home, s
    fault: str | None = None


@dataclass(frozen=True)
class Inputs:
    """One scan's inputs: the operator command, the E-stop button, the switches, and control power."""

    command: Command = Command.NONE
    estop: bool = False
    b2: bool = False
    a1: bool = True
    powered: bool = True


@dataclass(frozen=True)
class Outputs:
    y1: bool = False
    yn1: bool = False
    y2: bool = False
    b2_debounced: bool = False
    home: bool = False
    refused: str | None = None


@dataclass(frozen=True)
class _Signals:
    """Derived signals of one scan, shared by the guards and the events."""

    b2_debounced: bool
    home: bool
    at_end: bool
    estop: bool


def _hold_reason(mode: Mode, state: InterlockState) -> str | None:
    if mode is Mode.ESTOP:
        return "E-stop active; reset required"
    if mode is Mode.FAULT:
        return f"fault latched ({state.fault}); reset required"
    if mode is Mode.POWER_RESTORED:
        return "power returned; reset required"
    return None


def _not_home_reason(inputs: Inputs, state: InterlockState) -> str:
    if not inputs.a1:
        return "lift not at home (A1 open)"
    return f"lift not at home (A1 made but {state.height_s:.2f} s of lowering expected)"


def refusal(mode: Mode, command: Command, state: InterlockState, inputs: Inputs, sig: _Signals) -> str | None:
    """Why ``command`` is refused in ``mode``, or None if it is accepted. One source for step() and the node."""
    name = command.value
    if command in (Command.NONE, Command.STOP, Command.ESTOP):
        return None
    held = _hold_reason(mode, state)
    if command is Command.RESET:
        if held is None:
            return "reset refused: nothing to reset"
        if inputs.estop:
            return "reset refused: E-stop still pressed"
        return None
    if held is not None:
        return f"{name} refused: {held}"
    if command is Command.CLAMP:
        if mode is Mode.UNCLAMPED and inputs.b2:
            return "clamp refused: B2 made while clamps released (switch stuck closed?)"
        return None
    if command is Command.RELEASE:
        return None if sig.home else f"release refused: {_not_home_reason(inputs, state)}"
    # raise / lower
    if mode is Mode.UNCLAMPED:
        return f"{name} refused: clamps not confirmed (clamps released)"
    if mode is Mode.CLAMPING or not sig.b2_debounced:
        return f"{name} refused: clamps not confirmed ({'B2 debouncing' if inputs.b2 else 'B2 open'})"
    if command is Command.RAISE and sig.at_end:
        return "raise refused: at end of stroke"
    if command is Command.LOWER and sig.home:
        return "lower refused: already at home (A1 made)"
    return None


def _signals(state: InterlockState, inputs: Inputs, config: InterlockConfig) -> _Signals:
    return _Signals(
        b2_debounced=inputs.b2 and state.b2_made_s >= config.b2_on_delay_s - _EPS,
        home=inputs.a1 and state.height_s <= config.home_tolerance_s + _EPS,
        at_end=state.height_s >= config.full_lower_s - _EPS,
        estop=inputs.estop or inputs.command is Command.ESTOP,
    )


def _safety_event(mode: Mode, state: InterlockState, inputs: Inputs, sig: _Signals, config: InterlockConfig
                  ) -> tuple[Event | None, str | None]:
    """The highest-priority automatic event of this scan and, for a fault, its reason."""
    if sig.estop:
        return Event.ESTOP, None
    if mode in MOTION:
        verb = "raising" if mode is Mode.RAISING else "lowering"
        if not sig.b2_debounced:
            return Event.FAULT, f"B2 lost while {verb}"
        if mode is Mode.RAISING and inputs.a1 and state.motion_s >= config.raise_a1_timeout_s - _EPS:
            return Event.FAULT, f"raise watchdog: A1 still made {config.raise_a1_timeout_s:.1f} s after raise started"
        if mode is Mode.LOWERING and state.motion_s >= config.lower_timeout_s - _EPS:
            return Event.FAULT, f"lower watchdog: home not reached within {config.lower_timeout_s:.1f} s"
        if mode is Mode.RAISING and sig.at_end:
            return Event.END_OF_STROKE, None
        if mode is Mode.LOWERING and sig.home:
            return Event.AT_HOME, None
        held = Command.RAISE if mode is Mode.RAISING else Command.LOWER
        return (None, None) if inputs.command is held else (Event.HOLD_RELEASED, None)
    if mode is Mode.CLAMPING and sig.b2_debounced:
        return Event.B2_CONFIRMED, None
    if mode is Mode.CLAMPED and not sig.b2_debounced:
        return Event.B2_LOST, None
    return None, None


def _command_event(mode: Mode, state: InterlockState, inputs: Inputs) -> Event | None:
    if inputs.command is Command.RESET:
        return Event.RESET_CLAMPED if state.clamp_request else Event.RESET_RELEASED
    return _COMMAND_EVENTS.get(inputs.command)


def _safety_overrides(out: Outputs, mode: Mode, state: InterlockState, sig: _Signals) -> Outputs:
    """Applied last, whatever the table did: the rules no transition may break."""
    y1, yn1, y2 = out.y1, out.yn1, out.y2
    if sig.estop or mode in LATCHED or not sig.b2_debounced:
        y1 = yn1 = False
    if y1 and yn1:
        y1 = yn1 = False
    if state.clamp_request and not sig.home:
        y2 = True
    return replace(out, y1=y1, yn1=yn1, y2=y2)


def step(state: InterlockState, inputs: Inputs, dt: float, config: InterlockConfig) -> tuple[InterlockState, Outputs]:
    """One PLC scan of ``dt`` s: read the inputs, take at most one safety event and one command, set the coils."""
    if not inputs.powered:
        # The PLC is off: only the retentive memory survives, and every coil is dead.
        off = TRANSITIONS.get((state.mode, Event.POWER_LOST), state.mode)
        return InterlockState(mode=off, clamp_request=state.clamp_request, height_s=state.height_s), Outputs()
    if state.mode is Mode.POWER_OFF:
        mode = TRANSITIONS[(Mode.POWER_OFF, Event.POWER_ON)]
        return replace(state, mode=mode), Outputs(y2=state.clamp_request)

    b2_made_s = min(config.b2_on_delay_s, state.b2_made_s + dt) if inputs.b2 else 0.0
    motion_s = min(config.lower_timeout_s, state.motion_s + dt) if state.mode in MOTION else 0.0
    state = replace(state, b2_made_s=b2_made_s, motion_s=motion_s)
    sig = _signals(state, inputs, config)

    mode, fault, refused = state.mode, state.fault, None
    event, reason = _safety_event(mode, state, inputs, sig, config)
    if event is not None:
        mode = TRANSITIONS.get((mode, event), mode)
        if event is Event.FAULT:
            fault = reason
    # A command that ended a motion (or was present when it ended) is not also executed.
    if mode not in MOTION and event not in (Event.HOLD_RELEASED, Event.AT_HOME, Event.END_OF_STROKE):
        refused = refusal(mode, inputs.command, replace(state, fault=fault), inputs, sig)
        if refused is None and event is Event.FAULT and inputs.command is Command.RESET:
            refused = "reset refused: fault latched in this scan; reset again"  # a reset acknowledges a seen fault
        command_event = None if refused else _command_event(mode, state, inputs)
        if command_event is not None:
            target = TRANSITIONS.get((mode, command_event))
            if target is None:
                refused = f"{inputs.command.value} refused: not possible in {mode.value}"
            else:
                mode = target
    clamp_request = state.clamp_request
    if mode is Mode.CLAMPING and state.mode is Mode.UNCLAMPED:
        clamp_request = True
    if mode is Mode.UNCLAMPED:
        clamp_request = False
    if mode in (Mode.CLAMPING, Mode.UNCLAMPED) and state.mode in LATCHED:
        fault = None  # reset acknowledged the fault
    if mode in MOTION and state.mode is not mode:
        motion_s = 0.0
    out = Outputs(
        y1=mode is Mode.RAISING,
        yn1=mode is Mode.LOWERING,
        y2=clamp_request,
        b2_debounced=sig.b2_debounced,
        home=sig.home,
        refused=refused,
    )
    out = _safety_overrides(out, mode, state, sig)
    clamp_request = clamp_request or out.y2
    height_s = state.height_s
    if out.y1:
        height_s = min(config.full_lower_s, height_s + dt * config.raise_to_lower_ratio)
    if out.yn1:
        height_s = max(0.0, height_s - dt)
    new_state = replace(state, mode=mode, clamp_request=clamp_request, motion_s=motion_s, height_s=height_s,
                        fault=fault)
    return new_state, out


def check_command(state: InterlockState, command: Command, inputs: Inputs, config: InterlockConfig) -> str | None:
    """Why ``command`` would be refused now (None if it would be accepted), for answering a service call
    before the next scan. Uses the same :func:`refusal` as :func:`step`."""
    if state.mode is Mode.POWER_OFF or not inputs.powered:
        return f"{command.value} refused: no control power"
    return refusal(state.mode, command, state, replace(inputs, command=command), _signals(state, inputs, config))
