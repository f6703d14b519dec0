"""Scripted lift scenarios: parse and validate the YAML, then run it scan by scan on the pure emulator.

Format (times in s)::

    duration: 40.0          # required, > 0 and <= MAX_DURATION_S (3600 s); runs to the first scan at or after it
    dt: 0.01                # scan time, optional (default: the scan_dt_s parameter)
    load_kg: 250            # optional
    params: {b2_on_delay_s: 0.2}   # optional overrides of any LiftParams field
    events:
      - {t: 0.5, cmd: clamp}                                 # clamp release raise lower stop estop reset
      - {t: 5.0, fault: supply_pressure_loss, active: true}  # inject / clear a fault
      - {t: 6.0, estop: true}                                # E-stop button pressed (true) or released (false)

``raise`` and ``lower`` are held from their event until the next ``cmd`` event, or until the
interlock ends or refuses the motion (end of stroke, home, fault: hold-to-run); the other commands
last one scan. A list, ``cmd: [a, b]``, presses the buttons together. The E-stop overrides
everything pressed with it (ISO 13850; a reset pressed with it is no reset): it alone is issued. A
stop overrides the starts pressed with it (IEC 60204-1 9.2.5.3: clamp, release, raise, lower are
dropped); a reset with it follows a scan later. Otherwise the buttons are issued in their order, one
scan each; ``raise`` with ``lower`` is one press that the hold-to-run arbiter
(:mod:`lift_hydraulics.hold_to_run`, the node's too) refuses, and the lift stops. Events at the
same scan are applied in file order; several ``cmd`` events at one scan are issued on consecutive
scans, except the E-stop: an ``estop`` command acts in the first scan at or after its time, and the
commands still waiting are dropped. The E-stop button latches: pressed (``estop: true``) and
released again between two scans, it still acts in the next scan. The faults of the
``inject_faults`` parameter (from ``params`` or the params file) are active from t = 0, until an
event clears them.

The file must be UTF-8 YAML of at most :data:`MAX_SCENARIO_BYTES` with at most :data:`MAX_EVENTS`
events, a key may not appear twice in a mapping, merge keys (``<<``) are not taken, a parameter is
given once (``dt`` or ``params.scan_dt_s``, ``load_kg`` or ``params.load_kg``), and every number
must be finite: anything else is a :class:`~lift_hydraulics.errors.ScenarioError` naming the file,
the line or field and what is allowed.

Every scan is checked against the safety invariants on the plant's physical state and the
operator's inputs (:mod:`lift_hydraulics.invariants`); a broken invariant raises
:class:`~lift_hydraulics.invariants.InvariantError`.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from lift_hydraulics.emulator import EmulatorState, ScanRecord, coils_of, scan
from lift_hydraulics.errors import ScenarioError
from lift_hydraulics.hold_to_run import HELD_COMMANDS, HoldToRun, after_scan, current, press
from lift_hydraulics.interlock import Command, InterlockConfig, Mode, seconds_to_ns
from lift_hydraulics.invariants import Checker, Operator, physics_of_scan
from lift_hydraulics.lift_faults import Fault, parse_fault, parse_fault_list
from lift_hydraulics.lift_params import LiftParams
from youbot_core.declared_params import (
    YamlRefused,
    fields_of,
    from_mapping,
    load_strict_yaml,
    node_params,
    node_sections,
    read_params_file,
    read_text,
    to_mapping,
)
from youbot_core.errors import ConfigError

_TOP_KEYS = ("duration", "dt", "load_kg", "params", "events")
_COMMANDS = [c.value for c in Command if c is not Command.NONE]
#: The longest scenario, s: an hour of machine time (a slow seal leak takes minutes to show).
MAX_DURATION_S = 3600.0
#: The largest scenario file, bytes (the shipped ones are a few hundred).
MAX_SCENARIO_BYTES = 1024 * 1024
#: The most events a scenario may list.
MAX_EVENTS = 10_000
#: Parameters a ROS node has that are not the lift's (rclpy's own).
_ROS_OWN = frozenset({"use_sim_time", "start_type_description_service"})
#: The top-level fields that are a parameter too: given once, here or in ``params``.
_TOP_PARAMS = {"dt": "scan_dt_s", "load_kg": "load_kg"}
#: The starts a stop pressed with them overrides.
_STARTS = frozenset({Command.CLAMP, Command.RELEASE, Command.RAISE, Command.LOWER})


@dataclass(frozen=True)
class ScenarioEvent:
    t: float
    line: int
    commands: tuple[Command, ...] = ()  # one, or several pressed together
    fault: Fault | None = None
    active: bool | None = None
    estop: bool | None = None


@dataclass(frozen=True)
class Scenario:
    duration_s: float
    params: LiftParams
    events: tuple[ScenarioEvent, ...] = field(default_factory=tuple)
    source: str = "<scenario>"


def _number(value: Any, where: str, *, positive: bool = False) -> float:
    if isinstance(value, str) and _looks_numeric(value):
        raise ScenarioError(
            f"{where} = {value!r} is text in YAML (write an exponent with its sign and a decimal "
            "point, as in 1.0e+3): must be a finite number"
        )
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _LARGEST_INT:
        raise ScenarioError(
            f"{where} = an integer of {len(str(abs(value)))} digits: must be a finite number "
            f"(at most {_LARGEST_INT:.0e})"
        )
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{where} = {value!r}: must be a finite number")
    if positive and value <= 0:
        raise ScenarioError(f"{where} = {value!r} is out of range: must be > 0")
    return float(value)


_LARGEST_INT = 10**15  # far past any time or load of a scenario, and exact as a float


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def presses(commands: Sequence[Command]) -> list[tuple[Command, ...]]:
    """The scans a list of commands pressed together takes. The E-stop overrides everything pressed with it (a
    reset with it is no reset): it alone. A stop overrides the starts pressed with it (IEC 60204-1 9.2.5.3): the
    stop, then a reset if one was pressed. Otherwise the others in their order, one a scan; raise with lower is one
    press (both buttons: the arbiter refuses them and stops).

    >>> presses([Command.RAISE, Command.ESTOP, Command.RESET])
    [(<Command.ESTOP: 'estop'>,)]
    >>> presses([Command.RAISE, Command.STOP])
    [(<Command.STOP: 'stop'>,)]
    >>> presses([Command.CLAMP, Command.LOWER, Command.RAISE])
    [(<Command.CLAMP: 'clamp'>,), (<Command.LOWER: 'lower'>, <Command.RAISE: 'raise'>)]
    """
    unique = list(dict.fromkeys(commands))
    if Command.ESTOP in unique:
        return [(Command.ESTOP,)]
    if Command.STOP in unique:
        stop: list[tuple[Command, ...]] = [(Command.STOP,)]
        return stop + [(c,) for c in unique if c is not Command.STOP and c not in _STARTS]
    first: list[tuple[Command, ...]] = []
    rest = unique
    both = tuple(c for c in rest if c in HELD_COMMANDS)
    if len(both) < 2:
        return first + [(c,) for c in rest]
    at = rest.index(both[0])
    others = [(c,) for c in rest if c not in HELD_COMMANDS]
    return first + others[:at] + [both] + others[at:]


def _parse_event(raw: Any, line: int, duration: float, where: str) -> ScenarioEvent:
    here = f"{where} line {line}: event"
    if not isinstance(raw, Mapping):
        raise ScenarioError(f"{here} must be a mapping like {{t: 1.0, cmd: clamp}}, got {raw!r}")
    if "t" not in raw:
        raise ScenarioError(f"{here} has no 't' (time in s)")
    t = _number(raw["t"], f"{here} field 't'")
    if not 0.0 <= t <= duration:
        raise ScenarioError(f"{here} field 't' = {t!r} is out of range: must be within [0, duration={duration}]")
    kinds = [k for k in ("cmd", "fault", "estop") if k in raw]
    if len(kinds) != 1:
        raise ScenarioError(f"{here} must have exactly one of 'cmd', 'fault', 'estop'; has {kinds or 'none'}")
    allowed = {"cmd": {"t", "cmd"}, "fault": {"t", "fault", "active"}, "estop": {"t", "estop"}}[kinds[0]]
    extra = sorted(set(map(str, raw)) - allowed)
    if extra:
        raise ScenarioError(f"{here} has unknown field '{extra[0]}': allowed fields are {', '.join(sorted(allowed))}")
    if kinds[0] == "cmd":
        names = raw["cmd"] if isinstance(raw["cmd"], list) else [raw["cmd"]]
        for name in names:
            if not isinstance(name, str) or name not in _COMMANDS:
                raise ScenarioError(
                    f"{here} field 'cmd' = {raw['cmd']!r} is not a command: must be one of "
                    + ", ".join(_COMMANDS)
                    + " (or a list of them, pressed together)"
                )
        if not names:
            raise ScenarioError(f"{here} field 'cmd' is an empty list: name at least one command")
        return ScenarioEvent(t=t, line=line, commands=tuple(Command(n) for n in names))
    if kinds[0] == "fault":
        try:
            fault = parse_fault(raw["fault"], where=f"{here} field 'fault'")
        except ConfigError as exc:
            raise ScenarioError(str(exc)) from None
        active = raw.get("active", True)
        if not isinstance(active, bool):
            raise ScenarioError(f"{here} field 'active' = {active!r}: must be true or false")
        return ScenarioEvent(t=t, line=line, fault=fault, active=active)
    if not isinstance(raw["estop"], bool):
        raise ScenarioError(f"{here} field 'estop' = {raw['estop']!r}: must be true or false")
    return ScenarioEvent(t=t, line=line, estop=raw["estop"])


def parse_scenario(text: str, *, source: str = "<scenario>", base: LiftParams | None = None) -> Scenario:
    """Validate scenario YAML text; errors are :class:`ScenarioError` naming the line or field."""
    try:
        doc, root = load_strict_yaml(text)
    except YamlRefused as exc:
        merge = "a merge key '<<' is not taken in a scenario (it lets a key be given twice): write each field once"
        invalid = "{where}{at}: not valid YAML: {problem}"
        deep = ": nested too deeply to be a scenario"
        raise ScenarioError(exc.worded(source, merge=merge, deep=deep, invalid=invalid, at=" line {line}")) from None
    if not isinstance(doc, Mapping) or not isinstance(root, yaml.MappingNode):
        raise ScenarioError(f"{source}: a scenario must be a mapping with 'duration' and 'events'")
    lines = {k.value: k.start_mark.line + 1 for k, _ in root.value}
    unknown = sorted(set(map(str, doc)) - set(_TOP_KEYS))
    if unknown:
        raise ScenarioError(
            f"{source} line {lines.get(unknown[0], '?')}: unknown field '{unknown[0]}': "
            f"allowed fields are {', '.join(_TOP_KEYS)}"
        )
    if "duration" not in doc:
        raise ScenarioError(f"{source}: missing field 'duration' (s)")
    duration = _number(doc["duration"], f"{source} line {lines['duration']}: field 'duration'", positive=True)
    if duration > MAX_DURATION_S:
        raise ScenarioError(
            f"{source} line {lines['duration']}: field 'duration' = {doc['duration']!r} is out of "
            f"range: must be > 0 and <= {MAX_DURATION_S:g} (s)"
        )
    overrides: dict[str, Any] = dict(to_mapping(base or LiftParams()))
    extra = doc.get("params")
    if extra is not None and not isinstance(extra, Mapping):
        raise ScenarioError(f"{source} line {lines['params']}: field 'params' must be a mapping of parameter values")
    for top, name in _TOP_PARAMS.items():
        if top in doc and name in (extra or {}):
            raise ScenarioError(
                f"{source} line {lines[top]}: field '{top}' and 'params.{name}' give the same "
                "parameter twice: give it once"
            )
    overrides.update(extra or {})
    if "dt" in doc:
        overrides["scan_dt_s"] = _number(doc["dt"], f"{source} line {lines['dt']}: field 'dt'", positive=True)
    if "load_kg" in doc:
        overrides["load_kg"] = _number(doc["load_kg"], f"{source} line {lines['load_kg']}: field 'load_kg'")
    try:
        params = from_mapping(LiftParams, overrides)
    except ConfigError as exc:
        key = next((k for k in ("dt", "load_kg", "params") if k in lines), None)
        where = f" line {lines[key]}" if key else ""
        raise ScenarioError(f"{source}{where}: {exc}") from None
    raw_events = doc.get("events")
    if raw_events is not None and not isinstance(raw_events, list):
        raise ScenarioError(f"{source} line {lines['events']}: field 'events' must be a list")
    raw_events = raw_events or []
    if len(raw_events) > MAX_EVENTS:
        raise ScenarioError(
            f"{source} line {lines['events']}: field 'events' lists {len(raw_events)} events: at most {MAX_EVENTS}"
        )
    event_nodes = dict(root.value)
    items = next(v for k, v in event_nodes.items() if k.value == "events").value if raw_events else []
    events = tuple(
        _parse_event(raw, node.start_mark.line + 1, duration, source)
        for raw, node in zip(raw_events, items, strict=True)
    )
    return Scenario(duration_s=duration, params=params, events=tuple(sorted(events, key=lambda e: e.t)), source=source)


def load_scenario(path: str | Path, *, base: LiftParams | None = None) -> Scenario:
    path = Path(path)
    try:
        text = read_text(path, "scenario", max_bytes=MAX_SCENARIO_BYTES)
    except ConfigError as exc:
        raise ScenarioError(str(exc)) from None
    return parse_scenario(text, source=str(path), base=base)


#: The names of the cell's parameters (``cell.*``), which the cell's variant of the lift node declares.
_CELL_PREFIX = "cell."


def params_from_file(path: str | Path) -> LiftParams:
    """The lift's parameters from a ROS 2 params file: the sections rclpy gives the node ``lift_node`` (``/**``,
    ``lift_node``, ``/lift_node``, ``/**/lift_node``, a later one over an earlier one; a parameter given different
    values in two of them is refused: :func:`~youbot_core.declared_params.node_params`), as the node reads them.
    In ``/**`` the other nodes' groups (``task.*``, ``control.*``, ...) and names are not the lift's; in the
    ``lift_node`` sections every entry must be one the node declares (a :class:`LiftParams` field, rclpy's own, or
    a ``cell.*`` parameter, which the cell's variant of the node declares and checks: the scenario runs the lift
    alone): a misspelt, nested or dotted name there is an error, not dropped."""
    nodes = read_params_file(path)
    lift_names = set(fields_of(LiftParams))
    own = {k: v for key in node_sections("lift_node")[1:] for k, v in nodes.get(key, {}).items()}
    try:
        for name in own:
            if name not in lift_names and not name.startswith(_CELL_PREFIX) and name not in _ROS_OWN:
                nested = next((f"'{n}'" for n in (name.partition(".")[0],) if n in lift_names), None)
                why = f" ({nested} is a value, not a group)" if nested else ""
                raise ConfigError(
                    f"unknown parameter '{name}' in section lift_node{why}: the lift's parameters "
                    "are " + ", ".join(sorted(lift_names)) + " and cell.*"
                )
        section = node_params(nodes, "lift_node")
        return from_mapping(LiftParams, {k: v for k, v in section.items() if k in lift_names})
    except ConfigError as exc:
        raise ConfigError(f"parameter file {str(path)!r}: {exc}") from None


def run(scenario: Scenario, *, check: bool = True) -> Iterator[ScanRecord]:
    """Every scan of the scenario, from t = 0 to the first scan at or after ``duration`` (a duration that is not a
    whole number of scans runs to the scan that covers it, so every event it lists acts).

    With ``check`` (the default) every scan is checked against the invariants of
    :mod:`lift_hydraulics.invariants`, which raise :class:`~lift_hydraulics.invariants.InvariantError`; they
    judge the E-stop on what the scenario asked for, whatever the runner made of it.
    """
    params = scenario.params
    dt = params.scan_dt_s
    dt_ns = seconds_to_ns(dt)
    config = InterlockConfig.from_params(params)
    checker = Checker(params, dt)
    state = EmulatorState()
    pending = deque(scenario.events)
    queued: deque[tuple[Command, ...]] = deque()
    hold = HoldToRun()
    faults: set[Fault] = set(parse_fault_list(params.inject_faults))  # the params' faults, from t = 0
    estop = False
    # The last scan is the first at or after the duration, so an event at any t <= duration is read (a duration
    # that is not a whole number of scans runs to the scan that covers it).
    n_scans = math.ceil(scenario.duration_s / dt - 1e-9)
    for k in range(n_scans + 1):
        t = k * dt
        asked_estop = button_pressed = False
        while pending and pending[0].t <= t + 1e-9:
            event = pending.popleft()
            if event.commands:
                queued.extend(presses(event.commands))
                asked_estop = asked_estop or Command.ESTOP in event.commands
            elif event.fault is not None:
                (faults.add if event.active else faults.discard)(event.fault)
            elif event.estop is not None:
                estop = event.estop
                button_pressed = button_pressed or event.estop
        if asked_estop:
            # The E-stop overrides everything: it acts in this scan, and what waited behind it is dropped.
            queued = deque([(Command.ESTOP,)])
        refusal = None
        if queued:
            for pressed in queued.popleft():
                hold, command, why = press(hold, pressed, now_ns=k * dt_ns, window_ns=None)
                refusal = why or refusal
        else:
            command = current(hold, k * dt_ns)
        before = replace(state, t=t)
        active = frozenset(faults)
        # The button latches: a press released again before this scan still acts in it.
        button = estop or button_pressed
        state, record = scan(before, command, button, active, params, config, dt)
        if refusal is not None:
            record = replace(record, refused=refusal)
        hold = after_scan(hold, Mode(record.state))
        if check:
            check_scan(checker, before, state, record, active, estop=button or asked_estop, command=command)
        yield record


def check_scan(
    checker: Checker,
    before: EmulatorState,
    after: EmulatorState,
    record: ScanRecord,
    faults: frozenset[Fault],
    *,
    estop: bool,
    command: Command,
) -> None:
    """Check one emulator scan: the plant's fields before and after it, the E-stop asked for (the button, or
    the command) and the command given; raises :class:`~lift_hydraulics.invariants.InvariantError`."""
    physics = physics_of_scan(
        before.plant, after.plant, coils_of(record), faults, record.b2, record.a1, record.x1_m, record.p2_pa
    )
    operator = Operator(estop=estop or command is Command.ESTOP, command=command)
    checker.scan(physics, operator, record.fault is not None, record.t, record)
