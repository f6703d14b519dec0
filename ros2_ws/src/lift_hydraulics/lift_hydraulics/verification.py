"""Exhaustive verification: every sequence of operator commands, E-stop, power and supply loss and return, and up
to two component faults, on an abstract plant.

The interlock under test is :func:`lift_hydraulics.interlock.step`, unchanged. The plant is a
finite abstraction of :mod:`lift_hydraulics.hydraulics` in integers, with the real timing relations:

* one scan is the configuration's ``scan_dt_s`` (the interlock runs with that scan time; every interlock
  time is its real value in ns, from the same :class:`~lift_hydraulics.lift_params.LiftParams`);
* the main cylinder position is an integer on a lattice of one third of a raise step, so
  raising moves 3 units a scan and lowering round(3 v_lower / v_raise) = 4 (the 100/50 area
  ratio is exactly 4/3); A1 and the stroke transducer X1 read that position with their real
  switch point and band. The only thing scaled down is the main stroke (``stroke_m`` of the
  exploration, default 0.03 m): nothing safety-relevant happens in the middle of the stroke,
  and the lower watchdog scales with it, so its ratio to the stroke time stays true; the main line
  reaches the load's raise or lowering pressure after the scans its lag needs (one, except near the
  stall load), and starts again after a pause of the flow;
* the clamps travel on the same kind of lattice (3 units a scan clamping, 4 releasing: the 20/10
  clamp area ratio is 4/3 too) over the real clamp stroke time, with no pressure while they
  stroke freely; a release vents the chamber down to the retract point before they move;
* the clamp pressure is one of the levels between the thresholds that matter (the leak's steady
  pressure, the hold pressure of the load, the hold monitor's point, the retract point, the B2 reset
  and set points, the fed monitor's point, the supply), and it moves between levels after the number
  of scans the first-order lag needs, each level's time rounded from where the lag starts (so that a
  fall through narrow levels keeps its true total); B2 has its real hysteresis, P2 reads the level, B1
  the last scan's flow;
* with no flow (pump off, no power, supply lost) nothing moves: the counterbalance valve holds the
  load (the drift is below one unit) and the pilot checks the clamps, a leak aside.

Faults: up to two component kinds per exploration, each beginning at any scan and then staying; and,
as events at every scan beside them, ``power_loss`` and ``supply_pressure_loss``, beginning and ending
any number of times (power returns, supply returns). ``b2_chatter`` makes B2 a free input. Every scan
explores every command (none, clamp, release, raise, lower, stop, reset), the E-stop button pressed
and released, and every fault onset and event.

Breadth-first search runs to the fixpoint: every timer of the interlock saturates and the plant
is finite, so the reachable set is finite; once a layer adds no new state, every reachable state
has been expanded with every input, and the invariants (:mod:`lift_hydraulics.invariants`) hold
for sequences of any length. The search reports states, transitions, depth, and which fault
monitors latched while each fault was active (detection).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import io
import itertools
import math
import time
import tokenize
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from enum import IntEnum

from lift_hydraulics import design, interlock
from lift_hydraulics.coils import Coils
from lift_hydraulics.interlock import Command, InterlockConfig, InterlockState, Mode, Monitor, seconds_to_ns
from lift_hydraulics.invariants import NEW_COMMANDS, Limits, Operator, Physics, Watch, check
from lift_hydraulics.lift_faults import INTERMITTENT, Fault
from lift_hydraulics.lift_params import LiftParams
from youbot_core.declared_params import from_mapping, to_mapping

#: The operator's commands explored every scan (the ESTOP command is the E-stop button pressed for one scan).
COMMANDS: tuple[Command, ...] = (
    Command.NONE,
    Command.CLAMP,
    Command.RELEASE,
    Command.RAISE,
    Command.LOWER,
    Command.STOP,
    Command.RESET,
)

#: Which monitors count as detecting each fault kind (the README's fault table lists the same).
DETECTED_BY: dict[Fault, frozenset[Monitor]] = {
    Fault.SUPPLY_PRESSURE_LOSS: frozenset({Monitor.SUPPLY_LOST}),
    Fault.POWER_LOSS: frozenset(),  # the PLC itself stops: POWER_OFF, then POWER_RESTORED
    Fault.B2_CHATTER: frozenset(
        {Monitor.CONFIRMATION_LOST, Monitor.MADE_WHILE_RELEASED, Monitor.MADE_TOO_SOON, Monitor.CLAMP_WATCHDOG}
    ),
    Fault.B2_STUCK_OPEN: frozenset({Monitor.CONFIRMATION_LOST, Monitor.CLAMP_DISCREPANCY}),
    Fault.B2_STUCK_CLOSED: frozenset(
        {Monitor.MADE_WHILE_RELEASED, Monitor.MADE_TOO_SOON, Monitor.CLAMP_DISCREPANCY, Monitor.RELEASE_WATCHDOG}
    ),
    Fault.A1_STUCK_CLOSED: frozenset({Monitor.HOME_DISCREPANCY}),
    Fault.A1_STUCK_OPEN: frozenset({Monitor.HOME_DISCREPANCY}),
    Fault.X1_FROZEN: frozenset({Monitor.STALL, Monitor.HOME_DISCREPANCY}),
    Fault.P2_FROZEN: frozenset(
        {
            Monitor.CLAMP_DISCREPANCY,
            Monitor.CONFIRMATION_LOST,
            Monitor.MADE_WHILE_RELEASED,
            Monitor.MADE_TOO_SOON,
            Monitor.CLAMP_FEED,
        }
    ),
    Fault.OVERLOAD: frozenset({Monitor.STALL}),
    Fault.CLAMP_LEAK: frozenset(
        {
            Monitor.CONFIRMATION_LOST,
            Monitor.CLAMP_WATCHDOG,
            Monitor.CLAMP_DISCREPANCY,
            Monitor.CLAMP_FEED,
            Monitor.HOLD_MARGIN,
        }
    ),
    Fault.Y2_COIL_OPEN: frozenset({Monitor.CLAMP_WATCHDOG, Monitor.CLAMP_FEED}),
}
#: The component faults (the others, power and supply loss, are events of the surroundings explored at every scan).
COMPONENTS: tuple[Fault, ...] = tuple(f for f in Fault if f not in INTERMITTENT)


class AbstractionError(ValueError):
    """The parameters do not fit the abstraction (for example an area ratio that is not 4/3)."""


@dataclass(frozen=True)
class Abstraction:
    """The integer plant's constants, derived from the parameters and the scan quantum."""

    params: LiftParams
    unit_m: float  # position lattice: a third of a raise step
    raise_units: int
    lower_units: int
    top_units: int
    clamp_units: int  # clamp travel lattice length (3 a scan clamping)
    release_units: int  # per scan releasing
    levels_pa: tuple[float, ...]  # lower bounds of the pressure levels
    level_hold: int  # first level at which the clamps hold the load
    level_set: int  # first level at or above the B2 set point
    level_reset: int  # levels below this one are at or below the B2 reset point
    level_leak: int  # the level the leak-fed pressure settles in
    level_retract: int  # levels below this one let the release side retract the clamps
    up_feed: tuple[int, ...]  # scans to rise through level i, fed from the supply
    down_vent: tuple[int, ...]  # scans to fall through level i, venting
    down_leak: tuple[int, ...]  # ... locked with a leaking seal
    down_feed_leak: tuple[int, ...]  # ... fed through a leaking seal (towards the leak's steady pressure)
    quantum_s: float = 0.1
    decays: tuple[tuple[float, float], ...] = ()  # (target Pa, time constant s) of each Decay, by its value
    raise_lag: int = 1  # scans of Y1 with flow until the line reaches the load's raise pressure (moving in the last)
    lower_lag: int = 1  # ... of YN1 until it reaches the counterbalance valve's pilot pressure for the load

    @property
    def top_level(self) -> int:
        return len(self.levels_pa) - 1


