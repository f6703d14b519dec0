"""The cell supervisor's table, each rule on its own, and an exhaustive exploration that can fail.

The exploration runs every sequence of operator inputs (E-stop, reset, a lift motion request), lift
faults and robot and lift choices on an abstract robot (outside or inside the zone) and an
abstract lift (ready, moving, stopped away from working height, faulted), each acting on the
supervisor's outputs ``delay`` ticks late, and checks on that physical truth that the lift never
moves with the robot inside. A supervisor told a shorter delay than the consumers really have must
be caught by the same exploration.
"""

from __future__ import annotations

import itertools
from collections import deque
from dataclasses import replace

import pytest

from youbot_core.errors import InputError
from youbot_cell import supervisor as sv
from youbot_cell.supervisor import CellInputs, CellState, Event, Mode, Outputs, step, validate_table

READY, MOVING, AWAY, FAULT = "ready", "moving", "away", "fault"


def run(inputs: list[CellInputs], delay: int = 1) -> list[tuple[Mode, Outputs]]:
    s, seen = CellState(), []
    for i in inputs:
        s, out = step(s, i, delay)
        seen.append((s.mode, out))
    return seen


OUT, IN = CellInputs(lift_ready=True), CellInputs(lift_ready=True, robot_inside=True)


def permitted() -> CellState:
    s = CellState()
    for i in [OUT] * 4:
        s, _ = step(s, i)
    assert s.mode is Mode.PERMIT
    return s


# --- the table ------------------------------------------------------------------------------------------


def test_the_declared_table_passes_its_safety_rules() -> None:
    assert validate_table() == []


@pytest.mark.parametrize("breakage", ["clear_with_permit", "clear_without_settling", "hold_left_without_reset"])
def test_validate_table_catches_a_broken_rule(monkeypatch, breakage: str) -> None:
    if breakage == "clear_with_permit":
        monkeypatch.setitem(sv.OUTPUTS, Mode.PERMIT, Outputs(permit=True, robot_clear=True))
    elif breakage == "clear_without_settling":
        monkeypatch.setitem(sv.TRANSITIONS, (Mode.PERMIT, Event.MOTION_REQUEST), Mode.LIFT_BUSY)
    else:
        monkeypatch.setitem(sv.TRANSITIONS, (Mode.HOLD, Event.ROBOT_LEFT), Mode.RETREAT)
    assert validate_table() != []


def test_no_mode_gives_permit_and_robot_clear_together() -> None:
    assert not any(o.permit and o.robot_clear for o in sv.OUTPUTS.values())


def test_every_mode_goes_to_estop_and_only_a_reset_leaves_it() -> None:
    for mode in Mode:
        assert sv.TRANSITIONS[(mode, Event.ESTOP)] is Mode.ESTOP
    assert {e for (m, e) in sv.TRANSITIONS if m is Mode.ESTOP} == {Event.ESTOP, Event.RESET}


def test_delay_ticks_below_one_is_refused() -> None:
    with pytest.raises(InputError, match="delay_ticks must be >= 1"):
        step(CellState(), OUT, 0)


# --- each rule ------------------------------------------------------------------------------------------


def test_start_up_waits_for_the_robot_to_be_seen_out_then_locks_the_lift_before_the_permit() -> None:
    modes = [m for m, _ in run([OUT] * 5)]
    assert modes == [Mode.RETREAT, Mode.LIFT_BUSY, Mode.LOCKING, Mode.PERMIT, Mode.PERMIT]


def test_a_robot_inside_at_start_up_may_only_leave() -> None:
    seen = run([IN, IN, OUT, OUT])
    assert [m for m, _ in seen] == [Mode.RETREAT, Mode.RETREAT, Mode.RETREAT, Mode.LIFT_BUSY]
    assert not any(o.permit or o.robot_clear for _, o in seen[:3])


