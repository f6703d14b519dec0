"""Declared parameters: one frozen dataclass per parameter group, filled from a ROS 2 params YAML.

Every parameter is declared once, as a dataclass field made with :func:`param`, with
its default, a description and its validation (``gt``, ``ge``, ``le``, ``lt``,
``choices``, ``length``). The batch simulator and the ROS nodes both build their
configuration through :func:`from_mapping`, so a bad value gets the same message
everywhere::

    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class Gains:
    ...     kp: float = param(2.0, "proportional gain, 1/s", ge=0.0)
    >>> from_mapping(Gains, {"kp": 3.0})
    Gains(kp=3.0)
    >>> from_mapping(Gains, {"kp": -1.0})
    Traceback (most recent call last):
    ...
    youbot_core.errors.ConfigError: parameter 'kp' = -1.0 is out of range: must be >= 0.0
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar, get_type_hints

import yaml

from youbot_core.errors import ConfigError

T = TypeVar("T")

#: The section of a ROS 2 params file that applies to every node.
ALL_NODES = "/**"
#: A group with ``<group>.enabled: true`` switches on a layer built on top of the robot (a group that only a
#: layer's nodes and configs declare); a reader that does not run that layer refuses it.
LAYER_SWITCH = "enabled"


def param(
    default: Any,
    doc: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    choices: Sequence[Any] | None = None,
    length: int | None = None,
) -> Any:
    """Declare one parameter: its default, what it means (with unit) and its allowed range."""
    meta = {"doc": doc, "gt": gt, "ge": ge, "lt": lt, "le": le, "choices": choices, "length": length}
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: tuple(default), metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _range_text(meta: Mapping[str, Any]) -> str:
    parts = []
    for key, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if meta.get(key) is not None:
            parts.append(f"{op} {meta[key]}")
    return " and ".join(parts)


_INT64_MIN, _INT64_MAX = -(2**63), 2**63 - 1


def short_repr(value: Any) -> str:
    """``repr`` of a value for an error message, cut to one readable line (a 400-digit integer is not)."""
    try:
        text = repr(value)
    except ValueError:  # an integer past Python's digit limit
        return "an integer of more than 4300 digits"
    return text if len(text) <= 40 else f"{text[:20]}...({len(text)} characters)"


def _text_number_hint(value: Any) -> str:
    """Why a number came as text: PyYAML (YAML 1.1) reads an exponent without a decimal point, ``1e-9``, as a
    string, where rcl's parser reads a double.

    >>> print(_text_number_hint("1e-9"))
     (YAML 1.1 reads 1e-9 as text: write 1.0e-9)
    >>> _text_number_hint("fast"), _text_number_hint("nan"), _text_number_hint(3)
    ('', '', '')
    """
    match = re.fullmatch(r"([-+]?[0-9]+)[eE]([-+]?)([0-9]+)", value) if isinstance(value, str) else None
    if match is None:
        return ""
    mantissa, sign, digits = match.groups()
    return f" (YAML 1.1 reads {value} as text: write {mantissa}.0e{sign or '+'}{digits})"


def _check_number(name: str, value: Any, want_int: bool, meta: Mapping[str, Any]) -> float | int:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        kind = "an integer" if want_int else "a number"
        hint = _text_number_hint(value)
        raise ConfigError(f"parameter '{name}' = {value!r} has the wrong type: must be {kind}{hint}")
    if want_int and not isinstance(value, int):
        raise ConfigError(f"parameter '{name}' = {value!r} has the wrong type: must be an integer")
    if isinstance(value, int) and not _INT64_MIN <= value <= _INT64_MAX:
        # A ROS integer parameter is 64-bit, and a larger integer has no float either (OverflowError).
        raise ConfigError(
            f"parameter '{name}' = {short_repr(value)} is too large: an integer must fit in 64 "
            "bits (a ROS integer parameter)"
        )
    if not math.isfinite(value):
        raise ConfigError(f"parameter '{name}' = {value!r} must be finite")
    bounds = (
        ("gt", lambda v, b: v > b),
        ("ge", lambda v, b: v >= b),
        ("lt", lambda v, b: v < b),
        ("le", lambda v, b: v <= b),
    )
    for key, ok in bounds:
        bound = meta.get(key)
        if bound is not None and not ok(value, bound):
            raise ConfigError(f"parameter '{name}' = {value!r} is out of range: must be {_range_text(meta)}")
    return int(value) if want_int else float(value)


def coerce(name: str, value: Any, annotation: Any, meta: Mapping[str, Any]) -> Any:
    """Check one value against its declared type and range; return it in canonical form."""
    text = str(annotation)
    if text in ("bool", "<class 'bool'>"):
        if not isinstance(value, bool):
            raise ConfigError(f"parameter '{name}' = {value!r} has the wrong type: must be true or false")
        return value
    if text in ("str", "<class 'str'>"):
        if not isinstance(value, str):
            raise ConfigError(f"parameter '{name}' = {value!r} has the wrong type: must be a string")
        if meta.get("choices") is not None and value not in meta["choices"]:
            raise ConfigError(f"parameter '{name}' = {value!r} is not allowed: must be one of {list(meta['choices'])}")
        return value
    if text in ("int", "<class 'int'>"):
        return _check_number(name, value, True, meta)
    if text in ("float", "<class 'float'>"):
        return _check_number(name, value, False, meta)
    if text.startswith("tuple") or text == "<class 'tuple'>":
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise ConfigError(f"parameter '{name}' = {value!r} has the wrong type: must be a list of numbers")
        length = meta.get("length")
        if length is not None and len(value) != length:
            raise ConfigError(f"parameter '{name}' has {len(value)} values: must have exactly {length}")
        return tuple(_check_number(f"{name}[{i}]", v, False, meta) for i, v in enumerate(value))
    raise TypeError(f"parameter '{name}': unsupported declared type {annotation!r}")  # programming error


def fields_of(cls: type) -> dict[str, tuple[Any, dataclasses.Field]]:
    """Name -> (type, field) of a parameter dataclass."""
    hints = get_type_hints(cls)
    return {f.name: (hints[f.name], f) for f in dataclasses.fields(cls)}


def from_mapping(cls: type[T], values: Mapping[str, Any], *, prefix: str = "") -> T:
    """Build and validate a parameter dataclass from ``{name: value}``; unknown names are an error."""
    declared = fields_of(cls)
    for key in values:
        if not isinstance(key, str):  # YAML gives 1: 2 an integer key (sorting it among names would fail too)
            raise ConfigError(
                f"parameter name {prefix}{short_repr(key)} ({type(key).__name__}) is not a string: known parameters "
                "are " + ", ".join(prefix + n for n in sorted(declared))
            )
    unknown = sorted(set(values) - set(declared))
    if unknown:
        raise ConfigError(
            f"unknown parameter '{prefix}{unknown[0]}': known parameters are "
            + ", ".join(prefix + n for n in sorted(declared))
        )
    kwargs = {}
    for name, (annotation, fld) in declared.items():
        if name in values:
            kwargs[name] = coerce(prefix + name, values[name], annotation, fld.metadata)
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:  # __post_init__ cross-checks
        raise ConfigError(str(exc)) from None


def to_mapping(obj: Any) -> dict[str, Any]:
    """The inverse of :func:`from_mapping`: ``{name: value}`` with tuples as lists (YAML/ROS friendly)."""
    out = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """ROS 2 nested parameter namespaces ``{a: {b: 1}}`` -> ``{"a.b": 1}``."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def split_groups(flat: Mapping[str, Any], groups: Sequence[str]) -> dict[str, dict[str, Any]]:
    """``{"control.kp": 1}`` -> ``{"control": {"kp": 1}}``; a name outside ``groups`` is an error."""
    out: dict[str, dict[str, Any]] = {g: {} for g in groups}
    for name, value in flat.items():
        group, _, leaf = name.partition(".")
        if group not in out or not leaf:
            raise ConfigError(
                f"unknown parameter '{name}': parameters are grouped as " + ", ".join(f"{g}.*" for g in groups)
            )
        out[group][leaf] = value
    return out