def _lattice(ratio: float, what: str) -> int:
    steps = round(3.0 * ratio)
    if abs(3.0 * ratio - steps) > 0.05:
        raise AbstractionError(f"{what}: speed ratio {ratio:.4f} does not fit a lattice of thirds")
    return steps


def abstraction(params: LiftParams, quantum_s: float) -> Abstraction:
    """The integer plant for ``params`` scanned every ``quantum_s``."""
    p = params
    unit = p.main.extend_speed_m_s * quantum_s / 3.0
    lower_units = _lattice(p.main.speed_ratio, "main cylinder lower/raise")
    release_units = _lattice(p.clamps.speed_ratio, "clamp release/clamp")
    clamp_scans = p.clamps.extend_s / quantum_s
    leak_pa = p.clamp_leak_pressure_ratio * p.clamp_supply_pressure_pa
    hold = p.clamp_hold_pressure_pa
    retract = p.clamp_retract_pressure_pa
    bounds = sorted(
        {0.0, leak_pa, hold, p.clamp_hold_fault_pa, retract, p.b2_reset_pa, p.b2_set_pa, p.clamp_feed_min_pa}
    )
    supply = p.clamp_supply_pressure_pa
    levels = tuple(b for b in bounds if b < supply)

    def scans(seconds: float) -> int:
        return round(seconds / quantum_s)

    tau, tau_leak = p.clamp_tau_s, p.clamp_leak_tau_s
    # up[i]: scans to rise through level i (from its floor to the next); the falls: scans to fall through level i
    # (from the next floor down to its own). A level a lag never leaves is a floor: _climb/_fall stop there. Each
    # lag's time is rounded from where it starts (0 for the build-up from contact, the supply for the falls) and a
    # level's scans are the differences, so a fall through several narrow levels keeps its true time to half a
    # scan (rounding each level alone, a level crossed in less than half a scan would cost nothing).
    never = 0
    tops = (*levels[1:], supply)

    def through(start: float, target: float, tau_s: float, lo: float, hi: float) -> int:
        ends = sorted(
            (scans(design.lag_time(start, target, lo, tau_s)), scans(design.lag_time(start, target, hi, tau_s)))
        )
        return ends[1] - ends[0]

    up = tuple(through(0.0, supply, tau, lo, hi) if hi < supply else never for lo, hi in zip(levels, tops, strict=True))
    vent = tuple(through(supply, 0.0, tau, lo, hi) if lo > 0 else never for lo, hi in zip(levels, tops, strict=True))
    locked = tuple(
        through(supply, 0.0, tau_leak, lo, hi) if lo > 0 else never for lo, hi in zip(levels, tops, strict=True)
    )
    fed_leak = tuple(
        through(supply, leak_pa, tau_leak, lo, hi) if lo > leak_pa else never
        for lo, hi in zip(levels, tops, strict=True)
    )

    def lag_scans(needed_pa: float) -> int:  # the scan in whose end the rising line has reached needed_pa
        if needed_pa >= p.relief_pressure_pa:
            return 1  # never reached: the cylinder stalls (overload), whatever the count
        return max(1, math.ceil(design.lag_time(0.0, p.relief_pressure_pa, needed_pa, p.line_tau_s) / quantum_s - 1e-9))

    return Abstraction(
        params=p,
        unit_m=unit,
        raise_units=3,
        lower_units=lower_units,
        top_units=math.floor(p.stroke_m / unit + 1e-9),
        clamp_units=max(3, round(3.0 * clamp_scans)),
        release_units=release_units,
        levels_pa=levels,
        level_hold=levels.index(hold) if hold in levels else len(levels),
        level_set=levels.index(p.b2_set_pa),
        level_reset=levels.index(p.b2_reset_pa),
        level_leak=max(i for i, b in enumerate(levels) if b <= leak_pa),
        level_retract=levels.index(retract) if retract in levels else len(levels),
        up_feed=up,
        down_vent=vent,
        down_leak=locked,
        down_feed_leak=fed_leak,
        quantum_s=quantum_s,
        decays=((0.0, tau), (0.0, tau), (0.0, tau_leak), (leak_pa, tau_leak)),
        raise_lag=lag_scans(p.raise_pressure_pa),
        lower_lag=lag_scans(p.lower_pressure_pa(p.load_kg)),
    )


