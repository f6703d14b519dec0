"""Interlock rules, one per test, with the exact refusal messages pinned."""

from __future__ import annotations

from dataclasses import replace

import pytest

from lift_hydraulics import interlock
from lift_hydraulics.interlock import (TRANSITIONS, Command, Event, Inputs, InterlockConfig, InterlockState, Mode,
                                       TransitionTableError, validate_table)
from lift_hydraulics.lift_params import LiftParams

CFG = InterlockConfig.from_params(LiftParams())
DT = 0.01
CLAMPED_AT_HOME = InterlockState(mode=Mode.CLAMPED, clamp_request=True, b2_made_s=CFG.b2_on_delay_s)
B2_OK = Inputs(b2=True, a1=True)


def scan(state: InterlockState, n: int = 1, **inputs) -> tuple[InterlockState, interlock.Outputs]:
    out = None
    for _ in range(n):
        state, out = interlock.step(state, Inputs(**{"b2": True, "a1": True, **inputs}), DT, CFG)
    return state, out


def raised(height_s: float = 3.0) -> InterlockState:
    return replace(CLAMPED_AT_HOME, height_s=height_s)


def test_declared_table_is_valid() -> None:
    validate_table(TRANSITIONS)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ({(Mode.RAISING, Event.ESTOP): Mode.CLAMPED}, "RAISING: E-stop must lead to ESTOP"),
        ({(Mode.CLAMPED, Event.POWER_LOST): Mode.CLAMPED}, "CLAMPED: power loss must lead to POWER_OFF"),
        ({(Mode.CLAMPING, Event.RAISE): Mode.RAISING},
         "CLAMPING --raise--> RAISING: motion may start only from CLAMPED on its command"),
        ({(Mode.FAULT, Event.CLAMP): Mode.CLAMPED}, "FAULT --clamp--> CLAMPED: a latched mode is left only by reset"),
        ({(Mode.RAISING, Event.B2_LOST): Mode.UNCLAMPED},
         "RAISING --b2_lost--> UNCLAMPED: clamps release only on a release command"),
    ],
)
def test_table_validation_rejects_unsafe_tables(edit, message) -> None:
    with pytest.raises(TransitionTableError) as info:
        validate_table({**TRANSITIONS, **edit})
    assert str(info.value) == message


def test_unreachable_mode_is_rejected() -> None:
    table = {k: v for k, v in TRANSITIONS.items() if v is not Mode.LOWERING}
    with pytest.raises(TransitionTableError, match="modes unreachable from POWER_OFF: LOWERING"):
        validate_table(table)


def test_clamp_energises_y2_and_waits_for_b2() -> None:
    state, out = scan(InterlockState(), command=Command.CLAMP, b2=False)
    assert state.mode is Mode.CLAMPING and out.y2 and not out.y1


def test_b2_is_debounced_with_an_on_delay() -> None:
    clamping = InterlockState(mode=Mode.CLAMPING, clamp_request=True)
    state, _ = scan(clamping, n=9)  # 9 scans of 10 ms < 0.1 s on-delay
    assert state.mode is Mode.CLAMPING
    state, out = scan(state)
    assert state.mode is Mode.CLAMPED and out.b2_debounced


def test_raise_refused_while_b2_open() -> None:
    clamping = InterlockState(mode=Mode.CLAMPING, clamp_request=True)
    _, out = scan(clamping, command=Command.RAISE, b2=False)
    assert out.refused == "raise refused: clamps not confirmed (B2 open)"
    assert not out.y1


def test_raise_refused_while_b2_debouncing() -> None:
    _, out = scan(InterlockState(mode=Mode.CLAMPING, clamp_request=True), command=Command.RAISE)
    assert out.refused == "raise refused: clamps not confirmed (B2 debouncing)"


def test_raise_refused_when_unclamped() -> None:
    _, out = scan(InterlockState(), command=Command.RAISE, b2=False)
    assert out.refused == "raise refused: clamps not confirmed (clamps released)"


def test_raise_is_hold_to_run() -> None:
    state, out = scan(CLAMPED_AT_HOME, command=Command.RAISE)
    assert state.mode is Mode.RAISING and out.y1 and not out.yn1
    state, out = scan(state, command=Command.NONE, a1=False)
    assert state.mode is Mode.CLAMPED and not out.y1


def test_another_command_stops_motion_without_executing_it() -> None:
    state, _ = scan(raised(), command=Command.LOWER, a1=False)
    state, out = scan(state, command=Command.RAISE, a1=False)
    assert state.mode is Mode.CLAMPED and not out.y1 and not out.yn1
    state, out = scan(state, command=Command.RAISE, a1=False)
    assert state.mode is Mode.RAISING and out.y1 and not out.yn1


def test_lowering_stops_at_home() -> None:
    state, _ = scan(replace(CLAMPED_AT_HOME, height_s=0.02), command=Command.LOWER, a1=False)
    assert state.mode is Mode.LOWERING
    state, out = scan(state, command=Command.LOWER, a1=True)
    assert state.mode is Mode.CLAMPED and not out.yn1 and out.home


def test_lower_refused_at_home() -> None:
    _, out = scan(CLAMPED_AT_HOME, command=Command.LOWER)
    assert out.refused == "lower refused: already at home (A1 made)"


def test_raise_stops_at_end_of_stroke_and_is_refused_there() -> None:
    top = raised(CFG.full_lower_s - 0.001)
    state, _ = scan(top, command=Command.RAISE, a1=False)
    state, out = scan(state, command=Command.RAISE, a1=False)
    assert state.mode is Mode.CLAMPED and not out.y1
    _, out = scan(state, command=Command.RAISE, a1=False)
    assert out.refused == "raise refused: at end of stroke"


