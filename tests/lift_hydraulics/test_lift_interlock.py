"""Interlock rules, one per test, with the exact refusal and fault messages pinned; the declared tables' validation."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from lift_hydraulics import interlock
from lift_hydraulics.interlock import (AUTOMATIC, COILS, MONITORS, OFF, STOPPED, TRANSITIONS, Coils, Command, Event,
                                       Guard, Inputs, InterlockConfig, InterlockState, Mode, Monitor, Rule,
                                       TransitionTableError, validate_table)
from lift_hydraulics.lift_params import LiftParams

P = LiftParams()
CFG = InterlockConfig.from_params(P)
DT_NS = 10_000_000
FULL = P.clamp_supply_pressure_pa
#: Clamped at home, both clamp channels made and debounced, the clamp feed proven.
CLAMPED_AT_HOME = InterlockState(mode=Mode.CLAMPED, clamp_request=True, p2_made=True, confirm_ns=CFG.confirm_delay_ns,
                                 feed_ok_ns=CFG.feed_time_ns)
UP = 0.2  # m, a height well above home


def scan(state: InterlockState, n: int = 1, **inputs) -> tuple[InterlockState, interlock.Outputs]:
    """``n`` scans with the given inputs; by default clamped (B2 made, P2 full) at home (A1 made, X1 0), the pump
    delivering (B1)."""
    out = None
    for _ in range(n):
        state, out = interlock.step(state, Inputs(**{"b2": True, "p2_pa": FULL, "a1": True, "x1_m": 0.0, "b1": True,
                                                      **inputs}),
                                    DT_NS, CFG)
    return state, out


def up(**inputs) -> dict:
    return {"a1": False, "x1_m": UP, **inputs}


def coils(out: interlock.Outputs) -> Coils:
    return out.coils


# --- the declared tables ----------------------------------------------------------------------------------
def test_declared_tables_are_valid() -> None:
    validate_table(TRANSITIONS)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ({(Mode.RAISING, Event.ESTOP): Rule(Mode.CLAMPED)}, "RAISING: E-stop must lead to ESTOP"),
        ({(Mode.CLAMPED, Event.POWER_LOST): Rule(Mode.CLAMPED)}, "CLAMPED: power loss must lead to POWER_OFF"),
        ({(Mode.HELD, Event.FAULT): Rule(Mode.HELD)}, "HELD: a fault must lead to FAULT"),
        ({(Mode.CLAMPING, Event.RAISE): Rule(Mode.RAISING, (Guard.CLAMPS_CONFIRMED, Guard.NOT_TOP))},
         "CLAMPING --raise--> RAISING: motion may start only from CLAMPED on its command"),
        ({(Mode.CLAMPED, Event.RAISE): Rule(Mode.RAISING, (Guard.NOT_TOP,))},
         "CLAMPED --raise--> RAISING: motion needs the guards clamp_feed_proven, clamps_confirmed, raise_measured"),
        # A raise on confirmed clamps whose feed is not proven (a leak B2 and P2 still confirm): refused at import.
        ({(Mode.CLAMPED, Event.RAISE): Rule(Mode.RAISING, (Guard.CLAMPS_CONFIRMED, Guard.NOT_TOP,
                                                            Guard.RAISE_MEASURED))},
         "CLAMPED --raise--> RAISING: motion needs the guards clamp_feed_proven"),
        ({(Mode.CLAMPED, Event.LOWER): Rule(Mode.LOWERING, (Guard.CLAMPS_CONFIRMED,))},
         "CLAMPED --lower--> LOWERING: motion needs the guards not_home"),
        ({(Mode.FAULT, Event.CLAMP): Rule(Mode.CLAMPED)}, "FAULT --clamp--> CLAMPED: a latched mode is left only by reset"),
        ({(Mode.CLAMPED, Event.RELEASE): Rule(Mode.RELEASING)},
         "CLAMPED --release--> RELEASING: a release needs the guards home_confirmed, raise_accounted"),
        ({(Mode.CLAMPED, Event.STOP): Rule(Mode.RELEASING, (Guard.HOME_CONFIRMED,))},
         "CLAMPED --stop--> RELEASING: a release starts only on its command"),
        ({(Mode.CLAMPED, Event.STOP): Rule(Mode.UNCLAMPED)},
         "CLAMPED --stop--> UNCLAMPED: clamps count as released only after a completed release"),
        ({(Mode.UNCLAMPED, Event.CLAMP): Rule(Mode.CLAMPING)},
         "UNCLAMPED --clamp--> CLAMPING: clamping from open clamps needs the guard clamps_open"),
        ({(Mode.ESTOP, Event.RESET_HELD): Rule(Mode.HELD)},
         "ESTOP --reset_held--> HELD: a reset leads only to HELD or UNCLAMPED, with the E-stop released and the hold "
         "kept"),
        ({(Mode.FAULT, Event.RESET_HELD): Rule(Mode.CLAMPED, (Guard.ESTOP_RELEASED,))},
         "FAULT --reset_held--> CLAMPED: a reset leads only to HELD or UNCLAMPED, with the E-stop released and the "
         "hold kept"),
    ],
)
def test_table_validation_rejects_unsafe_rows(edit, message) -> None:
    with pytest.raises(TransitionTableError) as info:
        validate_table({**TRANSITIONS, **edit})
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("mode", "bad", "message"),
    [
        (Mode.CLAMPED, Coils(y1=True, y2=True, pump=True), "CLAMPED: a motion valve outside RAISING/LOWERING/FAULT_LOWERING"),
        (Mode.RAISING, Coils(y1=True, yn1=True, y2=True, pump=True), "RAISING: Y1 and YN1 together"),
        (Mode.RELEASING, Coils(y2=True, yn2=True, pump=True), "RELEASING: Y2 and YN2 together"),
        (Mode.RAISING, Coils(y1=True, pump=True), "RAISING: motion without Y2 holding the clamps"),
        (Mode.CLAMPING, Coils(y2=True), "CLAMPING: the pump runs exactly when a valve needs it"),
        (Mode.ESTOP, Coils(y2=True, pump=True), "ESTOP: a stopped or waiting mode drives nothing"),
        (Mode.HELD, Coils(pump=False, y2=True), "HELD: the pump runs exactly when a valve needs it"),
        (Mode.POWER_RESTORED, Coils(y2=True, pump=True), "POWER_RESTORED: a stopped or waiting mode drives nothing"),
        (Mode.CLAMPED, Coils(yn2=True, pump=True), "CLAMPED: the release valve YN2 outside RELEASING"),
    ],
)
def test_coil_validation_rejects_unsafe_outputs(mode: Mode, bad: Coils, message: str) -> None:
    with pytest.raises(TransitionTableError) as info:
        validate_table(TRANSITIONS, {**COILS, mode: bad})
    assert str(info.value) == message


def test_monitor_validation_requires_coverage() -> None:
    without_stall = {m: modes for m, modes in MONITORS.items() if m is not Monitor.STALL}
    with pytest.raises(TransitionTableError, match="monitor stall is not declared"):
        validate_table(TRANSITIONS, COILS, without_stall)
    with pytest.raises(TransitionTableError, match="monitor stall must watch FAULT_LOWERING, LOWERING"):
        validate_table(TRANSITIONS, COILS, {**MONITORS, Monitor.STALL: frozenset({Mode.RAISING})})
    narrow = {**MONITORS, Monitor.CONFIRMATION_LOST: frozenset({Mode.RAISING, Mode.LOWERING})}
    with pytest.raises(TransitionTableError, match="monitor confirmation_lost must watch CLAMPED"):
        validate_table(TRANSITIONS, COILS, narrow)
    with pytest.raises(TransitionTableError, match="RAISING: motion is hold-to-run"):
        validate_table(TRANSITIONS, COILS, MONITORS, {**AUTOMATIC, Mode.RAISING: (Event.AT_TOP,)})


def test_unreachable_mode_is_rejected() -> None:
    table = {k: v for k, v in TRANSITIONS.items() if v.target is not Mode.LOWERING}
    with pytest.raises(TransitionTableError, match="modes unreachable from POWER_OFF: LOWERING"):
        validate_table(table)


def test_the_coils_of_a_scan_are_the_declared_coils_of_its_mode() -> None:
    """No override after the table: every scan drives exactly COILS[mode]."""
    for state in (CLAMPED_AT_HOME, replace(CLAMPED_AT_HOME, mode=Mode.HELD), InterlockState()):
        for command in Command:
            nxt, out = interlock.step(state, Inputs(command=command, b2=True, p2_pa=FULL), DT_NS, CFG)
            assert coils(out) == COILS[nxt.mode]


# --- the clamp feed proven before a raise (attack-27c F1) ------------------------------------------------------
def test_a_raise_needs_the_clamp_feed_proven_for_the_feed_time_in_a_row() -> None:
    """Confirmed clamps whose P2 reads 3.30 MPa (above B2's set point, below the fed monitor's 3.35 MPa: a leak the
    pump makes up for) refuse a raise; once P2 has read at least 3.35 MPa for clamp_feed_time_s (0.2 s, 20 scans)
    with Y2 feeding, it is accepted; a scan below the point starts the proof again."""
    leaking = replace(CLAMPED_AT_HOME, feed_ok_ns=0)
    state, out = scan(leaking, p2_pa=3.30e6, command=Command.RAISE)
    assert state.mode is Mode.CLAMPED and out.confirmed and not out.feed_proven
    assert out.refused == (
        "raise refused: clamp feed not proven: P2 reads 3.300 MPa; it must read at least 3.350 MPa (the regulated "
        "pressure less the feed margin) for 0.20 s while Y2 feeds, 0.00 s so far (a leak?)"
    )
    state, out = scan(state, n=18, p2_pa=CFG.feed_min_pa)
    assert state.feed_ok_ns == 18 * DT_NS and not out.feed_proven
    state, out = scan(state, p2_pa=CFG.feed_min_pa, command=Command.RAISE)  # 0.19 s: refused
    assert state.mode is Mode.CLAMPED and (out.refused or "").endswith("0.19 s so far (a leak?)")
    state, out = scan(state, p2_pa=CFG.feed_min_pa, command=Command.RAISE)  # 0.20 s: proven, accepted
    assert out.feed_proven and state.mode is Mode.RAISING
    state, _ = scan(CLAMPED_AT_HOME)
    state, _ = scan(state, p2_pa=CFG.feed_min_pa - 1.0)
    assert state.feed_ok_ns == 0 and scan(state, command=Command.RAISE)[0].mode is Mode.CLAMPED


def test_the_clamp_feed_is_proven_only_while_y2_feeds() -> None:
    """Held (valve centred, pump off) the trapped pressure proves nothing: a clamp from HELD starts the proof again."""
    held = replace(CLAMPED_AT_HOME, mode=Mode.HELD)
    state, _ = scan(held, n=30)
    assert state.feed_ok_ns == 0
    state, _ = scan(state, command=Command.CLAMP)
    assert state.mode is Mode.CLAMPING and state.feed_ok_ns == 0
    state, out = scan(state, n=20)
    assert state.mode is Mode.CLAMPED and out.feed_proven


# --- clamping: two channels, proof of open, shortest stroke, watchdog ---------------------------------------
def test_clamp_energises_y2_and_the_pump() -> None:
    state, out = scan(InterlockState(), command=Command.CLAMP, b2=False, p2_pa=0.0)
    assert state.mode is Mode.CLAMPING and coils(out) == Coils(y2=True, pump=True)


def test_clamps_are_confirmed_only_by_both_channels_after_the_on_delay() -> None:
    clamping = InterlockState(mode=Mode.CLAMPING, clamp_request=True)
    state, _ = scan(clamping, n=15, b2=True, p2_pa=0.0)  # B2 alone never confirms (0.15 s: no discrepancy yet)
    assert state.mode is Mode.CLAMPING
    state, _ = scan(clamping, n=15, b2=False, p2_pa=FULL)  # nor P2 alone
    assert state.mode is Mode.CLAMPING
    state, _ = scan(clamping, n=9)  # both made for 90 ms < the 0.1 s on-delay
    assert state.mode is Mode.CLAMPING
    state, out = scan(state)
    assert state.mode is Mode.CLAMPED and out.confirmed


def test_proof_of_open_b2_made_while_released_is_a_fault() -> None:
    state, out = scan(InterlockState(), b2=True, p2_pa=0.0)
    assert state.mode is Mode.FAULT and state.fault == "B2 made while clamps released (switch stuck closed?)"
    assert coils(out) == OFF


def test_clamp_service_answer_names_a_made_b2() -> None:
    reason = interlock.check_command(InterlockState(), Command.CLAMP, Inputs(b2=True, p2_pa=0.0), CFG)
    assert reason == "clamp refused: B2 made while clamps released (switch stuck closed?)"


def test_b2_made_sooner_than_the_shortest_clamp_stroke_is_a_fault() -> None:
    state, _ = scan(InterlockState(), command=Command.CLAMP, b2=False, p2_pa=0.0)
    state, _ = scan(state, n=9, b2=False, p2_pa=0.0)
    state, out = scan(state, b2=True, p2_pa=0.0)
    assert state.mode is Mode.FAULT and coils(out) == OFF
    assert state.fault == "B2 made 0.10 s after clamping began, sooner than the shortest clamp stroke 1.57 s"


def test_clamp_watchdog() -> None:
    # factor 2 x (1.571 s stroke + 0.246 s to the B2 set point + 0.1 s on-delay) = 3.83 s
    state, _ = scan(InterlockState(), command=Command.CLAMP, b2=False, p2_pa=0.0)
    n = math.ceil(CFG.clamp_timeout_ns / DT_NS)
    state, _ = scan(state, n=n - 2, b2=False, p2_pa=0.0)
    assert state.mode is Mode.CLAMPING
    state, out = scan(state, n=2, b2=False, p2_pa=0.0)
    assert state.mode is Mode.FAULT and state.fault == "clamp watchdog: clamps not confirmed within 3.83 s (B2 open)"


@pytest.mark.parametrize(("state", "inputs", "reason"), [
    (InterlockState(), {"b2": False, "p2_pa": 0.0}, "raise refused: clamps not confirmed (clamps released)"),
    (InterlockState(mode=Mode.CLAMPING, clamp_request=True), {"b2": False, "p2_pa": 0.0},
     "raise refused: clamps not confirmed (B2 open)"),
    (InterlockState(mode=Mode.CLAMPING, clamp_request=True), {}, "raise refused: clamps not confirmed (debouncing)"),
    (replace(CLAMPED_AT_HOME, mode=Mode.HELD), {},
     "raise refused: clamps not confirmed (held after a stop or reset; clamp first)"),
])
def test_raise_refused_unless_clamps_confirmed(state, inputs, reason) -> None:
    _, out = scan(state, command=Command.RAISE, **inputs)
    assert out.refused == reason and not out.y1


# --- motion: hold-to-run, top, home, stall, watchdog --------------------------------------------------------
def test_raise_is_hold_to_run() -> None:
    state, out = scan(CLAMPED_AT_HOME, command=Command.RAISE)
    assert state.mode is Mode.RAISING and coils(out) == Coils(y1=True, y2=True, pump=True)
    state, out = scan(state, **up())
    assert state.mode is Mode.CLAMPED and not out.y1


def test_another_command_stops_motion_without_executing_it() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.LOWER, **up())
    assert state.mode is Mode.LOWERING
    state, out = scan(state, command=Command.RAISE, **up(x1_m=UP - 0.001))
    assert state.mode is Mode.CLAMPED and not out.y1 and not out.yn1
    state, out = scan(state, command=Command.RAISE, **up(x1_m=UP - 0.001))
    assert state.mode is Mode.RAISING and out.y1


def test_raise_stops_at_the_top_band_and_is_refused_there() -> None:
    top = P.stroke_m - P.top_band_m
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE, **up(x1_m=top - 0.001))
    state, out = scan(state, command=Command.RAISE, **up(x1_m=top))
    assert state.mode is Mode.CLAMPED and not out.y1
    _, out = scan(state, command=Command.RAISE, **up(x1_m=top))
    assert out.refused == "raise refused: at end of stroke (transducer reads 0.495 m)"


def test_lowering_stops_when_both_channels_read_home() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.LOWER, **up(x1_m=0.01))
    state, out = scan(state, command=Command.LOWER, a1=False, x1_m=0.0012)  # X1 home, A1 not yet
    assert state.mode is Mode.LOWERING and out.yn1
    state, out = scan(state, command=Command.LOWER, a1=True, x1_m=0.0008)
    assert state.mode is Mode.CLAMPED and not out.yn1 and out.home


def test_lower_refused_at_home() -> None:
    _, out = scan(CLAMPED_AT_HOME, command=Command.LOWER)
    assert out.refused == "lower refused: already at home (A1 made, transducer reads 0.000 m)"


def test_stall_while_raising_latches_a_fault() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE, **up())
    n = CFG.stall_time_ns // DT_NS
    state, _ = scan(state, n=n - 1, command=Command.RAISE, **up())  # the transducer does not move
    assert state.mode is Mode.RAISING
    state, out = scan(state, command=Command.RAISE, **up())
    assert state.mode is Mode.FAULT and coils(out) == OFF
    assert state.fault == "stall: less than 2 mm of measured motion in 0.50 s while raising (transducer 0.200 m)"


def test_no_stall_while_the_transducer_shows_progress() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE, **up())
    x = UP
    for _ in range(200):  # 2 s at 0.0509 m/s: 0.5 mm a scan
        x += P.main.extend_speed_m_s * DT_NS * 1e-9
        state, _ = scan(state, command=Command.RAISE, **up(x1_m=x))
    assert state.mode is Mode.RAISING


def test_lower_watchdog() -> None:
    # 1.5 x 7.36 s = 11.04 s; the transducer creeps down 3 mm a stall period, so the stall check is satisfied
    state, _ = scan(CLAMPED_AT_HOME, command=Command.LOWER, **up(x1_m=0.4))
    n = math.ceil(CFG.lower_timeout_ns / DT_NS)
    x = 0.4
    for _ in range(n - 1):
        x -= 0.006 / 100
        state, _ = scan(state, command=Command.LOWER, **up(x1_m=x))
    assert state.mode is Mode.LOWERING
    state, out = scan(state, command=Command.LOWER, **up(x1_m=x))
    assert state.mode is Mode.FAULT and state.fault == "lower watchdog: home not reached within 11.04 s"


# --- release: home by both channels, vent, watchdog ---------------------------------------------------------
@pytest.mark.parametrize(("inputs", "reason"), [
    (up(), "release refused: lift not at home (A1 open)"),
    ({"a1": True, "x1_m": 0.15}, "release refused: lift not at home (transducer reads 0.150 m)"),
])
def test_release_needs_both_home_channels(inputs, reason) -> None:
    _, out = scan(CLAMPED_AT_HOME, command=Command.RELEASE, **inputs)
    assert out.refused == reason and out.y2 and not out.yn2


def test_release_at_home_vents_then_unclamps() -> None:
    state, out = scan(CLAMPED_AT_HOME, command=Command.RELEASE)
    assert state.mode is Mode.RELEASING and coils(out) == Coils(yn2=True, pump=True)
    state, _ = scan(state, n=CFG.release_time_ns // DT_NS - 1, b2=False, p2_pa=0.0)
    assert state.mode is Mode.RELEASING  # the clamps take the release time to retract
    state, out = scan(state, n=2, b2=False, p2_pa=0.0)
    assert state.mode is Mode.UNCLAMPED and coils(out) == OFF and not state.clamp_request


def test_release_watchdog_when_b2_stays_made() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RELEASE)
    state, _ = scan(state, n=math.ceil(CFG.release_timeout_ns / DT_NS), p2_pa=FULL)  # B2 and P2 stay made
    assert state.mode is Mode.FAULT and state.fault == "release watchdog: B2 still made 2.41 s after the release began"


# --- plausibility: discrepancy latches ---------------------------------------------------------------------
def test_home_discrepancy_latches_once_and_blocks_home_until_both_read_not_home() -> None:
    state, _ = scan(CLAMPED_AT_HOME, n=CFG.home_discrepancy_ns // DT_NS - 1, a1=True, x1_m=0.05)
    assert state.mode is Mode.CLAMPED
    state, out = scan(state, a1=True, x1_m=0.05)
    assert state.mode is Mode.FAULT and state.home_error
    assert state.fault == "home channels disagree: A1 made, transducer 0.050 m, for 0.20 s or longer"
    state, _ = scan(state, command=Command.RESET, a1=True, x1_m=0.05)
    assert state.mode is Mode.HELD and state.home_ack
    state, _ = scan(state, n=50, a1=True, x1_m=0.05)  # acknowledged: no new fault for the same error
    assert state.mode is Mode.HELD
    state, out = scan(state, command=Command.RELEASE, a1=True, x1_m=0.0)  # both home now, but latched
    assert out.refused == ("release refused: lift not at home (home channels disagreed; both must read not-home "
                           "before home counts again)")
    state, _ = scan(state, a1=False, x1_m=0.05)  # both not-home: the error clears
    assert not state.home_error


def test_home_channels_may_disagree_inside_the_transducer_tolerance() -> None:
    state, _ = scan(CLAMPED_AT_HOME, n=100, a1=False, x1_m=P.a1_made_below_m)  # just at A1's switch point
    assert state.mode is Mode.CLAMPED and not state.home_error


def test_a_channel_error_latched_behind_another_fault_trips_after_the_reset() -> None:
    faulted = replace(CLAMPED_AT_HOME, mode=Mode.FAULT, fault="stall", fault_monitor=Monitor.STALL)
    state, _ = scan(faulted, n=30, **up(a1=True))  # A1 sticks made at height while in FAULT
    assert state.home_error and state.mode is Mode.FAULT
    state, _ = scan(state, command=Command.RESET, **up(a1=True))
    state, _ = scan(state, **up(a1=True))
    assert state.mode is Mode.FAULT and state.fault.startswith("home channels disagree")


def test_clamp_discrepancy_latches() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE, **up())
    state, out = scan(state, **up(b2=True, p2_pa=0.5e6))
    assert state.mode is Mode.FAULT and state.fault == "clamp confirmation lost while raising (P2 reads 0.50 MPa)"


def test_clamp_confirmation_lost_at_height_is_a_latched_fault() -> None:
    state, out = scan(CLAMPED_AT_HOME, **up(b2=False))
    assert state.mode is Mode.FAULT and coils(out) == OFF
    assert state.fault == "clamp confirmation lost while holding (B2 open)"
    state, _ = scan(state, n=20, **up(b2=True))  # B2 back: still latched
    assert state.mode is Mode.FAULT


# --- safe stops ---------------------------------------------------------------------------------------------
def test_estop_drops_every_coil_and_the_pump_in_the_same_scan() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE, **up())
    state, out = scan(state, command=Command.RAISE, estop=True, **up())
    assert state.mode is Mode.ESTOP and coils(out) == OFF


def test_reset_refused_in_the_estop_scan_and_while_pressed() -> None:
    state, out = scan(CLAMPED_AT_HOME, command=Command.RESET, estop=True, **up())
    assert out.refused == "reset refused: ESTOP latched in this scan; reset again"
    _, out = scan(state, command=Command.RESET, estop=True, **up())
    assert out.refused == "reset refused: E-stop still pressed"


def test_estop_command_latches_like_the_button() -> None:
    state, out = scan(CLAMPED_AT_HOME, command=Command.ESTOP, **up())
    assert state.mode is Mode.ESTOP and coils(out) == OFF
    _, out = scan(state, command=Command.LOWER, **up())
    assert out.refused == "lower refused: E-stop active; reset required"


def test_reset_leads_to_held_and_nothing_moves_until_a_new_command() -> None:
    state, _ = scan(CLAMPED_AT_HOME, estop=True, **up())
    state, out = scan(state, command=Command.RESET, **up())
    assert state.mode is Mode.HELD and coils(out) == OFF
    state, out = scan(state, n=100, **up())
    assert state.mode is Mode.HELD and coils(out) == OFF
    state, out = scan(state, command=Command.CLAMP, **up())
    assert state.mode is Mode.CLAMPING and out.y2 and out.pump


def test_reset_with_released_clamps_leads_to_unclamped() -> None:
    state, _ = scan(InterlockState(), estop=True, b2=False, p2_pa=0.0)
    state, out = scan(state, command=Command.RESET, b2=False, p2_pa=0.0)
    assert state.mode is Mode.UNCLAMPED and coils(out) == OFF


def test_power_loss_drops_everything_and_power_return_drives_nothing() -> None:
    state, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE, **up())
    state, out = scan(state, command=Command.RAISE, powered=False, **up())
    assert state.mode is Mode.POWER_OFF and coils(out) == OFF and state.clamp_request  # retentive
    state, out = scan(state, command=Command.RAISE, **up())
    assert state.mode is Mode.POWER_RESTORED and coils(out) == OFF
    _, out = scan(state, command=Command.RAISE, **up())
    assert out.refused == "raise refused: power returned; reset required"
    state, out = scan(state, command=Command.RESET, **up())
    assert state.mode is Mode.HELD and coils(out) == OFF


def test_reset_refused_with_nothing_to_reset() -> None:
    _, out = scan(CLAMPED_AT_HOME, command=Command.RESET)
    assert out.refused == "reset refused: nothing to reset"


def test_reset_in_the_scan_a_fault_latches_is_refused() -> None:
    state, out = scan(CLAMPED_AT_HOME, command=Command.RESET, **up(b2=False))
    assert state.mode is Mode.FAULT
    assert out.refused == "reset refused: FAULT latched in this scan; reset again"


def test_check_command_answers_like_step() -> None:
    raised = replace(CLAMPED_AT_HOME, p2_made=True)
    inputs = Inputs(b2=True, p2_pa=FULL, a1=False, x1_m=UP)
    assert interlock.check_command(raised, Command.RELEASE, inputs, CFG) == "release refused: lift not at home (A1 open)"
    assert interlock.check_command(CLAMPED_AT_HOME, Command.RAISE, Inputs(b2=True, p2_pa=FULL), CFG) is None
    raising = replace(CLAMPED_AT_HOME, mode=Mode.RAISING)
    assert interlock.check_command(raising, Command.RAISE, inputs, CFG) is None  # a hold-to-run refresh
    assert interlock.check_command(raising, Command.RELEASE, inputs, CFG) == \
        "release refused: raising in progress; stop first"
    assert interlock.check_command(InterlockState(mode=Mode.POWER_OFF), Command.RESET, inputs, CFG) == \
        "reset refused: no control power"


def test_mode_groups() -> None:
    assert STOPPED == {Mode.ESTOP, Mode.FAULT, Mode.POWER_RESTORED, Mode.POWER_OFF, Mode.FAULT_HOLD,
                       Mode.FAULT_LOWERING}
    # every stop drives nothing but the holding faults, which keep the clamp feed (and YN1 to lower home)
    assert all(COILS[m] == OFF for m in STOPPED - interlock.HOLDING)
    assert COILS[Mode.FAULT_HOLD] == Coils(y2=True, pump=True)
    assert COILS[Mode.FAULT_LOWERING] == Coils(yn1=True, y2=True, pump=True)


# --- the unmeasured raise (motion plausibility across raises) -------------------------------------------------------
def test_an_unmeasured_raise_blocks_the_release_until_a_lowering_undoes_it() -> None:
    """Y1 for 0.21 s with X1 and A1 reading home throughout (both failed, or nothing moved): the release is refused;
    a lowering at home is accepted, and it ends only once its YN1 time past the line lag covers 0.2 s at the speed
    ratio; then the release is accepted."""
    s, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE)
    s, _ = scan(s, 20, command=Command.RAISE)
    s, out = scan(s)  # hold released: Y1 was driven for 21 scans
    assert s.mode is Mode.CLAMPED and s.unmeasured_ns == 21 * DT_NS
    s, out = scan(s, command=Command.RELEASE)
    assert out.refused == "release refused: Y1 ran 0.21 s with no measured motion on X1 since the last lowering; lower first"
    s, out = scan(s, command=Command.LOWER)
    assert s.mode is Mode.LOWERING and out.coils.yn1
    need_ns = CFG.lower_lag_ns + 21 * DT_NS / CFG.lower_raise_ratio
    scans = 0
    while s.mode is Mode.LOWERING:
        s, out = scan(s, command=Command.LOWER)
        scans += 1
    assert s.mode is Mode.CLAMPED and s.unmeasured_ns == 0
    assert scans == math.ceil(need_ns / DT_NS)
    s, out = scan(s, command=Command.RELEASE)
    assert s.mode is Mode.RELEASING


def test_a_lowering_cut_short_undoes_nothing_and_the_count_is_retentive() -> None:
    s, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE)
    s, _ = scan(s, 20, command=Command.RAISE)
    s, _ = scan(s)
    s, _ = scan(s, command=Command.LOWER)
    s, _ = scan(s, 5, command=Command.LOWER)
    s, _ = scan(s)  # released after 60 ms: not enough
    assert s.mode is Mode.CLAMPED and s.unmeasured_ns == 21 * DT_NS
    s, _ = scan(s, powered=False)  # power loss, power return and a reset keep it
    s, _ = scan(s, 2)
    s, _ = scan(s, command=Command.RESET)
    assert s.mode is Mode.HELD and s.unmeasured_ns == 21 * DT_NS


def test_measured_progress_clears_the_count_and_repeated_raises_add_up_to_a_stall() -> None:
    s, _ = scan(CLAMPED_AT_HOME, command=Command.RAISE)
    s, _ = scan(s, 10, command=Command.RAISE)
    s, _ = scan(s, command=Command.RAISE, a1=False, x1_m=P.stall_min_travel_m)  # X1 shows progress
    assert s.unmeasured_ns == DT_NS  # measured so far: only the scan now driven counts, before it runs
    s, _ = scan(s, a1=False, x1_m=P.stall_min_travel_m)
    assert s.unmeasured_ns == DT_NS  # ... and it stays counted: nothing measured it
    # X1 frozen from here: short raises, each under the stall time, add up
    per = CFG.stall_time_ns // (3 * DT_NS)
    for _ in range(3):
        s, _ = scan(s, command=Command.RAISE, a1=False, x1_m=P.stall_min_travel_m)
        s, _ = scan(s, per, command=Command.RAISE, a1=False, x1_m=P.stall_min_travel_m)
        if s.mode is Mode.FAULT:
            break
        s, _ = scan(s, a1=False, x1_m=P.stall_min_travel_m)
    assert s.mode is Mode.FAULT and s.fault_monitor is Monitor.STALL
    s, _ = scan(s, command=Command.RESET, a1=False, x1_m=P.stall_min_travel_m)
    s, _ = scan(s, command=Command.CLAMP, a1=False, x1_m=P.stall_min_travel_m)
    s, _ = scan(s, CFG.feed_time_ns // DT_NS, a1=False, x1_m=P.stall_min_travel_m)  # confirmed, the feed proven
    assert s.mode is Mode.CLAMPED
    s, out = scan(s, command=Command.RAISE, a1=False, x1_m=P.stall_min_travel_m)
    assert out.refused == "raise refused: Y1 ran 0.50 s with no measured motion on X1 (stall); lower first"