class Decay(IntEnum):
    """Which first-order decay a falling clamp pressure follows (the dwell counts scans of that one)."""

    NONE = 0  # not falling
    VENT = 1  # the release line vents the chamber, towards 0 at clamp_tau_s
    LEAK = 2  # locked by the pilot checks, a leaking seal: towards 0 at clamp_leak_tau_s
    FED_LEAK = 3  # fed by the pump through a leaking seal: towards the leak's steady pressure at clamp_leak_tau_s


def decay_steps(ab: Abstraction, decay: Decay) -> tuple[int, ...]:
    return {Decay.VENT: ab.down_vent, Decay.LEAK: ab.down_leak, Decay.FED_LEAK: ab.down_feed_leak}[decay]


def rescale_dwell(ab: Abstraction, level: int, scans: int, old: Decay, new: Decay) -> int:
    """The scans ``new`` takes from the top of ``level`` to the pressure that ``scans`` of ``old`` reached.

    A decay's progress through a level is its dwell; when the decay changes (a Y2 coil opens, an E-stop or a power
    loss locks the chamber while the seal leaks, a release starts venting it) the pressure is where the old decay
    left it, and the new one goes on from there at its own rate. Carrying the dwell over unchanged would let a fast
    decay cross several levels in one scan. Worked example at the fastest leak (``clamp_leak_tau_s`` = 1 s): in the
    level [2.8, 3.2) MPa, 2 scans fed through the leak (towards 1.75 MPa) reach 1.75 + 1.45 e^-0.2 = 2.94 MPa;
    locked (towards 0), the leak takes 1 s ln(3.2 / 2.94) = 0.086 s from 3.2 MPa to there, one scan:

    >>> from dataclasses import replace
    >>> ab = abstraction(replace(configurations()["default"], clamp_leak_tau_s=1.0, clamp_hold_factor=1.11), 0.1)
    >>> level = ab.levels_pa.index(2.8e6)
    >>> rescale_dwell(ab, level, 2, Decay.FED_LEAK, Decay.LEAK)
    1
    """
    lo = ab.levels_pa[level]
    hi = ab.levels_pa[level + 1] if level + 1 < len(ab.levels_pa) else ab.params.clamp_supply_pressure_pa
    target, tau = ab.decays[old]
    pressure = max(lo, target + (hi - target) * math.exp(-scans * ab.quantum_s / tau))
    target, tau = ab.decays[new]
    return round(design.lag_time(hi, target, pressure, tau) / ab.quantum_s)


@dataclass(frozen=True)
class Plant:
    """The abstract plant: position and clamp travel on their lattices, pressure level and dwell, switch memory,
    frozen transducer readings (None while healthy)."""

    pos: int = 0
    travel: int = 0
    level: int = 0
    dwell: int = 0  # scans spent moving within the current level, signed: + building, - decaying
    decay: Decay = Decay.NONE  # what a negative dwell counts scans of
    b2_contact: bool = False
    x1_frozen: int | None = None
    p2_frozen: int | None = None
    delivered: bool = False  # the pump delivered during the last scan (what B1 reads)
    line: int = 0  # scans the main line has been building with a motion valve open and flow (capped at the lag)


def _level_pa(ab: Abstraction, level: int) -> float:
    """What P2 reads in a level: its middle (the supply at the top)."""
    if level >= ab.top_level:
        return ab.params.clamp_supply_pressure_pa
    return 0.5 * (ab.levels_pa[level] + ab.levels_pa[level + 1])


def _climb(level: int, dwell: int, steps: Sequence[int], limit: int) -> tuple[int, int]:
    """One scan of a rising pressure: dwell grows, levels are crossed while their time is used up."""
    dwell = max(dwell, 0) + 1
    while level < limit and dwell >= steps[level]:
        dwell -= steps[level]
        level += 1
    return level, dwell if level < limit else 0


def _fall(level: int, dwell: int, steps: Sequence[int], floor: int) -> tuple[int, int]:
    """One scan of a falling pressure (dwell counted negative): ``steps[i]`` scans take it through level i."""
    dwell = -min(dwell, 0) + 1
    while level > floor and dwell >= steps[level]:
        dwell -= steps[level]
        level -= 1
    return level, -dwell if level > floor else 0


def _decay(ab: Abstraction, s: Plant, decay: Decay, floor: int) -> tuple[int, int, Decay]:
    """One scan of ``decay`` from ``s``: its progress through the level rescaled first if the decay changed."""
    dwell = s.dwell
    if dwell < 0 and s.decay is not decay:
        dwell = -rescale_dwell(ab, s.level, -dwell, s.decay, decay)
    level, dwell = _fall(s.level, dwell, decay_steps(ab, decay), floor)
    return level, dwell, decay if dwell else Decay.NONE