def test_release_refused_with_a1_open() -> None:
    _, out = scan(raised(), command=Command.RELEASE, a1=False)
    assert out.refused == "release refused: lift not at home (A1 open)"
    assert out.y2


def test_release_refused_when_a1_made_but_height_estimate_says_up() -> None:
    _, out = scan(raised(0.75), command=Command.RELEASE, a1=True)
    assert out.refused == "release refused: lift not at home (A1 made but 0.75 s of lowering expected)"
    assert out.y2


def test_release_at_home_drops_y2() -> None:
    state, out = scan(CLAMPED_AT_HOME, command=Command.RELEASE)
    assert state.mode is Mode.UNCLAMPED and not out.y2 and out.refused is None


def test_y1_and_yn1_never_together_even_if_the_table_said_so() -> None:
    out = interlock._safety_overrides(interlock.Outputs(y1=True, yn1=True, y2=True), Mode.RAISING, CLAMPED_AT_HOME,
                                      interlock._Signals(b2_debounced=True, home=False, at_end=False, estop=False))
    assert not out.y1 and not out.yn1


def test_losing_b2_while_raising_stops_in_the_same_scan_and_latches() -> None:
    state, _ = scan(raised(), command=Command.RAISE, a1=False)
    state, out = scan(state, command=Command.RAISE, a1=False, b2=False)
    assert state.mode is Mode.FAULT and state.fault == "B2 lost while raising"
    assert not out.y1 and out.y2
    state, out = scan(state, command=Command.RAISE, a1=False)  # B2 back: no automatic resume
    assert state.mode is Mode.FAULT and not out.y1
    assert out.refused == "raise refused: fault latched (B2 lost while raising); reset required"


def test_estop_drops_motion_in_the_same_scan_and_keeps_clamps() -> None:
    state, _ = scan(raised(), command=Command.RAISE, a1=False)
    state, out = scan(state, command=Command.RAISE, a1=False, estop=True)
    assert state.mode is Mode.ESTOP and not out.y1 and not out.yn1 and out.y2


def test_estop_command_latches_like_the_button() -> None:
    state, out = scan(raised(), command=Command.ESTOP, a1=False)
    assert state.mode is Mode.ESTOP and out.y2
    _, out = scan(state, command=Command.LOWER, a1=False)
    assert out.refused == "lower refused: E-stop active; reset required"


def test_reset_refused_while_estop_pressed() -> None:
    state, _ = scan(raised(), estop=True, a1=False)
    _, out = scan(state, command=Command.RESET, estop=True, a1=False)
    assert out.refused == "reset refused: E-stop still pressed"


def test_reset_never_restarts_motion() -> None:
    state, _ = scan(raised(), command=Command.RAISE, a1=False)
    state, _ = scan(state, command=Command.RAISE, a1=False, estop=True)
    state, out = scan(state, command=Command.RESET, a1=False)
    assert state.mode is Mode.CLAMPING and not out.y1 and not out.yn1 and out.y2
    state, out = scan(state, command=Command.NONE, a1=False)
    assert state.mode is Mode.CLAMPED and not out.y1


def test_reset_refused_with_nothing_to_reset() -> None:
    _, out = scan(CLAMPED_AT_HOME, command=Command.RESET)
    assert out.refused == "reset refused: nothing to reset"


def test_reset_in_the_scan_a_fault_latches_is_refused() -> None:
    state, _ = scan(raised(), command=Command.RAISE, a1=False)
    state, out = scan(state, command=Command.RESET, a1=False, b2=False)
    assert state.mode is Mode.FAULT
    assert out.refused == "reset refused: fault latched in this scan; reset again"


def test_raise_watchdog_when_a1_stays_made() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE)
    state, out = scan(state, n=99, command=Command.RAISE)
    assert state.mode is Mode.RAISING
    state, out = scan(state, command=Command.RAISE)
    assert state.mode is Mode.FAULT
    assert state.fault == "raise watchdog: A1 still made 1.0 s after raise started"


def test_lower_watchdog_when_home_is_not_reached() -> None:
    # 1.5 x 7.36 s = 11.04 s
    state, _ = scan(raised(CFG.full_lower_s), command=Command.LOWER, a1=False)
    state, _ = scan(state, n=1104, command=Command.LOWER, a1=False)
    assert state.mode is Mode.LOWERING
    state, out = scan(state, command=Command.LOWER, a1=False)
    assert state.mode is Mode.FAULT and not out.yn1
    assert state.fault == "lower watchdog: home not reached within 11.0 s"


def test_power_loss_drops_every_coil_and_comes_back_stopped() -> None:
    state, _ = scan(raised(), command=Command.RAISE, a1=False)
    state, out = scan(state, command=Command.RAISE, a1=False, powered=False)
    assert state.mode is Mode.POWER_OFF and out == interlock.Outputs()
    assert state.clamp_request and state.height_s > 0  # retentive
    state, out = scan(state, command=Command.RAISE, a1=False)
    assert state.mode is Mode.POWER_RESTORED and out.y2 and not out.y1
    _, out = scan(state, command=Command.RAISE, a1=False)
    assert out.refused == "raise refused: power returned; reset required"


def test_clamp_refused_when_b2_made_while_released() -> None:
    _, out = scan(InterlockState(), command=Command.CLAMP, b2=True)
    assert out.refused == "clamp refused: B2 made while clamps released (switch stuck closed?)"
    assert not out.y2


def test_check_command_answers_like_step() -> None:
    reason = interlock.check_command(raised(), Command.RELEASE, Inputs(b2=True, a1=False), CFG)
    assert reason == "release refused: lift not at home (A1 open)"
    assert interlock.check_command(CLAMPED_AT_HOME, Command.RAISE, B2_OK, CFG) is None
