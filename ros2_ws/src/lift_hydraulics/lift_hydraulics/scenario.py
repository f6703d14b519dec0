"""Scripted lift scenarios: parse and validate the YAML, then run it scan by scan on the pure emulator.

Format (times in s)::

    duration: 40.0          # required, > 0
    dt: 0.01                # scan time, optional (default: the scan_dt_s parameter)
    load_kg: 250            # optional
    params: {b2_on_delay_s: 0.2}   # optional overrides of any LiftParams field
    events:
      - {t: 0.5, cmd: clamp}                                 # clamp release raise lower stop estop reset
      - {t: 5.0, fault: supply_pressure_loss, active: true}  # inject / clear a fault
      - {t: 6.0, estop: true}                                # E-stop button pressed (true) or released (false)

``raise`` and ``lower`` are held from their event until the next ``cmd`` event, or until the
interlock ends or refuses the motion (end of stroke, home, fault: hold-to-run);
the other commands last one scan. ``cmd: [raise, lower]`` presses both buttons at once: the
hold-to-run arbiter (:mod:`lift_hydraulics.hold_to_run`, the same one the node uses) refuses both
and stops. Events at the same scan are applied in file order; several ``cmd`` events at one scan
are issued on consecutive scans.

Every scan is checked against the safety invariants on the plant's physical state
(:mod:`lift_hydraulics.invariants`); a broken invariant raises
:class:`~lift_hydraulics.invariants.InvariantError`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml
from youbot_core.errors import ConfigError
from youbot_core.declared_params import from_mapping, to_mapping

from lift_hydraulics.emulator import EmulatorState, ScanRecord, scan
from lift_hydraulics.errors import ScenarioError
from lift_hydraulics.hold_to_run import HoldToRun, after_scan, current, press
from lift_hydraulics.interlock import Command, InterlockConfig, Mode, seconds_to_ns
from lift_hydraulics.invariants import Checker
from lift_hydraulics.lift_faults import Fault, parse_fault
from lift_hydraulics.lift_params import LiftParams

_TOP_KEYS = ("duration", "dt", "load_kg", "params", "events")
_COMMANDS = [c.value for c in Command if c is not Command.NONE]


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
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
        raise ScenarioError(f"{where} = {value!r}: must be a number")
    if positive and value <= 0:
        raise ScenarioError(f"{where} = {value!r} is out of range: must be > 0")
    return float(value)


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
                raise ScenarioError(f"{here} field 'cmd' = {raw['cmd']!r} is not a command: must be one of "
                                    + ", ".join(_COMMANDS) + " (or a list of them, pressed together)")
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
        doc = yaml.safe_load(text)
        root = yaml.compose(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" line {mark.line + 1}" if mark is not None else ""
        raise ScenarioError(f"{source}{line}: not valid YAML: {getattr(exc, 'problem', exc)}") from None
    if not isinstance(doc, Mapping) or not isinstance(root, yaml.MappingNode):
        raise ScenarioError(f"{source}: a scenario must be a mapping with 'duration' and 'events'")
    lines = {k.value: k.start_mark.line + 1 for k, _ in root.value}
    unknown = sorted(set(map(str, doc)) - set(_TOP_KEYS))
    if unknown:
        raise ScenarioError(f"{source} line {lines.get(unknown[0], '?')}: unknown field '{unknown[0]}': "
                            f"allowed fields are {', '.join(_TOP_KEYS)}")
    if "duration" not in doc:
        raise ScenarioError(f"{source}: missing field 'duration' (s)")
    duration = _number(doc["duration"], f"{source} line {lines['duration']}: field 'duration'", positive=True)
    overrides: dict[str, Any] = dict(to_mapping(base or LiftParams()))
    extra = doc.get("params", {}) or {}
    if not isinstance(extra, Mapping):
        raise ScenarioError(f"{source} line {lines['params']}: field 'params' must be a mapping of parameter values")
    overrides.update(extra)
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
    raw_events = doc.get("events", []) or []
    if not isinstance(raw_events, list):
        raise ScenarioError(f"{source} line {lines['events']}: field 'events' must be a list")
    event_nodes = dict(root.value)
    items = next(v for k, v in event_nodes.items() if k.value == "events").value if raw_events else []
    events = tuple(
        _parse_event(raw, node.start_mark.line + 1, duration, source) for raw, node in zip(raw_events, items)
    )
    return Scenario(duration_s=duration, params=params, events=tuple(sorted(events, key=lambda e: e.t)),
                    source=source)


def load_scenario(path: str | Path, *, base: LiftParams | None = None) -> Scenario:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario {str(path)!r}: {exc.strerror}") from None
    return parse_scenario(text, source=str(path), base=base)


def run(scenario: Scenario, *, check: bool = True) -> Iterator[ScanRecord]:
    """Every scan of the scenario, from t = 0 to ``duration`` (inclusive of the last whole scan).

    With ``check`` (the default) every scan is checked against the invariants of
    :mod:`lift_hydraulics.invariants`, which raise :class:`~lift_hydraulics.invariants.InvariantError`.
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
    faults: set[Fault] = set()
    estop = False
    n_scans = int(round(scenario.duration_s / dt))
    for k in range(n_scans + 1):
        t = k * dt
        while pending and pending[0].t <= t + 1e-9:
            event = pending.popleft()
            if event.commands:
                queued.append(event.commands)
            elif event.fault is not None:
                (faults.add if event.active else faults.discard)(event.fault)
            elif event.estop is not None:
                estop = event.estop
        refusal = None
        if queued:
            for pressed in queued.popleft():
                hold, command, why = press(hold, pressed, now_ns=k * dt_ns, window_ns=None)
                refusal = why or refusal
        else:
            command = current(hold, k * dt_ns)
        before = replace(state, t=t)
        active = frozenset(faults)
        state, record = scan(before, command, estop, active, params, config, dt)
        if refusal is not None:
            record = replace(record, refused=refusal)
        hold = after_scan(hold, Mode(record.state))
        if check:
            checker.scan(before, state, record, command, active)
        yield record