def plant_step(ab: Abstraction, s: Plant, coils: Coils, faults: frozenset[Fault]) -> Plant:
    """One scan of the abstract plant under the PLC's coils."""
    powered = Fault.POWER_LOSS not in faults
    y1, yn1, yn2, pump = (coils.y1, coils.yn1, coils.yn2, coils.pump) if powered else (False,) * 4
    y2 = coils.y2 and powered and Fault.Y2_COIL_OPEN not in faults
    flow = pump and Fault.SUPPLY_PRESSURE_LOSS not in faults
    pos, line = s.pos, 0
    if flow and y1 != yn1:
        line = min(max(ab.raise_lag, ab.lower_lag), s.line + 1)  # a pause lets the line decay: it starts again
    if flow and y1 and not yn1 and Fault.OVERLOAD not in faults and line >= ab.raise_lag:
        pos = min(ab.top_units, pos + ab.raise_units)
    elif flow and yn1 and not y1 and line >= ab.lower_lag:
        pos = max(0, pos - ab.lower_units)
    travel, level, dwell, decay = s.travel, s.level, s.dwell, Decay.NONE
    leak = Fault.CLAMP_LEAK in faults
    if flow and y2 and not yn2:
        if travel < ab.clamp_units:  # a piston stroking freely has no pressure
            travel, level, dwell = min(ab.clamp_units, travel + 3), 0, 0
        elif leak and level > ab.level_leak:
            level, dwell, decay = _decay(ab, s, Decay.FED_LEAK, ab.level_leak)
        elif leak:
            level, dwell = (level, 0) if level == ab.level_leak else _climb(level, dwell, ab.up_feed, ab.level_leak)
        else:
            level, dwell = _climb(level, dwell, ab.up_feed, ab.top_level)
    elif flow and yn2 and not y2:
        if travel >= ab.clamp_units and level >= ab.level_retract:  # vent first, then retract
            level, dwell, decay = _decay(ab, s, Decay.VENT, ab.level_retract - 1)
        else:
            travel, level, dwell = max(0, travel - ab.release_units), 0, 0
    elif leak and level:
        level, dwell, decay = _decay(ab, s, Decay.LEAK, 0)
    else:
        dwell = 0
    contact = True if level >= ab.level_set else False if level < ab.level_reset else s.b2_contact
    return Plant(pos, travel, level, dwell, decay, contact, s.x1_frozen, s.p2_frozen, flow, line)


def sensors(
    ab: Abstraction, s: Plant, faults: frozenset[Fault], chatter: bool
) -> tuple[bool, bool, float, float, bool]:
    """(B2, A1, X1 m, P2 Pa, B1) as the PLC reads them."""
    b2 = s.b2_contact
    if Fault.B2_CHATTER in faults:
        b2 = chatter
    if Fault.B2_STUCK_OPEN in faults:
        b2 = False
    if Fault.B2_STUCK_CLOSED in faults:
        b2 = True
    a1 = s.pos * ab.unit_m <= ab.params.a1_made_below_m
    if Fault.A1_STUCK_OPEN in faults:
        a1 = False
    if Fault.A1_STUCK_CLOSED in faults:
        a1 = True
    x1 = (s.pos if s.x1_frozen is None else s.x1_frozen) * ab.unit_m
    p2 = _level_pa(ab, s.level if s.p2_frozen is None else s.p2_frozen)
    return b2, a1, x1, p2, s.delivered


@dataclass
class Report:
    """What one exploration found."""

    kinds: tuple[Fault, ...]
    events: tuple[Fault, ...] = ()  # the intermittent faults that came and went at every scan besides
    config: str = ""
    states: int = 0
    transitions: int = 0
    depth: int = 0
    seconds: float = 0.0
    violation: str | None = None
    detected: dict[Fault, set[Monitor]] = field(default_factory=dict)  # monitors that latched while it was active
    modes: set[Mode] = field(default_factory=set)
    positions: set[int] = field(default_factory=set)

    @property
    def name(self) -> str:
        return "+".join(k.value for k in self.kinds) or "none"


def _fault_choices(active: frozenset[Fault], kinds: tuple[Fault, ...]) -> list[frozenset[Fault]]:
    """Every fault set the next scan may have: a component fault that began stays, an intermittent one comes and
    goes."""
    options = [(True,) if kind in active and kind not in INTERMITTENT else (False, True) for kind in kinds]
    return [frozenset(k for k, on in zip(kinds, combo, strict=True) if on) for combo in itertools.product(*options)]


class _Interned:
    """Distinct values to small ints and back, so search keys are tuples of ints (hashing a dataclass is slow)."""

    def __init__(self) -> None:
        self.ids: dict = {}
        self.values: list = []

    def __call__(self, value) -> int:
        found = self.ids.get(value)
        if found is None:
            found = self.ids[value] = len(self.values)
            self.values.append(value)
        return found


def _command_class(command: Command) -> Command:
    """What the invariants make of a command (a new one, a reset, or neither): one representative of each."""
    return Command.CLAMP if command in NEW_COMMANDS else command if command is Command.RESET else Command.NONE