def test_a_motion_request_waits_until_the_robot_has_left() -> None:
    s = permitted()
    s, out = step(s, IN)
    assert s.mode is Mode.ROBOT_IN and out.permit
    for _ in range(3):  # the lift asks; nothing gives while the robot is inside
        s, out = step(s, replace(IN, lift_wants_motion=True))
        assert s.mode is Mode.ROBOT_IN and not out.robot_clear
    s, out = step(s, replace(OUT, lift_wants_motion=True))
    assert s.mode is Mode.PERMIT
    s, out = step(s, replace(OUT, lift_wants_motion=True))
    assert s.mode is Mode.WITHDRAWN and not out.permit and not out.robot_clear
    s, out = step(s, replace(OUT, lift_wants_motion=True))
    assert s.mode is Mode.LIFT_BUSY and out.robot_clear


@pytest.mark.parametrize("delay", [1, 2, 3])
def test_the_withdrawal_lasts_the_consumers_delay(delay: int) -> None:
    s = CellState(Mode.PERMIT)
    s, _ = step(s, replace(OUT, lift_wants_motion=True), delay)
    ticks = 0
    while s.mode is Mode.WITHDRAWN:
        s, out = step(s, replace(OUT, lift_wants_motion=True), delay)
        ticks += 1
    assert s.mode is Mode.LIFT_BUSY and ticks == delay


def test_the_lift_lost_with_the_robot_inside_holds_the_robot_until_a_reset_then_it_may_only_leave() -> None:
    s = permitted()
    s, _ = step(s, IN)
    s, out = step(s, CellInputs(lift_ready=False, robot_inside=True))  # say B2 dropped
    assert s.mode is Mode.HOLD and out.robot_hold and out.fault and not out.robot_clear
    s, out = step(s, CellInputs(lift_ready=True, robot_inside=True))  # the lift recovering is not enough
    assert s.mode is Mode.HOLD and out.robot_hold
    s, out = step(s, CellInputs(lift_ready=False, robot_inside=True, reset=True))
    assert s.mode is Mode.RETREAT and not out.robot_hold and not out.permit and not out.robot_clear


def test_the_cell_estop_latches_until_a_reset_without_it_pressed() -> None:
    s = permitted()
    s, out = step(s, replace(IN, estop=True))
    assert s.mode is Mode.ESTOP and out.robot_hold
    s, out = step(s, replace(IN, estop=True, reset=True))  # reset while still pressed: nothing
    assert s.mode is Mode.ESTOP
    s, out = step(s, IN)
    assert s.mode is Mode.ESTOP
    s, out = step(s, replace(IN, reset=True))
    assert s.mode is Mode.RETREAT and not out.permit


def test_a_robot_entering_without_a_permit_is_held() -> None:
    s = CellState(Mode.LIFT_BUSY)
    s, out = step(s, CellInputs(robot_inside=True))
    assert s.mode is Mode.HOLD and out.robot_hold and not out.robot_clear


# --- the exploration ------------------------------------------------------------------------------------