def uniform_sequences(tree: Any) -> Any:
    """``tree`` (a params YAML document) with every list that mixes integers and floats written as floats.

    PyYAML, and so youbot-sim, reads ``[1.0, -0.8, 0, 0.6]`` as numbers; rcl's parser, which every
    node reads its params file with, refuses it ("Sequence should be of same type"). The files the
    launchers write go through this, so a config youbot-sim accepts runs in the graph too. Other
    lists (all integers, booleans, strings) are left as they are.

    >>> uniform_sequences({"/**": {"ros__parameters": {"task": {"initial_config": [1.0, 0, -2], "n": [1, 2]}}}})
    {'/**': {'ros__parameters': {'task': {'initial_config': [1.0, 0.0, -2.0], 'n': [1, 2]}}}}
    >>> uniform_sequences([True, 1.0])  # a boolean is no number here: left for the node to refuse
    [True, 1.0]
    """
    if isinstance(tree, Mapping):
        return {key: uniform_sequences(value) for key, value in tree.items()}
    if isinstance(tree, list):
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in tree)
        if numbers and any(isinstance(v, float) for v in tree):
            return [float(v) for v in tree]
        return [uniform_sequences(v) for v in tree]
    return tree


class UniqueKeyLoader(yaml.SafeLoader):
    r"""PyYAML's safe loader, but a key given twice in one mapping is an error (PyYAML keeps the last, silently).

    >>> try:
    ...     yaml.load("a: 1\nb: {c: 2, c: 3}\n", Loader=UniqueKeyLoader)
    ... except yaml.YAMLError as exc:
    ...     print(f"line {exc.problem_mark.line + 1}: {exc.problem}")
    line 2: key 'c' is given twice (first on line 2)
    """

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            first: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":  # '<<: *base' may be overridden key by key
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    earlier = first.setdefault(key, key_node)
                except TypeError:  # an unhashable key: the base constructor says so
                    continue
                if earlier is not key_node:
                    raise yaml.constructor.ConstructorError(
                        None,
                        None,
                        f"key {key!r} is given twice (first on line {earlier.start_mark.line + 1})",
                        key_node.start_mark,
                    )
        return super().construct_mapping(node, deep)