def explore(
    params: LiftParams,
    kinds: Sequence[Fault] = (),
    *,
    events: Sequence[Fault] = tuple(INTERMITTENT),
    quantum_s: float | None = None,
    max_states: int | None = None,
    step: interlock.StepFunction | None = None,
    config: str = "",
) -> Report:
    """Breadth-first search to the fixpoint of every input sequence with the component fault kinds ``kinds`` (at
    most two) and the ``events`` (power loss and return, supply loss and return) at every scan.

    A node is (interlock state, abstract plant, active faults, invariant monitor), each interned to an int.
    The interlock's :func:`~lift_hydraulics.interlock.step` (or ``step``, for mutation tests) is called once per
    distinct (state, inputs); the plant step and the invariant check likewise: they are pure, so memoising them
    changes nothing but the time.
    """
    step = step or interlock.step
    kinds, events = tuple(kinds), tuple(e for e in events if e not in kinds)
    if len([k for k in kinds if k not in INTERMITTENT]) > 2 or not set(events) <= INTERMITTENT:
        raise ValueError("at most two component fault kinds per exploration, and only power or supply as events")
    explored = kinds + events
    quantum_s = params.scan_dt_s if quantum_s is None else quantum_s  # one abstract scan is one PLC scan
    ab = abstraction(params, quantum_s)
    cfg = InterlockConfig.from_params(params)
    dt_ns = seconds_to_ns(quantum_s)
    limits = Limits.of(params, quantum_s)
    report = Report(kinds=kinds, events=events, config=config, detected={k: set() for k in explored})
    logics, plants, fault_sets, watches, coil_ids = _Interned(), _Interned(), _Interned(), _Interned(), _Interned()
    inputs_per_read = 2 * len(COMMANDS)  # the E-stop button both ways, every command
    # (logic id, sensors, powered) -> the distinct outcomes of every input: (next logic id, coils id, operator,
    # reported, fault monitor if FAULT latched, a representative input). Inputs with equal outcomes are one class:
    # the plant step sees only the coils, the invariants only the operator's class and the report.
    logic_memo: dict = {}
    plant_memo: dict = {}  # (plant id, coils id, faults id) -> next plant id
    check_memo: dict = {}  # (plant ids, coils id, operator, reported, watch id, faults id, sensors) -> (watch, broken)
    frozen_memo: dict = {}  # (plant id, faults id) -> plant id with the transducer faults applied
    sensor_memo: dict = {}  # (plant id, faults id, chatter) -> (b2, a1, x1, p2, b1)
    t0 = time.perf_counter()
    start = (logics(InterlockState()), plants(Plant()), fault_sets(frozenset()), watches(Watch()))
    seen = {start}
    layer = [start]
    choices_memo: dict = {}

    def outcomes(lid: int, read: tuple, powered: bool) -> list[tuple]:
        found: dict = {}
        b2, a1, x1, p2, b1 = read
        for estop in (False, True):
            for command in COMMANDS:
                inputs = interlock.Inputs(command, estop, b2, a1, x1, p2, powered, b1)
                logic, out = step(logics.values[lid], inputs, dt_ns, cfg)
                operator = Operator(estop=estop, command=_command_class(command))
                monitor = logic.fault_monitor if logic.mode in (Mode.FAULT, Mode.FAULT_HOLD) else None
                outcome = (logics(logic), coil_ids(out.coils), operator, logic.fault is not None, monitor)
                found.setdefault(outcome, (command, estop))
        return [(*outcome, rep) for outcome, rep in found.items()]

    while layer and report.violation is None:
        nxt_layer: list = []
        for node in layer:
            lid, pid, fid, wid = node
            choices = choices_memo.get(fid)
            if choices is None:
                choices = choices_memo[fid] = [fault_sets(c) for c in _fault_choices(fault_sets.values[fid], explored)]
            for afid in choices:
                active = fault_sets.values[afid]
                here = frozen_memo.get((pid, afid))
                if here is None:
                    plant = plants.values[pid]
                    if Fault.X1_FROZEN in active and plant.x1_frozen is None:
                        plant = replace(plant, x1_frozen=plant.pos)
                    if Fault.P2_FROZEN in active and plant.p2_frozen is None:
                        plant = replace(plant, p2_frozen=plant.level)
                    here = frozen_memo[(pid, afid)] = plants(plant)
                powered = Fault.POWER_LOSS not in active
                for chatter in (False, True) if Fault.B2_CHATTER in active else (False,):
                    skey = (here, afid, chatter)
                    read = sensor_memo.get(skey)
                    if read is None:
                        read = sensor_memo[skey] = sensors(ab, plants.values[here], active, chatter)
                    lkey = (lid, read, powered)
                    classes = logic_memo.get(lkey)
                    if classes is None:
                        classes = logic_memo[lkey] = outcomes(lid, read, powered)
                    report.transitions += inputs_per_read
                    for nlid, cid, operator, reported, monitor, rep in classes:
                        pkey = (here, cid, afid)
                        after = plant_memo.get(pkey)
                        if after is None:
                            after = plant_memo[pkey] = plants(
                                plant_step(ab, plants.values[here], coil_ids.values[cid], active)
                            )
                        ckey = (here, after, cid, operator, reported, wid, afid, read)
                        result = check_memo.get(ckey)
                        if result is None:
                            before_p, after_p = plants.values[here], plants.values[after]
                            physics = Physics(
                                position_before_m=before_p.pos * ab.unit_m,
                                position_after_m=after_p.pos * ab.unit_m,
                                travel_before=before_p.travel / ab.clamp_units,
                                travel_after=after_p.travel / ab.clamp_units,
                                clamp_before_pa=_level_pa(ab, before_p.level),
                                clamp_after_pa=_level_pa(ab, after_p.level),
                                coils=coil_ids.values[cid],
                                faults=active,
                                b2=read[0],
                                a1=read[1],
                                x1_m=read[2],
                                p2_pa=read[3],
                            )
                            watch, broken = check(physics, operator, reported, watches.values[wid], limits)
                            result = check_memo[ckey] = (watches(watch), broken)
                        nwid, broken = result
                        if broken is not None:
                            command, estop = rep
                            report.violation = (
                                f"invariant {broken} [faults {report.name}]: {logics.values[lid]}, "
                                f"{plants.values[here]}, active {sorted(f.value for f in active)}, "
                                f"{watches.values[wid]} --{command.value}, estop={estop}, sensors {read}--> "
                                f"{logics.values[nlid]}, {coil_ids.values[cid]}, {plants.values[after]}"
                            )
                            break
                        if monitor is not None:
                            for k in active:
                                report.detected[k].add(monitor)
                        new = (nlid, after, afid, nwid)
                        if new not in seen:
                            seen.add(new)
                            nxt_layer.append(new)
                    if report.violation:
                        break
                if report.violation:
                    break
            if report.violation:
                break
            if max_states is not None and len(seen) > max_states:
                report.violation = f"state limit {max_states} exceeded [faults {report.name}]"
                break
        if nxt_layer:
            report.depth += 1
        layer = nxt_layer
    report.states = len(seen)
    report.modes = {logics.values[n[0]].mode for n in seen}
    report.positions = {plants.values[n[1]].pos for n in seen}
    report.seconds = time.perf_counter() - t0
    return report