def explore(delay: int, supervisor_delay: int) -> tuple[set, int, list[str]]:
    """Every reachable state of supervisor + abstract robot + abstract lift; (states, transitions, violations).

    Each tick: measure (robot inside? lift ready?), step the supervisor, then the robot and the lift
    act over the next tick on the outputs of ``delay`` ticks before (the history holds them)."""
    blank = Outputs()
    start = (CellState(), False, READY, (blank,) * delay)
    seen, queue, transitions, violations = {start}, deque([start]), 0, []
    operator = list(itertools.product([False, True], repeat=4))  # estop, reset, motion request, lift fault
    while queue:
        cell, inside, lift, history = queue.popleft()
        for estop, reset, wants, fault in operator:
            lift_now = FAULT if fault else lift
            measured = CellInputs(lift_ready=lift_now == READY, robot_inside=inside, lift_wants_motion=wants,
                                  estop=estop, reset=reset)
            cell2, out = step(cell, measured, supervisor_delay)
            cell2 = replace(cell2, quiet_ticks=min(cell2.quiet_ticks, supervisor_delay))
            acted_on = history[0]  # the outputs of `delay` ticks ago
            history2 = (*history[1:], out)
            # The robot: held, it stays; without a permit it may only leave; with one, anything.
            if acted_on.robot_hold:
                robot_moves = [inside]
            elif acted_on.permit:
                robot_moves = [False, True]
            else:
                robot_moves = [False] if not inside else [False, True]
            # The lift: only with robot clear may Y1/YN1 be on; without it a moving lift stops where it is.
            if lift_now == FAULT:
                lift_moves = [AWAY if reset else FAULT]
            elif acted_on.robot_clear:
                lift_moves = {READY: [READY, MOVING], MOVING: [MOVING, READY, AWAY], AWAY: [AWAY, MOVING]}[lift_now]
            else:
                lift_moves = [AWAY] if lift_now == MOVING else [lift_now]
            for inside2, lift2 in itertools.product(robot_moves, lift_moves):
                transitions += 1
                # The physical truth over this tick: the lift moving (at either end: a valve that closes
                # now still moved it during the tick) while some part of the robot is in the zone.
                if MOVING in (lift_now, lift2) and (inside or inside2):
                    violations.append(f"lift moving with the robot inside: {cell.mode.value} -> {cell2.mode.value}, "
                                      f"acting on {acted_on}")
                nxt = (cell2, inside2, lift2, history2)
                if nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
    return seen, transitions, violations


@pytest.mark.parametrize("delay", [1, 2])
def test_exploration_the_lift_never_moves_with_the_robot_inside(delay: int) -> None:
    states, transitions, violations = explore(delay, delay)
    print(f"\ncell supervisor, consumers {delay} tick(s) late: {len(states)} states, {transitions} transitions explored")
    assert violations == []
    # It went everywhere: every mode, the robot inside, the lift moving and faulted.
    assert {cell.mode for cell, *_ in states} == set(Mode)
    assert any(inside for _, inside, _, _ in states)
    assert {lift for *_, lift, _ in states} == {READY, MOVING, AWAY, FAULT}


def test_exploration_catches_a_supervisor_that_underestimates_the_delay() -> None:
    _, _, violations = explore(delay=2, supervisor_delay=1)
    assert violations


@pytest.mark.parametrize("mutation", [
    ((Mode.LIFT_BUSY, Event.LIFT_READY), Mode.PERMIT),  # permit without locking the lift first
    ((Mode.PERMIT, Event.MOTION_REQUEST), Mode.LIFT_BUSY),  # clear without withdrawing the permit first
    ((Mode.WITHDRAWN, Event.ROBOT_LEFT), Mode.LIFT_BUSY),  # clear as soon as the robot is seen out
    ((Mode.ROBOT_IN, Event.MOTION_REQUEST), Mode.LIFT_BUSY),  # clear with the robot inside
], ids=["no_lock", "no_withdrawal", "no_settling", "clear_inside"])
def test_exploration_catches_each_cross_interlock_removed(monkeypatch, mutation) -> None:
    key, target = mutation
    monkeypatch.setitem(sv.TRANSITIONS, key, target)
    _, _, violations = explore(delay=2, supervisor_delay=2)
    assert violations


def test_a_cleared_lift_that_asks_to_move_is_not_locked_again_before_its_motion_shows() -> None:
    """The lift is still ready (X1 still at working height) the tick after it was cleared to lower:
    locking it then would withdraw the clearance as its valve opens, tick after tick."""
    s = CellState(Mode.LIFT_BUSY)
    for _ in range(5):
        s, out = step(s, CellInputs(lift_ready=True, lift_wants_motion=True))
        assert s.mode is Mode.LIFT_BUSY and out.robot_clear
    s, out = step(s, CellInputs(lift_ready=True))  # at rest and no longer asking: lock it
    assert s.mode is Mode.LOCKING and not out.robot_clear