def yaml_problem(exc: yaml.YAMLError) -> tuple[int | None, str]:
    r"""A YAML error's line (1-based, None if unknown) and what is wrong, in one line.

    >>> try:
    ...     yaml.safe_load("a: 1\n---\nb: 2\n")
    ... except yaml.YAMLError as exc:
    ...     print(yaml_problem(exc))
    (2, 'but found another document (expected a single document in the stream)')
    """
    mark = getattr(exc, "problem_mark", None)
    problem, context = getattr(exc, "problem", None), getattr(exc, "context", None)
    if problem is None:  # a reader error (a character YAML does not allow): no mark, one message
        return None, " ".join(str(exc).split())
    text = f"{problem} ({context})" if context else problem
    return (mark.line + 1 if mark is not None else None), " ".join(text.split())


#: The largest configuration or scenario file read, bytes: far above any real one, and a bound on what
#: ``/dev/zero`` or a runaway generator can make us read.
MAX_TEXT_BYTES = 4 * 1024 * 1024


def read_text(path: Path, what: str, *, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """A text file's content as UTF-8; an unreadable, non-UTF-8 or larger than ``max_bytes`` file is a
    :class:`ConfigError` naming it."""
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
        if len(data) > max_bytes:
            raise ConfigError(f"cannot read {what} {str(path)!r}: larger than {max_bytes} bytes")
        return data.decode("utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"cannot read {what} {str(path)!r}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at "
            f"offset {exc.start})"
        ) from None


def merge_key_line(root: yaml.Node | None) -> int | None:
    r"""The line of the first merge key (``<<``) in a composed YAML tree, or None (aliases are visited once).

    >>> merge_key_line(yaml.compose("a: &b {x: 1}\nc:\n  <<: *b\n  x: 2\n"))
    3
    """
    seen: set[int] = set()
    stack = [root] if root is not None else []
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                if key.tag == "tag:yaml.org,2002:merge":
                    return key.start_mark.line + 1
                stack += [key, value]
        elif isinstance(node, yaml.SequenceNode):
            stack += node.value
    return None


class YamlRefused(Exception):
    """Why :func:`load_strict_yaml` refused a text: ``kind`` is 'merge' (a merge key), 'deep' (nested past the
    recursion limit), 'syntax' (PyYAML's error, a key given twice included) or 'value' (an integer past Python's
    digit limit); ``line`` 1-based or None; ``problem`` in one line. Each reader words it for its own file."""

    def __init__(self, kind: str, line: int | None, problem: str) -> None:
        super().__init__(problem)
        self.kind, self.line, self.problem = kind, line, problem

    def worded(self, where: str, *, merge: str, deep: str, invalid: str, at: str) -> str:
        """The refusal in one line for ``where`` (the file): ``merge`` follows "WHERE line N: ", ``deep`` follows
        WHERE, ``invalid`` is a format of ``where``, ``at`` (``at`` formatted with ``line``, or '') and ``problem``.

        >>> refused = YamlRefused("syntax", 3, "oops")
        >>> refused.worded("f", merge="", deep="", invalid="{where}{at}: {problem}", at=" line {line}")
        'f line 3: oops'
        """
        if self.kind == "merge":
            return f"{where} line {self.line}: {merge}"
        if self.kind == "deep":
            return f"{where}{deep}"
        line = "" if self.line is None else at.format(line=self.line)
        return invalid.format(where=where, at=line, problem=self.problem)


def load_strict_yaml(text: str) -> tuple[Any, yaml.Node | None]:
    r"""The document and its composed tree, parsed with :class:`UniqueKeyLoader`: no key given twice in a mapping
    and no merge key (``<<``, which lets a key be given twice); anything else is :class:`YamlRefused`.

    >>> load_strict_yaml("a: 1\n")[0]
    {'a': 1}
    >>> try:
    ...     load_strict_yaml("a: &b {x: 1}\nc:\n  <<: *b\n")
    ... except YamlRefused as exc:
    ...     print(exc.kind, exc.line)
    merge 3
    """
    try:
        root = yaml.compose(text, Loader=UniqueKeyLoader)
        merge = merge_key_line(root)
        if merge is not None:
            raise YamlRefused("merge", merge, "a merge key '<<' is not taken")
        return yaml.load(text, Loader=UniqueKeyLoader), root
    except RecursionError:
        raise YamlRefused("deep", None, "nested too deeply") from None
    except yaml.YAMLError as exc:
        line, problem = yaml_problem(exc)
        raise YamlRefused("syntax", line, problem) from None
    except ValueError as exc:  # an integer past Python's digit limit (int() in the YAML constructor)
        raise YamlRefused("value", None, str(exc)) from None


def read_params_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read a ROS 2 params YAML: ``{node_name: {flat_param: value}}`` in the file's order, validated for shape. A
    merge key (``<<``) is refused: it gives a parameter twice, and rcl's parser does not take it."""
    path = Path(path)
    text = read_text(path, "parameter file")
    try:
        doc, _ = load_strict_yaml(text)
    except YamlRefused as exc:
        merge = "a merge key '<<' is not taken in a parameter file (it lets a parameter be given twice): write each "
        wording = dict(merge=merge + "parameter once", deep=" is nested too deeply", at=" at line {line}")
        message = exc.worded(
            f"parameter file {str(path)!r}", invalid="{where} is not valid YAML{at}: {problem}", **wording
        )
        raise ConfigError(message) from None
    if not isinstance(doc, Mapping):
        raise ConfigError(f"parameter file {str(path)!r} must map node names to 'ros__parameters'")
    nodes: dict[str, dict[str, Any]] = {}
    for node, body in doc.items():
        if not isinstance(body, Mapping) or set(body) != {"ros__parameters"}:
            raise ConfigError(
                f"parameter file {str(path)!r}: section {node!r} must contain exactly one key 'ros__parameters'"
            )
        params = body["ros__parameters"]
        if not isinstance(params, Mapping):
            raise ConfigError(f"parameter file {str(path)!r}: {node}.ros__parameters must be a mapping")
        nodes[str(node)] = flatten(params)
    return nodes


def node_sections(node_name: str) -> tuple[str, ...]:
    """The sections of a params file that rclpy gives a node named ``node_name`` at the root namespace.

    >>> node_sections("lift_node")
    ('/**', 'lift_node', '/lift_node', '/**/lift_node')
    """
    return (ALL_NODES, node_name, "/" + node_name, f"{ALL_NODES}/{node_name}")


def node_params(nodes: Mapping[str, Mapping[str, Any]], node_name: str) -> dict[str, Any]:
    """The parameters one node receives, as rclpy gives them: every section that names it (:func:`node_sections`)
    in the file's order, a later one over an earlier one (``nodes`` as :func:`read_params_file` returns it).

    A parameter given different values in two of the node's own sections (``lift_node`` and ``/lift_node``, say),
    or in ``/**`` after one of them (where rclpy's file order would let the section for every node override the
    node's own), is a :class:`ConfigError`: which one the node takes is not what a reader of the file would expect.
    ``/**`` first, then the node's own section, is the usual overlay.

    >>> node_params({"/**": {"a": 1, "b": 2}, "/**/lift_node": {"b": 3}}, "lift_node")
    {'a': 1, 'b': 3}
    >>> node_params({"n": {"b": 3}, "/n": {"b": 4}}, "n")
    Traceback (most recent call last):
    ...
    youbot_core.errors.ConfigError: parameter 'b' is given twice for node n: 3 in section n, 4 in /n: give it once
    """
    names = node_sections(node_name)
    merged: dict[str, Any] = {}
    given: dict[str, str] = {}  # parameter -> the section its value came from
    for section, values in nodes.items():
        if section not in names:
            continue
        for name, value in values.items():
            earlier = given.get(name)
            same = earlier is not None and type(merged[name]) is type(value) and merged[name] == value
            if earlier is not None and earlier != ALL_NODES and not same:
                raise ConfigError(
                    f"parameter '{name}' is given twice for node {node_name}: {short_repr(merged[name])} in section "
                    f"{earlier}, {short_repr(value)} in {section}: give it once"
                )
            merged[name], given[name] = value, section
    return merged