# --- configurations: the declared ranges at their ends ------------------------------------------------------------
#: Timing parameters whose range ends the exploration visits.
TIMING = (
    "b2_on_delay_s",
    "clamp_discrepancy_s",
    "home_discrepancy_s",
    "clamp_timeout_factor",
    "stall_time_s",
    "lower_timeout_factor",
    "clamp_tau_s",
    "clamp_feed_time_s",
)
#: Non-timing parameters whose range ends it visits too, with the scan (``physical_low``: 0.05 s and no load,
#: ``physical_high``: 0.1 s, the top of ``scan_dt_s``'s range). The load near the stall load (``heavy``) needs clamps
#: that can hold it: eight 50/25 mm clamps fed to the same stroke time.
PHYSICAL = ("check_valve_drift_m_s", "clamp_leak_pressure_ratio", "stall_min_travel_m")
_BIG_CLAMPS = {"clamp_bore_m": 0.05, "clamp_rod_m": 0.025, "clamp_count": 8, "clamp_flow_m3_s": 5e-4}


def _range_end(name: str, upper: bool) -> float:
    """The end of ``name``'s declared range (an open end: a millionth inside; no lower bound but 0: a thousandth of
    the default)."""
    from youbot_core.declared_params import fields_of

    fld = fields_of(LiftParams)[name][1]
    meta = fld.metadata
    if upper:
        return meta["le"] if meta.get("le") is not None else meta["lt"] * (1 - 1e-6)
    if meta.get("ge") is not None:
        return meta["ge"]
    default = fld.default
    if not isinstance(default, (int, float)):
        raise TypeError(f"{name} has no numeric default")
    return meta["gt"] * (1 + 1e-3) if meta["gt"] else default * 1e-3


def nearest_valid(values: dict, name: str, end: float) -> float:
    """``end`` if the cross-checks accept ``name`` = ``end`` with ``values``, else the accepted value nearest to it on
    the way from ``values[name]`` (accepted): bisection to the cross-check's boundary, then a thousandth of the way
    back, clear of it."""
    from youbot_core.errors import ConfigError

    def accepted(value: float) -> bool:
        try:
            from_mapping(LiftParams, {**values, name: value})
        except ConfigError:
            return False
        return True

    if accepted(end):
        return end
    good, bad = values[name], end
    for _ in range(60):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if accepted(mid) else (good, mid)
    return good + 1e-3 * (values[name] - end)


def _at_ends(base: dict, names: Sequence[str], upper: bool) -> dict:
    """``base`` with each of ``names`` at its range's end, or the nearest valid value; a second pass takes the ends
    that a cross-check with a parameter set later had held back (a long clamp lag needs a long feed time)."""
    values = dict(base)
    for _ in range(2):
        for name in names:
            values[name] = nearest_valid(values, name, _range_end(name, upper))
    return values


def configurations(quantum_s: float = 0.1, stroke_m: float = 0.03) -> dict[str, LiftParams]:
    """The exploration's parameter sets: the defaults; every timing parameter at the low end of its range, and at
    the high end; the non-timing ones (drift, leak ratio, stall travel, the load, the scan) at their low ends and at
    their high ends. An end that a cross-check refuses is moved to the nearest value it accepts, as a user would
    have to (:func:`nearest_valid`): a low discrepancy time shorter than the travel between the two home switch
    points, a low stall time below what a healthy start or undoing a stalled raise needs, and (the stroke is short
    here, so the lower watchdog is too) a high stall time above what a lowering at home can undo before that
    watchdog stops it."""
    base = {
        **to_mapping(LiftParams()),
        "scan_dt_s": quantum_s,
        "stroke_m": stroke_m,
        "working_height_m": stroke_m / 2,
        "top_band_m": min(LiftParams().top_band_m, stroke_m / 4),
    }
    out = {"default": from_mapping(LiftParams, base)}
    for label, upper in (("low", False), ("high", True)):
        out[label] = from_mapping(LiftParams, _at_ends(base, TIMING, upper))
    low = _at_ends({**base, "scan_dt_s": quantum_s / 2, "load_kg": 0.0}, PHYSICAL, False)
    out["physical_low"] = from_mapping(LiftParams, low)
    out["physical_high"] = from_mapping(LiftParams, _at_ends(base, PHYSICAL, True))
    # Near the stall load the line takes longest to reach the raise pressure; the stall time bounds how near (a
    # healthy start must fit in it); beyond the stall load nothing rises. Overload: just beyond it.
    p = LiftParams()
    stall_kg = design.stall_load(p.relief_pressure_pa, p.back_pressure_pa, p.bore_m, p.rod_m, p.efficiency)
    heavy = {**base, **_BIG_CLAMPS, "overload_kg": round(1.01 * stall_kg)}
    out["heavy"] = from_mapping(LiftParams, {**heavy, "load_kg": nearest_valid(heavy, "load_kg", 0.999 * stall_kg)})
    return out


def fault_sets(pairs: bool, kinds: Sequence[Fault] = COMPONENTS) -> list[tuple[Fault, ...]]:
    """No fault, every single kind of ``kinds``, and (with ``pairs``) every unordered pair of them."""
    kinds = list(kinds)
    sets: list[tuple[Fault, ...]] = [(), *((k,) for k in kinds)]
    if pairs:
        sets += list(itertools.combinations(kinds, 2))
    return sets


def run_all(
    params: LiftParams,
    sets: Iterable[tuple[Fault, ...]],
    *,
    quantum_s: float | None = None,
    max_states: int | None = None,
) -> list[Report]:
    """One exploration per fault set."""
    return [explore(params, kinds, quantum_s=quantum_s, max_states=max_states) for kinds in sets]


