"""Exhaustive verification of the interlock together with a discrete plant abstraction.

Abstraction (one scan = one time unit, dt = 1):

* main cylinder position ``pos`` in {0 .. N} levels, N = 3; Y1 with supply and no overload
  moves one level up per scan, YN1 with supply one level down; otherwise it stays (the pilot
  check valve: drift is below one level, so the drift spec is "never descends");
* clamps in {0 open, 1 travelling, 2 holding below the B2 set point, 3 holding with B2 pressure};
  Y2 with supply advances one stage per scan (a leak caps it at 2), Y2 off with supply releases
  in one scan (pilot checks opened by the release line), no supply locks it;
* B2 = (clamps == 3), A1 = (pos == 0), unless a sensor fault overrides them; ``b2_chatter``
  makes B2 a free input (both values explored every scan).

The interlock runs unchanged, with timings in scans: B2 on-delay 2, raise watchdog 2, full
stroke N, lower watchdog 1.5 N, raise/lower time ratio 1, home tolerance 0.

Every scan explores every operator command (8), both E-stop button values and, for the fault
kind under test, both "fault active" values: faults may appear and disappear at any scan
(intermittent). One fault kind per exploration (the single-fault hypothesis); the fault-free
system is explored too.

Depth: breadth-first search to the fixpoint. All interlock timers saturate (B2 on-delay,
watchdog, height estimate are capped) and the plant is finite, so the reachable product is
finite, and when a BFS layer adds no new state every reachable state has been expanded with
every input. The invariants are then proven for sequences of any length, not just up to the
depth; the depth printed (the longest shortest path) exceeds the longest timer chain
(raise N + lower watchdog 1.5 N + on-delay), which shows the timers were exercised to expiry.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import pytest

from lift_hydraulics import interlock
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.interlock import LATCHED, Command, Inputs, InterlockConfig, InterlockState, Mode

N = 3
CONFIG = InterlockConfig(b2_on_delay_s=2.0, raise_a1_timeout_s=2.0, lower_timeout_s=1.5 * N, full_lower_s=float(N),
                         raise_to_lower_ratio=1.0, home_tolerance_s=0.0)
KINDS: list[Fault | None] = [None, *Fault]


@dataclass(frozen=True)
class Node:
    logic: InterlockState
    pos: int
    clamps: int
    needs_reset: bool  # verification monitor: an E-stop, fault or power loss seen and not reset since


def _sensors(pos: int, clamps: int, fault: Fault | None, chatter_b2: bool) -> tuple[bool, bool]:
    b2, a1 = clamps == 3, pos == 0
    if fault is Fault.B2_CHATTER:
        b2 = chatter_b2
    elif fault is Fault.B2_STUCK_OPEN:
        b2 = False
    elif fault is Fault.B2_STUCK_CLOSED:
        b2 = True
    elif fault is Fault.A1_STUCK_OPEN:
        a1 = False
    elif fault is Fault.A1_STUCK_CLOSED:
        a1 = True
    return b2, a1


def _plant(pos: int, clamps: int, out: interlock.Outputs, fault: Fault | None) -> tuple[int, int]:
    powered = fault is not Fault.POWER_LOSS
    supply = powered and fault is not Fault.SUPPLY_PRESSURE_LOSS
    y1, yn1, y2 = (out.y1, out.yn1, out.y2) if powered else (False, False, False)
    if y1 and not yn1 and supply and fault is not Fault.OVERLOAD:
        pos = min(N, pos + 1)
    elif yn1 and not y1 and supply:
        pos = max(0, pos - 1)
    if y2 and supply:
        cap = 2 if fault is Fault.CLAMP_LEAK else 3
        clamps = cap if clamps >= cap else clamps + 1
    elif supply:
        clamps = 0
    return pos, clamps


def _successors(node: Node, kind: Fault | None):
    for active in ((False, True) if kind is not None else (False,)):
        fault = kind if active else None
        for chatter_b2 in ((False, True) if fault is Fault.B2_CHATTER else (False,)):
            b2, a1 = _sensors(node.pos, node.clamps, fault, chatter_b2)
            for estop in (False, True):
                for command in Command:
                    inputs = Inputs(command=command, estop=estop, b2=b2, a1=a1, powered=fault is not Fault.POWER_LOSS)
                    logic, out = interlock.step(node.logic, inputs, 1.0, CONFIG)
                    pos, clamps = _plant(node.pos, node.clamps, out, fault)
                    yield inputs, out, Node(logic, pos, clamps, _monitor(node, inputs, out, logic))


def _monitor(node: Node, inputs: Inputs, out: interlock.Outputs, logic: InterlockState) -> bool:
    latched_now = (inputs.estop or inputs.command is Command.ESTOP or logic.mode is Mode.FAULT
                   or not inputs.powered)
    reset_accepted = inputs.command is Command.RESET and out.refused is None and inputs.powered
    return (node.needs_reset or latched_now) and not (reset_accepted and not latched_now)


def _check(node: Node, inputs: Inputs, out: interlock.Outputs, nxt: Node) -> str | None:
    """The six invariants on one transition; the name of the first one broken, or None."""
    motion = out.y1 or out.yn1
    estop = inputs.estop or inputs.command is Command.ESTOP
    if out.y1 and out.yn1:
        return "1: Y1 and YN1 together"
    if motion and not (out.b2_debounced and nxt.logic.mode is not Mode.FAULT and nxt.logic.fault is None and not estop):
        return "2: motion without debounced B2, or with a fault or E-stop"
    if node.clamps >= 2 and nxt.clamps < 2 and node.pos != 0:
        return "3: clamps released away from home"
    if inputs.powered and node.logic.mode is not Mode.POWER_OFF and node.logic.clamp_request and not out.y2 \
            and not out.home:
        return "3: Y2 dropped by the logic while not at home"
    if estop and motion:
        return "4: motion output with E-stop"
    if motion and (node.needs_reset or nxt.logic.mode in LATCHED):
        return "5: motion after a fault or E-stop before reset"
    if nxt.pos < node.pos and not out.yn1:
        return "6: load descended without YN1"
    return None


def explore(kind: Fault | None) -> tuple[set[Node], int, int]:
    """BFS to the fixpoint; returns (states, transitions, depth). Fails on the first broken invariant."""
    start = Node(InterlockState(), 0, 0, False)
    seen = {start}
    layer = [start]
    transitions = depth = 0
    while layer:
        nxt_layer = []
        for node in layer:
            for inputs, out, nxt in _successors(node, kind):
                transitions += 1
                broken = _check(node, inputs, out, nxt)
                if broken:
                    pytest.fail(f"invariant {broken} [fault kind {kind}]: {node} --{inputs}--> {out}, {nxt}")
                if nxt not in seen:
                    seen.add(nxt)
                    nxt_layer.append(nxt)
        if nxt_layer:
            depth += 1
        layer = nxt_layer
    return seen, transitions, depth


def test_exhaustive_interlock_with_plant_abstraction() -> None:
    t0 = time.perf_counter()
    total_states = total_transitions = 0
    modes_seen: set[Mode] = set()
    for kind in KINDS:
        seen, transitions, depth = explore(kind)
        states = len(seen)
        modes_seen |= {n.logic.mode for n in seen}
        total_states += states
        total_transitions += transitions
        print(f"fault kind {kind.value if kind else 'none':22s}: {states:6d} states, {transitions:8d} transitions,"
              f" BFS depth to fixpoint {depth}")
        assert depth > N + 1.5 * N + CONFIG.b2_on_delay_s  # the timer chains were run to expiry
        assert {n.pos for n in seen} == set(range(N + 1))  # not vacuous: the lift really travels
    print(f"total: {total_states} states, {total_transitions} transitions checked in {time.perf_counter() - t0:.1f} s")
    assert modes_seen == set(Mode)  # ... and every mode, fault and E-stop included, is reached
    assert total_states > 1000


@pytest.mark.parametrize("mutation", ["release_anywhere", "home_from_a1_only"])
def test_the_enumeration_catches_a_broken_interlock(monkeypatch: pytest.MonkeyPatch, mutation: str) -> None:
    """Not vacuous: weakening one rule makes the exhaustive check fail on invariant 3."""
    if mutation == "release_anywhere":
        original = interlock.refusal
        monkeypatch.setattr(interlock, "refusal", lambda mode, c, s, i, sig: None if c is Command.RELEASE
                            else original(mode, c, s, i, sig))
        monkeypatch.setattr(interlock, "_safety_overrides", lambda out, mode, state, sig: out)
    else:
        original_signals = interlock._signals
        monkeypatch.setattr(interlock, "_signals", lambda s, i, c: interlock._Signals(
            **{**original_signals(s, i, c).__dict__, "home": i.a1}))
    with pytest.raises(pytest.fail.Exception, match="invariant 3"):
        for kind in KINDS:
            explore(kind)
