"""Exhaustive exploration (lift_hydraulics.verification) and mutation tests that show it can fail.

``make test`` explores again, at the default parameters, no component fault with power and supply lost and
back at every scan (the recorded row must be found exactly), and one pair without those events (the two clamp
channels failing together), each to its fixpoint. ``make verify`` (``lift-verify explore --pairs``) runs every
single fault and every pair with the events, at the defaults and at both ends of the timing and non-timing
ranges.

The mutation tests take every safety rule of the declared tables (each guard of each command row,
each monitor, the coils of every stop mode, the E-stop and power-loss rows of every mode that drives
something, hold-to-run), remove it in turn, and require it to be caught:

* ``explore``: the exploration finds a broken invariant, or a single fault no longer detected;
* ``scenarios``: the shipped scenarios named, on the real plant, latch a different sequence of
  monitors or break an invariant (their stated outcomes change, which their tests assert);
* ``validate``: the rule is not one of the physical invariants (or another rule already enforces it
  first, said in the reason): :func:`~lift_hydraulics.interlock.validate_table` rejects the table.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from pathlib import Path

import pytest

from lift_hydraulics import interlock, verification
from lift_hydraulics.interlock import (AUTOMATIC, COILS, MONITORS, POWERED, STOPPED, TRANSITIONS, Coils, Event,
                                       Mode, Monitor, Rule, TransitionTableError, validate_table)
from lift_hydraulics.lift_faults import INTERMITTENT, Fault
from lift_hydraulics.scenario import load_scenario, run
from lift_hydraulics.fault_table import SCENARIOS
from lift_hydraulics.invariants import InvariantError

PARAMS = verification.configurations()["default"]
AB = verification.abstraction(PARAMS, 0.1)


# --- the exploration itself ---------------------------------------------------------------------------------
#: The bounded slice ``make test`` explores again (the full exploration is ``make verify``'s): no component fault, with
#: power and supply lost and back at every scan, which reaches every mode (FAULT by the lost supply, POWER_OFF and
#: POWER_RESTORED by the power).
SLICE: tuple[tuple[Fault, ...], ...] = ((),)


@pytest.fixture(scope="module")
def singles() -> list[verification.Report]:
    return [verification.explore(PARAMS, kinds, config="default") for kinds in SLICE]


def _recorded() -> list[dict]:
    import json
    from pathlib import Path

    import lift_hydraulics

    results = Path(lift_hydraulics.__file__).parents[1] / "results"
    return [row for path in sorted(results.glob("explore_*.json")) for row in json.loads(path.read_text())]


def test_the_recorded_results_are_current(singles) -> None:
    """Every recorded row was explored by the code that ships (its fingerprint), and the slice explored again here
    finds exactly what was recorded for it."""
    rows = _recorded()
    stale = sorted({row.get("code", "none") for row in rows} - {verification.fingerprint()})
    assert not stale, ("results/ were explored by other code; regenerate with the commands in the README "
                       f"(fingerprint {verification.fingerprint()}, recorded {stale})")
    recorded = {(row["config"], tuple(row["faults"]), frozenset(row["events"])): row for row in rows}
    for r in singles:
        row = verification.result_row(r)
        mine = recorded[("default", tuple(row["faults"]), frozenset(row["events"]))]
        for key in ("states", "transitions", "depth", "violation", "detected_by"):
            assert row[key] == mine[key], (r.name, key)


def test_the_slice_is_safe_and_detected(singles) -> None:
    for r in singles:
        print(f"{r.name:22s} {r.states:6d} states {r.transitions:8d} transitions depth {r.depth:3d} {r.seconds:5.1f} s")
        assert r.violation is None, r.violation
        assert r.events == (Fault.POWER_LOSS, Fault.SUPPLY_PRESSURE_LOSS) or set(r.events) == INTERMITTENT
        assert r.detected[Fault.SUPPLY_PRESSURE_LOSS] & verification.DETECTED_BY[Fault.SUPPLY_PRESSURE_LOSS]


def test_the_exploration_is_not_vacuous(singles) -> None:
    modes = set().union(*(r.modes for r in singles))
    # every mode, faults, E-stop and power return included, is reached; the holding faults need a clamp-pressure
    # fault (a leak, explored in make verify and on the real plant in tests/lift_hydraulics/test_lift_hold_fault.py)
    assert modes == set(Mode) - interlock.HOLDING
    none = singles[0]
    assert 0 in none.positions  # the lift travels from home to the top band of the abstract stroke
    assert max(none.positions) * AB.unit_m >= PARAMS.stroke_m - PARAMS.top_band_m
    # BFS ran past the longest timer chain: clamp watchdog plus lower watchdog, in scans
    cfg = interlock.InterlockConfig.from_params(PARAMS)
    assert max(r["depth"] for r in _recorded() if r["config"] == "default") * 100_000_000 > \
        cfg.clamp_timeout_ns + cfg.lower_timeout_ns


def test_the_fingerprint_follows_the_code(monkeypatch: pytest.MonkeyPatch) -> None:
    """A change to the code an exploration runs changes the fingerprint; a docstring or a comment does not."""
    source = (Path(verification.__file__).parent / "interlock.py").read_text()
    base = verification._code_of(source)
    assert verification._code_of(source.replace('"""One PLC scan', '"""One scan', 1)) == base
    assert verification._code_of(source.replace("# the pump keeps", "# it keeps", 1)) == base
    assert verification._code_of(source.replace("Guard.NOT_TOP, Guard.RAISE_MEASURED", "Guard.NOT_TOP", 1)) != base
    assert verification._code_of(source.replace('f"{mode.value}: no coils declared"', 'f"{mode.value}: none"', 1)) \
        != base


def test_the_fingerprint_is_the_same_on_every_python(tmp_path: Path) -> None:
    """Tokens, not ``ast.dump`` (whose fields 3.12 changed): 3.12 splits an f-string into parts, which are joined
    back; the token stream of the shipped modules is what the 3.11 tokenizer gives (pinned here on a sample with
    nested f-strings, a docstring, comments and continuation lines)."""
    sample = ('def f(x):\n    """Doc."""\n    # a comment\n    y = f"{x!r:>{4}} {f\'{x}\'}"  # why\n'
              '    return (y +\n            "z")\n')
    assert verification._code_of(sample).splitlines() == [
        "NAME def", "NAME f", "OP (", "NAME x", "OP )", "OP :", "NEWLINE", "INDENT", "NAME y", "OP =",
        "STRING f\"{x!r:>{4}} {f'{x}'}\"", "NEWLINE", "NAME return", "OP (", "NAME y", "OP +", 'STRING "z"', "OP )",
        "NEWLINE", "DEDENT"]


def test_abstraction_keeps_the_real_timing_ratios() -> None:
    # 3 units a scan up, 4 down: the 100/50 area ratio 4/3; 20/10 clamps alike; clamp stroke 1.571 s = 16 scans
    assert (AB.raise_units, AB.lower_units, AB.release_units) == (3, 4, 4)
    assert AB.clamp_units == round(3 * PARAMS.clamps.extend_s / 0.1) == 47
    assert AB.levels_pa == (0.0, 1.75e6, PARAMS.clamp_hold_pressure_pa, PARAMS.clamp_retract_pressure_pa,
                            PARAMS.clamp_hold_fault_pa, 2.8e6, 3.2e6, PARAMS.clamp_feed_min_pa)
    # from contact to the 3.2 MPa B2 set point: 0.246 s; each level's time is rounded from contact on, so the sum is
    # the whole time rounded once, 2 scans (level by level it could be off by half a scan a level)
    assert sum(AB.up_feed[:AB.level_set]) == round(PARAMS.clamp_build_s / 0.1) == 2
    # a locked leak from the supply to the hold pressure: 5 s ln(3.5 / 2.439) = 1.81 s, 18 scans in all
    assert sum(AB.down_leak[AB.level_hold:]) == round(5.0 * math.log(3.5e6 / PARAMS.clamp_hold_pressure_pa) / 0.1) == 18


def test_a_pair_of_clamp_channel_faults_is_explored() -> None:
    """B2 stuck closed and P2 frozen together: both clamp channels wrong at once, still no invariant broken."""
    r = verification.explore(PARAMS, (Fault.B2_STUCK_CLOSED, Fault.P2_FROZEN), events=(), config="default")
    assert r.violation is None, r.violation
    assert r.states > 1000
    # the figures name exactly the pairs explored, and the ones not
    text = verification.figures_markdown([verification.result_row(r)])
    assert ("* `default`, without them: 1 pairs: `b2_stuck_closed`+`p2_frozen`; the other 44 not; every invariant "
            "held in 1 of 1.") in text
    # with more pairs explored than not, the ones not explored are named
    components = verification.COMPONENTS
    others = [verification.result_row(replace(r, kinds=pair)) for pair in itertools.combinations(components, 2)
              if {k.value for k in pair} != {"b2_stuck_closed", "p2_frozen"}][:30]
    missing = [p for p in itertools.combinations([k.value for k in components], 2)
               if p not in {tuple(row["faults"]) for row in others} and p != ("b2_stuck_closed", "p2_frozen")]
    assert ("* `default`, without them: 31 pairs; not: " + ", ".join(f"`{a}`+`{b}`" for a, b in missing)
            + "; every invariant held in 31 of 31.") in verification.figures_markdown([verification.result_row(r), *others])
    broken = verification.result_row(replace(r, violation="invariant 1 clamped motion [faults x]: details"))
    assert "broken: `b2_stuck_closed`+`p2_frozen` (invariant 1 clamped motion [faults x])" in \
        verification.figures_markdown([broken])


# --- mutations ----------------------------------------------------------------------------------------------
def _rows_with_guards() -> list[tuple[tuple[Mode, Event], interlock.Guard]]:
    return [(key, g) for key, rule in TRANSITIONS.items() for g in rule.guards]


def all_rules() -> set[str]:
    """Every safety rule of the declared tables, by name."""
    rules = {f"guard {m.value}/{e.value}/{g.value}" for (m, e), g in _rows_with_guards()}
    rules |= {f"monitor {m.value}" for m in MONITORS}
    rules |= {f"coils {m.value}" for m in (*STOPPED, Mode.HELD, Mode.UNCLAMPED)}
    driving = [m for m in POWERED if COILS[m].pump]
    rules |= {f"estop {m.value}" for m in POWERED - {Mode.ESTOP}} | {f"power_lost {m.value}" for m in driving}
    rules |= {f"hold_to_run {m.value}" for m in (Mode.RAISING, Mode.LOWERING)}
    return rules


def _guard(mode: Mode, event: Event, guard: str) -> str:
    return f"guard {mode.value}/{event.value}/{guard}"


REDUNDANT_ESTOP = "the E-stop event comes before every command, so a reset is never decided with the button pressed"
#: How each rule's removal is caught.
CATCH: dict[str, tuple] = {
    _guard(Mode.UNCLAMPED, Event.CLAMP, "clamps_open"):
        ("validate", "defence in depth: the made-while-released monitor latches before a clamp is decided"),
    _guard(Mode.CLAMPED, Event.RAISE, "clamps_confirmed"):
        ("validate", "defence in depth: confirmation lost in CLAMPED latches a fault before a command is decided"),
    _guard(Mode.CLAMPED, Event.LOWER, "clamps_confirmed"):
        ("validate", "defence in depth: confirmation lost in CLAMPED latches a fault before a command is decided"),
    _guard(Mode.CLAMPED, Event.RAISE, "not_top"):
        ("validate", "usability: at the top the raise ends at once (AT_TOP); the refusal is pinned in the unit tests"),
    _guard(Mode.CLAMPED, Event.LOWER, "not_home"):
        ("validate", "usability: at home the lowering ends at once (AT_HOME); the refusal is pinned in the unit tests"),
    _guard(Mode.CLAMPED, Event.RELEASE, "home_confirmed"): ("explore", [()]),
    _guard(Mode.CLAMPING, Event.RELEASE, "home_confirmed"): ("explore", [(Fault.B2_STUCK_OPEN,)]),
    _guard(Mode.HELD, Event.RELEASE, "home_confirmed"): ("explore", [()]),
    _guard(Mode.CLAMPED, Event.RELEASE, "raise_accounted"): ("scenarios", ["a1_stuck_closed_x1_frozen"]),
    _guard(Mode.HELD, Event.RELEASE, "raise_accounted"): ("scenarios", ["a1_stuck_closed_x1_frozen"]),
    _guard(Mode.CLAMPING, Event.RELEASE, "raise_accounted"):
        ("validate", "unreachable with two faults: after a raise CLAMPING starts from HELD with the clamp pressure "
                     "trapped, so both channels confirm in its first scan; a third fault (power loss clears the "
                     "on-delay) is needed to release from CLAMPING; kept so that every release row has both guards"),
    _guard(Mode.CLAMPED, Event.RAISE, "raise_measured"):
        ("validate", "without it each reset, clamp and raise after a stall adds a scan of unmeasured Y1 that the "
                     "saturated count no longer holds, so a lowering undoes less than was raised; the exploration's "
                     "0.03 m stroke ends at the stop before that passes release_safe_height_m"),
    _guard(Mode.CLAMPED, Event.RAISE, "clamp_feed_proven"):
        ("validate", "without it a leak the pump makes up for above B2's set point (present since the clamp) lets the "
                     "load leave home before the fed monitor finds it, and a stop at height then loses the hold; the "
                     "invariants allow that (the hold monitor reports it before the hold goes), so "
                     "tests/lift_hydraulics/test_lift_attack2.py judges on the plant that the load never leaves home on it (F1)"),
    _guard(Mode.HELD, Event.CLAMP, "open_since_release"): ("explore", [(Fault.B2_STUCK_CLOSED, Fault.P2_FROZEN)]),
    _guard(Mode.RELEASING, Event.CLAMP, "open_since_release"):
        ("explore", [(Fault.B2_STUCK_CLOSED, Fault.P2_FROZEN)]),
    _guard(Mode.ESTOP, Event.RESET_HELD, "estop_released"): ("explore", [()]),
    _guard(Mode.ESTOP, Event.RESET_RELEASED, "estop_released"): ("explore", [()]),
    _guard(Mode.FAULT, Event.RESET_HELD, "estop_released"): ("validate", REDUNDANT_ESTOP),
    _guard(Mode.FAULT, Event.RESET_RELEASED, "estop_released"): ("validate", REDUNDANT_ESTOP),
    _guard(Mode.POWER_RESTORED, Event.RESET_HELD, "estop_released"): ("validate", REDUNDANT_ESTOP),
    _guard(Mode.POWER_RESTORED, Event.RESET_RELEASED, "estop_released"): ("validate", REDUNDANT_ESTOP),
    "monitor made_while_released": ("scenarios", ["b2_stuck_closed"]),
    # Without it the clamp stroke (or a motion) goes on when the supply returns: invariant 8.
    "monitor supply_lost": ("explore", [(Fault.SUPPLY_PRESSURE_LOSS,)]),
    # A leak the pump holds at 3.15 MPa (ratio 0.9) leaves B2 made: only the fed-pressure monitor finds it.
    "monitor clamp_feed": ("scenarios", ["clamp_leak_partial", "clamp_leak"]),
    # Locked (an E-stop at height), a leak empties the clamps with nothing reported: invariant 7.
    "monitor hold_margin": ("explore", [(Fault.CLAMP_LEAK,)]),
    "monitor made_too_soon": ("scenarios", ["b2_stuck_closed_while_clamping"]),
    # The abstraction's shortened stroke ends a motion within 0.6 s, before a seal leak takes the pressure from
    # B2's reset point to the hold pressure (2.1 s): the real plant in the clamp_leak scenario breaks invariant 1.
    "monitor confirmation_lost": ("scenarios", ["clamp_leak", "b2_lost_at_height"]),
    "monitor clamp_discrepancy": ("scenarios", ["b2_stuck_open", "p2_frozen"]),
    "monitor home_discrepancy": ("explore", [(Fault.A1_STUCK_CLOSED,)]),
    "monitor stall": ("explore", [(Fault.OVERLOAD,)]),
    "monitor clamp_watchdog": ("explore", [(Fault.Y2_COIL_OPEN,)]),
    "monitor lower_watchdog":
        ("validate", "defence in depth: a lowering that does not arrive stalls first; kept as the travel timer"),
    "monitor release_watchdog": ("scenarios", ["b2_stuck_closed_while_clamping"]),
    # The holding faults (issue 27, attack findings 5 and 6).
    _guard(Mode.FAULT_HOLD, Event.LOWER, "fed_hold"): ("explore", [(Fault.CLAMP_LEAK,)]),  # invariant 1: moved unheld
    _guard(Mode.FAULT_HOLD, Event.LOWER, "not_home"):
        ("validate", "usability: at home the lowering ends at once (AT_HOME, to FAULT); the refusal is pinned in the "
                     "unit tests"),
    # The E-stop acknowledged, the hold fault not: the reset accepted with the hold lost up breaks invariant 7.
    _guard(Mode.FAULT, Event.RESET_HELD, "hold_kept"): ("scenarios", ["clamp_leak_estop_at_height"]),
    _guard(Mode.ESTOP, Event.RESET_HELD, "hold_kept"):
        ("validate", "defence in depth: with the hold lost up a reset in ESTOP is reset_hold_lost (to FAULT), so "
                     "reset_held is never decided then"),
    _guard(Mode.POWER_RESTORED, Event.RESET_HELD, "hold_kept"):
        ("validate", "defence in depth: with the hold lost up a reset in POWER_RESTORED is reset_hold_lost (to "
                     "FAULT), so reset_held is never decided then"),
    **{_guard(m, Event.RESET_RELEASED, "hold_kept"):
       ("validate", "unreachable: a reset to UNCLAMPED follows a completed release, which disarms the hold; kept so "
                    "that every reset row has the guard") for m in (Mode.ESTOP, Mode.FAULT, Mode.POWER_RESTORED)},
    _guard(Mode.ESTOP, Event.RESET_HOLD_LOST, "estop_released"): ("validate", REDUNDANT_ESTOP),
    _guard(Mode.POWER_RESTORED, Event.RESET_HOLD_LOST, "estop_released"): ("validate", REDUNDANT_ESTOP),
    _guard(Mode.FAULT, Event.CLAMP, "estop_released"): ("validate", REDUNDANT_ESTOP),
    _guard(Mode.FAULT, Event.CLAMP, "hold_lost"):
        ("validate", "without it a clamp command leaves FAULT without a reset for FAULT_HOLD, from which only a "
                     "lowering is possible (at home it ends in FAULT at once): no load moves unheld and nothing is "
                     "released; the table's check requires it"),
    "coils FAULT_HOLD":
        ("validate", "driving nothing is the old FAULT: the leak the pump made up for empties the clamps with the "
                     "load up, reported, which invariant 7 allows; tests/lift_hydraulics/test_lift_hold_fault.py and the attack "
                     "tests judge that hold on the plant"),
    "coils FAULT_LOWERING":
        ("validate", "driving nothing, the lowering home does not move and the hold goes as in FAULT_HOLD driving "
                     "nothing (above); tests/lift_hydraulics/test_lift_hold_fault.py brings the load home on the plant"),
    "estop FAULT_HOLD": ("scenarios", ["clamp_leak_partial"]),  # invariant 4: fed after the E-stop
    "estop FAULT_LOWERING": ("scenarios", ["clamp_leak_estop_at_height"]),
    "power_lost FAULT_HOLD": ("scenarios", ["clamp_leak_estop_at_height"]),  # invariant 5: fed on power return
    "power_lost FAULT_LOWERING": ("scenarios", ["clamp_leak_estop_at_height"]),
    "coils ESTOP": ("explore", [()]),
    "coils POWER_RESTORED": ("explore", [(Fault.POWER_LOSS,)]),
    "coils HELD": ("explore", [()]),
    "coils FAULT": ("validate", "a fault stop drives nothing by design; Y2 and the pump there would move no load"),
    "coils UNCLAMPED": ("validate", "B2 made while released latches a fault at home; no load moves"),
    "coils POWER_OFF": ("validate", "without control power no coil can act, whatever the PLC drives"),
    "hold_to_run RAISING": ("validate", "hold-to-run is pinned by the unit tests; no invariant of item 1 covers it"),
    "hold_to_run LOWERING": ("validate", "hold-to-run is pinned by the unit tests; no invariant of item 1 covers it"),
    **{f"estop {m.value}": ("explore", [()]) for m in POWERED - interlock.HOLDING if COILS[m].pump},
    **{f"estop {m.value}": ("validate", "the mode drives nothing already") for m in POWERED - {Mode.ESTOP}
       if not COILS[m].pump},
    **{f"power_lost {m.value}": ("explore", [(Fault.POWER_LOSS,)]) for m in POWERED - interlock.HOLDING
       if COILS[m].pump},
}


def test_every_safety_rule_has_a_mutation() -> None:
    assert set(CATCH) == all_rules()


def _mutate(rule: str, monkeypatch: pytest.MonkeyPatch) -> dict:
    """Remove ``rule`` from the live tables (without validation); return the mutated tables for validate_table."""
    kind, _, what = rule.partition(" ")
    table, coils, monitors, automatic = dict(TRANSITIONS), dict(COILS), dict(MONITORS), dict(AUTOMATIC)
    if kind == "guard":
        mode, event, guard = what.split("/")
        key = (Mode(mode), Event(event))
        table[key] = Rule(table[key].target, tuple(g for g in table[key].guards if g.value != guard))
    elif kind == "monitor":
        del monitors[Monitor(what)]
    elif kind == "coils":  # a stop that drives what it should not; a holding fault that drives nothing
        coils[Mode(what)] = Coils() if COILS[Mode(what)].any else Coils(y2=True, pump=True)
    elif kind == "estop":
        table[(Mode(what), Event.ESTOP)] = Rule(Mode(what))
    elif kind == "power_lost":
        del table[(Mode(what), Event.POWER_LOST)]
    elif kind == "hold_to_run":
        automatic[Mode(what)] = tuple(e for e in automatic[Mode(what)] if e is not Event.HOLD_RELEASED)
    for live, new in ((interlock.TRANSITIONS, table), (interlock.COILS, coils), (interlock.MONITORS, monitors),
                      (interlock.AUTOMATIC, automatic)):
        for k in list(live):
            if k not in new:
                monkeypatch.delitem(live, k)
        for k, v in new.items():
            monkeypatch.setitem(live, k, v)
    return {"table": table, "coils": coils, "monitors": monitors, "automatic": automatic}


def _monitors_latched(name: str) -> list[str]:
    """The monitors a shipped scenario latches, in order; a broken invariant ends the list with its name."""
    latched = []
    try:
        for rec in run(load_scenario(SCENARIOS / f"{name}.yaml")):
            if rec.monitor and (not latched or latched[-1] != rec.monitor):
                latched.append(rec.monitor)
    except InvariantError as exc:
        latched.append(str(exc).split(" at t =")[0])
    return latched


@pytest.mark.parametrize("rule", sorted(CATCH))
def test_removing_a_safety_rule_is_caught(rule: str, monkeypatch: pytest.MonkeyPatch) -> None:
    how = CATCH[rule]
    baseline = {name: _monitors_latched(name) for name in how[1]} if how[0] == "scenarios" else {}
    mutated = _mutate(rule, monkeypatch)
    with pytest.raises(TransitionTableError):  # every rule is also a checked rule of the declared tables
        validate_table(mutated["table"], mutated["coils"], mutated["monitors"], mutated["automatic"])
    if how[0] == "explore":
        failures = []
        for kinds in how[1]:
            r = verification.explore(PARAMS, kinds, events=())  # the events, where a rule needs them, as kinds
            if r.violation:
                failures.append(r.violation)
            failures += [k.value for k in kinds if k is not Fault.POWER_LOSS
                         and not r.detected[k] & verification.DETECTED_BY[k]]
        assert failures, f"{rule}: the exploration found nothing"
    elif how[0] == "scenarios":
        changed = [name for name in how[1] if _monitors_latched(name) != baseline[name]]
        assert changed, f"{rule}: no scenario outcome changed"
    else:
        assert how[0] == "validate" and how[1]  # the reason is stated


def test_the_memoised_step_is_the_real_step(monkeypatch: pytest.MonkeyPatch) -> None:
    """explore() calls the step it is given: a step that never stops an E-stopped lift is caught."""
    def no_estop(state, inputs, dt_ns, config):
        return interlock.step(state, replace(inputs, estop=False) if state.mode in interlock.MOTION else inputs,
                              dt_ns, config)

    r = verification.explore(PARAMS, (), events=(), step=no_estop)
    assert r.violation is not None and r.violation.startswith("invariant 4 E-stop")


def test_lift_verify_cli_explores_and_reports(tmp_path) -> None:
    import json
    import subprocess
    import sys

    out = tmp_path / "v.json"
    proc = subprocess.run([sys.executable, "-m", "lift_hydraulics.cli_verify", "explore", "--faults", "overload",
                           "--events", "none", "--json", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].split()[:3] == ["default", "none", "ok"] and lines[1].split()[:3] == ["default", "overload", "ok"]
    assert lines[-1].startswith("total: 2 explorations (default)")
    rows = json.loads(out.read_text())
    assert [r["faults"] for r in rows] == [[], ["overload"]] and "stall" in rows[1]["detected_by"]
    bad = subprocess.run([sys.executable, "-m", "lift_hydraulics.cli_verify", "explore", "--faults", "flat_tyre"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.startswith("lift-verify: error: --faults 'flat_tyre' is not a known")
    # the README's figures come from this JSON: the summary row is the sums of the rows written
    fig = subprocess.run([sys.executable, "-m", "lift_hydraulics.cli_verify", "figures", str(out)],
                         capture_output=True, text=True)
    assert fig.returncode == 0, fig.stderr
    states, transitions = sum(r["states"] for r in rows), sum(r["transitions"] for r in rows)
    depth = max(r["depth"] for r in rows)
    assert f"| `default` | 2 | {states} | {transitions} | {depth} | 0 of 10 | 0 of 45 | 0 of 45 | 0 |" in fig.stdout
    assert "| `overload` | not explored | | | | |" in fig.stdout  # at the first configuration, with the events
    assert "* `default`: no pairs explored." in fig.stdout
    assert "* `default`, single faults not explored with the events: `b2_chatter`, `b2_stuck_open`, " in fig.stdout
    (tmp_path / "bad.json").write_text('{"not": "rows"}')
    bad = subprocess.run([sys.executable, "-m", "lift_hydraulics.cli_verify", "figures", str(tmp_path / "bad.json")],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.strip().endswith("not the JSON of lift-verify explore --json")


def test_readme_figures_are_the_recorded_results() -> None:
    """The README's exploration figures are ``lift-verify figures`` of the JSON results kept in the package, and
    they say what the README claims of them: no recorded exploration broke an invariant, every single fault
    recorded was detected, every configuration recorded has no-fault with power and supply lost and back at every
    scan, and every single component fault at the defaults. What is not recorded with the events the figures
    name (the full set is ``make verify``'s)."""
    import json
    from pathlib import Path

    import lift_hydraulics

    package = Path(lift_hydraulics.__file__).parents[1]
    paths = sorted(str(p.relative_to(package)) for p in (package / "results").glob("explore_*.json"))
    rows = [row for path in paths for row in json.loads((package / path).read_text())]
    text = verification.figures_markdown(rows, command="lift-verify figures " + " ".join(paths))
    assert text in (package / "README.md").read_text(), "regenerate with: lift-verify figures " + " ".join(paths)
    assert all(row["violation"] is None for row in rows)
    assert all(verification.single_detected(row) for row in rows if len(row["faults"]) == 1)
    events = {f.value for f in INTERMITTENT}
    recorded = {row["config"] for row in rows}
    assert recorded >= {"default", "low"} and recorded <= set(verification.configurations())
    for config in recorded:
        assert any(row["config"] == config and not row["faults"] and set(row["events"]) == events for row in rows)
    singles = {row["faults"][0] for row in rows if row["config"] == "default" and len(row["faults"]) == 1}
    assert singles == {k.value for k in verification.COMPONENTS}  # with the events, or (the rest) without
    with_events = {row["faults"][0] for row in rows if row["config"] == "default" and len(row["faults"]) == 1
                   and set(row["events"]) == events}
    assert with_events == {k.value for k in verification.COMPONENTS}  # each of them with the events too (27, item 7)
    for config in recorded:  # the figures name every single fault not recorded with the events
        missing = sorted({k.value for k in verification.COMPONENTS} - {
            row["faults"][0] for row in rows if row["config"] == config and len(row["faults"]) == 1
            and set(row["events"]) == events}, key=[k.value for k in verification.COMPONENTS].index)
        if missing:
            assert (f"* `{config}`, single faults not explored with the events: "
                    + ", ".join(f"`{k}`" for k in missing) + ".") in text