# --- results and the README's figures -----------------------------------------------------------------------------
#: The modules whose code decides what an exploration finds, and the parts of this one that do.
_EXPLORED_MODULES = ("interlock", "invariants", "detection", "lift_params", "lift_faults", "coils", "design")
_EXPLORED_HERE = {
    "COMMANDS",
    "DETECTED_BY",
    "COMPONENTS",
    "AbstractionError",
    "Abstraction",
    "_lattice",
    "abstraction",
    "Decay",
    "decay_steps",
    "rescale_dwell",
    "Plant",
    "_level_pa",
    "_climb",
    "_fall",
    "_decay",
    "plant_step",
    "sensors",
    "_fault_choices",
    "_Interned",
    "_command_class",
    "explore",
    "TIMING",
    "PHYSICAL",
    "_BIG_CLAMPS",
    "_range_end",
    "nearest_valid",
    "_at_ends",
    "configurations",
}


def _docstring_spans(tree: ast.Module) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """The (start, end) source positions of every docstring in ``tree``."""
    spans = []
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (
            isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
            and body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)
        ):
            doc = body[0].value
            end = (doc.end_lineno or doc.lineno, doc.col_offset if doc.end_col_offset is None else doc.end_col_offset)
            spans.append(((doc.lineno, doc.col_offset), end))
    return spans


def _definition_lines(tree: ast.Module, names: set[str]) -> list[tuple[int, int]]:
    """The (first, last) lines of the top-level definitions and assignments of ``names``, decorators included."""
    lines = []
    for node in tree.body:
        targets = (
            {node.name}
            if isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef))
            else {t.id for t in getattr(node, "targets", [getattr(node, "target", None)]) if isinstance(t, ast.Name)}
        )
        if targets & names:
            first = min([node.lineno, *(d.lineno for d in getattr(node, "decorator_list", []))])
            lines.append((first, node.end_lineno or node.lineno))
    return lines


#: Token kinds that carry code; comments, blank lines and the encoding marker do not.
_CODE_TOKENS = frozenset(
    {tokenize.NAME, tokenize.NUMBER, tokenize.STRING, tokenize.OP, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT}
)


def _code_of(source: str, names: set[str] | None = None) -> str:
    r"""The module's code as tokens, one per line, without comments and docstrings (only the top-level definitions in
    ``names``, if given). Tokens, not ``ast.dump``: the AST's fields change between Python versions (3.12 added some),
    the tokens of a source do not; an f-string is one token here, as ``tokenize`` gives it before 3.12.

    >>> _code_of('x = f"{a}"  # why\n') == _code_of('x = f"{a}"\n')
    True
    >>> _code_of("def f():\n    'Doc.'\n    return 1  # one\n").split()
    ['NAME', 'def', 'NAME', 'f', 'OP', '(', 'OP', ')', 'OP', ':', 'NEWLINE', 'INDENT', 'NAME', 'return', 'NUMBER', '1',
    'NEWLINE', 'DEDENT']
    """
    tree = ast.parse(source)
    docs = _docstring_spans(tree)
    keep = None if names is None else _definition_lines(tree, names)
    offsets = list(itertools.accumulate((len(line) for line in source.splitlines(keepends=True)), initial=0))
    out: list[str] = []
    fstring_start: tuple[int, int] | None = None
    depth, after_doc = 0, False
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        kind, start, end = tok.type, tok.start, tok.end
        name = tokenize.tok_name[kind]
        if name == "FSTRING_START":  # 3.12+: an f-string comes in parts; join them into the one STRING of 3.11
            depth += 1
            if depth == 1:
                fstring_start = start
            continue
        if depth:
            if name == "FSTRING_END":
                depth -= 1
                if depth == 0 and fstring_start is not None:
                    kind, start = tokenize.STRING, fstring_start
                else:
                    continue
            else:
                continue
        if kind not in _CODE_TOKENS:
            continue
        if keep is not None and not any(first <= start[0] <= last for first, last in keep):
            continue
        if kind == tokenize.STRING and any(a <= start and end <= b for a, b in docs):
            after_doc = True  # its statement's NEWLINE goes with it
            continue
        if after_doc and kind == tokenize.NEWLINE:
            after_doc = False
            continue
        after_doc = False
        if kind in (tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT):  # structure only: their text is layout
            out.append(tokenize.tok_name[kind])
            continue
        text = (
            source[offsets[start[0] - 1] + start[1] : offsets[end[0] - 1] + end[1]]
            if kind == tokenize.STRING
            else tok.string
        )
        out.append(f"{tokenize.tok_name[kind]} {text}")
    return "\n".join(out)


@functools.cache
def fingerprint() -> str:
    """A hash of the code an exploration runs (docstrings and comments aside): a recorded result is current while
    its row carries this value (``tests/lift_hydraulics/test_lift_exhaustive.py`` checks it). The same on every
    Python version."""
    from pathlib import Path

    here = Path(__file__).parent
    parts = [_code_of((here / f"{m}.py").read_text(encoding="utf-8")) for m in _EXPLORED_MODULES]
    parts.append(_code_of(Path(__file__).read_text(encoding="utf-8"), _EXPLORED_HERE))
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]


def result_row(r: Report, code: str | None = None) -> dict:
    """One exploration as a JSON-ready row (``lift-verify explore --json`` writes a list of them); ``code`` is the
    :func:`fingerprint` of the code that ran it."""
    found = sorted({m.value for monitors in r.detected.values() for m in monitors})
    return {
        "config": r.config,
        "faults": [k.value for k in r.kinds],
        "events": [e.value for e in r.events],
        "states": r.states,
        "transitions": r.transitions,
        "depth": r.depth,
        "seconds": round(r.seconds, 2),
        "violation": r.violation,
        "detected_by": found,
        "code": code or fingerprint(),
    }


def single_detected(row: dict) -> bool:
    """A single-fault row's fault was detected by one of its monitors (power loss stops the PLC: always true)."""
    kind = Fault(row["faults"][0])
    return bool({m.value for m in DETECTED_BY[kind]} & set(row["detected_by"]))


def _pair_name(pair: Sequence[str]) -> str:
    return "+".join(f"`{k}`" for k in pair)


def _with_events(row: dict) -> bool:
    return set(row.get("events", ())) >= {f.value for f in INTERMITTENT}


def figures_markdown(rows: Sequence[dict], command: str = "lift-verify figures lift-verify.json") -> str:
    """The README's exploration figures from ``rows`` (the JSON of ``lift-verify explore``; a later row for the
    same configuration, faults and events replaces an earlier one): a summary per configuration, exactly which
    fault pairs were explored (with power and supply lost and back at every scan, or without) and held, and the
    single faults at the first configuration.

    >>> rows = [{"config": "default", "faults": [], "states": 10, "transitions": 70, "depth": 3,
    ...          "violation": None, "detected_by": [], "events": ["power_loss", "supply_pressure_loss"]},
    ...         {"config": "default", "faults": ["overload"], "states": 20, "transitions": 140, "depth": 4,
    ...          "violation": None, "detected_by": ["stall"], "events": ["power_loss", "supply_pressure_loss"]}]
    >>> print(figures_markdown(rows).splitlines()[4])
    | `default` | 2 | 30 | 210 | 4 | 1 of 10 | 0 of 45 | 0 of 45 | 0 |
    """
    latest: dict[tuple[str, tuple[str, ...], bool], dict] = {}
    for row in rows:
        latest[(row["config"], tuple(row["faults"]), _with_events(row))] = row
    configs = list(dict.fromkeys(c for c, _, _ in latest))
    kinds = [k.value for k in COMPONENTS]
    all_pairs = [tuple(p) for p in itertools.combinations(kinds, 2)]
    out = [
        f"<!-- generated by `{command}`; do not edit by hand -->",
        "",
        "| configuration | explorations | states | transitions | deepest (scans) | single faults safe and detected, "
        "with the events | fault pairs with the events | fault pairs without | pairs with a broken invariant |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    coverage: list[str] = []
    for config in configs:
        mine = {(faults, ev): row for (c, faults, ev), row in latest.items() if c == config}
        singles = [row for (faults, ev), row in mine.items() if len(faults) == 1 and ev]
        good_singles = [row for row in singles if row["violation"] is None and single_detected(row)]
        pairs = {(tuple(sorted(f, key=kinds.index)), ev): row for (f, ev), row in mine.items() if len(f) == 2}
        broken = [p for p, row in pairs.items() if row["violation"] is not None]
        with_ev = [p for p, ev in pairs if ev]
        without = [p for p, ev in pairs if not ev]
        out.append(
            f"| `{config}` | {len(mine)} | {sum(r['states'] for r in mine.values())} "
            f"| {sum(r['transitions'] for r in mine.values())} | {max(r['depth'] for r in mine.values())} "
            f"| {len(good_singles)} of {len(kinds)} | {len(with_ev)} of {len(all_pairs)} "
            f"| {len(without)} of {len(all_pairs)} | {len(broken)} |"
        )
        unexplored = [k for k in kinds if ((k,), True) not in mine]
        if unexplored:
            coverage.append(
                f"* `{config}`, single faults not explored with the events: "
                + ", ".join(f"`{k}`" for k in unexplored)
                + "."
            )
        for label, explored in (("with the events", with_ev), ("without them", without)):
            missing = [p for p in all_pairs if p not in explored]
            if not explored:
                continue
            if not missing:
                text = f"every pair of the {len(kinds)} component fault kinds ({len(all_pairs)})"
            elif len(explored) < len(missing):  # name the shorter list
                text = (
                    f"{len(explored)} pairs: "
                    + ", ".join(_pair_name(p) for p in all_pairs if p in explored)
                    + f"; the other {len(missing)} not"
                )
            else:
                text = f"{len(explored)} pairs; not: " + ", ".join(_pair_name(p) for p in missing)
            bad = [p for p in broken if p[0] in explored and p[1] == (label == "with the events")]
            text += f"; every invariant held in {len(explored) - len(bad)} of {len(explored)}"
            if bad:
                text += "; broken: " + "; ".join(
                    f"{_pair_name(p[0])} ({pairs[p]['violation'].split(':')[0]})" for p in bad
                )
            coverage.append(f"* `{config}`, {label}: {text}.")
        if not pairs:
            coverage.append(f"* `{config}`: no pairs explored.")
    total = list(latest.values())
    out.append(
        f"| all | {len(total)} | {sum(r['states'] for r in total)} | {sum(r['transitions'] for r in total)} "
        f"| {max((r['depth'] for r in total), default=0)} | | | | |"
    )
    out += ["", '"The events": power and supply lost and back at every scan. Fault pairs covered:', "", *coverage]
    if configs:
        first = configs[0]
        out += [
            "",
            f"Single faults at `{first}`, with the events:",
            "",
            "| fault | states | transitions | deepest (scans) | safe | detected by |",
            "|---|---|---|---|---|---|",
        ]
        for kind in kinds:
            single = latest.get((first, (kind,), True))
            if single is None:
                out.append(f"| `{kind}` | not explored | | | | |")
                continue
            found = ", ".join(f"`{m}`" for m in single["detected_by"]) or "the PLC stops (no monitor)"
            safe = "yes" if single["violation"] is None else f"no: {single['violation'].split(':')[0]}"
            out.append(
                f"| `{kind}` | {single['states']} | {single['transitions']} | {single['depth']} | {safe} | {found} |"
            )
    return "\n".join(out)
