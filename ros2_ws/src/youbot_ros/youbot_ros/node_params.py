"""Declare a node's parameters from youbot_core's parameter dataclasses, and validate them.

Each dataclass field becomes one ROS parameter (``group.field``) with its description.
Values are validated by :func:`youbot_core.declared_params.from_mapping`, the same check the
batch simulator applies, so a bad params file gives the same message everywhere. A
runtime ``set_parameters`` is accepted only for parameters the node lists as tunable,
and only if the new value passes the same validation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from youbot_core.declared_params import LAYER_SWITCH, fields_of, from_mapping, to_mapping
from youbot_core.errors import ConfigError


def _ros_value(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


#: Parameters rclpy itself declares on every node; never "unknown".
ROS_BUILTIN_PARAMETERS = {"use_sim_time", "start_type_description_service"}


def _prefix(group: str) -> str:
    """The name prefix of a group; the group "" holds un-prefixed (flat) parameters."""
    return f"{group}." if group else ""


def _split(name: str) -> tuple[str, str]:
    """'control.kp' -> ('control', 'kp'); a flat 'load_kg' -> ('', 'load_kg')."""
    group, dot, leaf = name.partition(".")
    return (group, leaf) if dot else ("", name)


def refuse_undeclared_layers(node_name: str, groups: Mapping[str, type], overrides: Mapping[str, Any]) -> None:
    """A params file that switches a layer on (``<group>.enabled: true``) for a node that does not declare that
    group is refused: the node would run as if the layer were off, the run would not be what the file says.

    >>> on = {"cell.enabled": Parameter("cell.enabled", value=True)}
    >>> refuse_undeclared_layers("trajectory_node", {"task": object}, on)
    Traceback (most recent call last):
    ...
    youbot_core.errors.ConfigError: parameter 'cell.enabled' = true switches on the cell layer, which trajectory_node
    does not run: start the layer's own trajectory_node (youbot-launch picks the layer's nodes)
    """
    for name, value in overrides.items():
        group, leaf = _split(name)
        if leaf == LAYER_SWITCH and group and group not in groups and getattr(value, "value", value) is True:
            raise ConfigError(
                f"parameter '{name}' = true switches on the {group} layer, which {node_name} does not "
                f"run: start the layer's own {node_name} (youbot-launch picks the layer's nodes)"
            )


def declare_groups(node: Node, groups: Mapping[str, type], *, layer_neutral: bool = False) -> dict[str, Any]:
    """Declare every field of every group; return the validated dataclass per group.

    Unknown parameters under a declared group (a typo in the params file) are an error, and so is a
    layer switched on that the node does not run (:func:`refuse_undeclared_layers`), unless the node is
    ``layer_neutral``: no layer changes it (it runs as it is in any graph, as the odometry does).
    """
    configs: dict[str, Any] = {}
    overrides = getattr(node, "_parameter_overrides", {})
    if not layer_neutral:
        refuse_undeclared_layers(node.get_name(), groups, overrides)
    for group, cls in groups.items():
        names = fields_of(cls)
        prefix = _prefix(group)
        unknown = sorted(
            k
            for k in overrides
            if _split(k)[0] == group and _split(k)[1] not in names and k not in ROS_BUILTIN_PARAMETERS
        )
        if unknown:
            raise ConfigError(
                f"unknown parameter '{unknown[0]}': known parameters are "
                + ", ".join(f"{prefix}{n}" for n in sorted(names))
            )
        defaults = to_mapping(cls())
        values = {}
        for name, (_, fld) in names.items():
            desc = ParameterDescriptor(description=fld.metadata.get("doc", ""), dynamic_typing=True)
            param = node.declare_parameter(prefix + name, _ros_value(defaults[name]), desc)
            values[name] = param.value
        configs[group] = from_mapping(cls, values, prefix=prefix)
    return configs


def install_validator(
    node: Node,
    groups: Mapping[str, type],
    tunable: set[str],
    apply: Callable[[str, Any], None],
) -> None:
    """Reject runtime changes outside ``tunable`` or out of range; ``apply(group, config)`` takes the rest."""

    def on_set(params: list[Parameter]) -> SetParametersResult:
        pending: dict[str, dict[str, Any]] = {}
        for p in params:
            group, leaf = _split(p.name)
            if group not in groups or p.name in ROS_BUILTIN_PARAMETERS:
                continue  # not ours (use_sim_time and friends)
            if p.name not in tunable:
                return SetParametersResult(successful=False, reason=f"parameter '{p.name}' is read-only at runtime")
            pending.setdefault(group, {})[leaf] = p.value
        built: dict[str, object] = {}
        for group, changes in pending.items():
            current = {n: node.get_parameter(_prefix(group) + n).value for n in fields_of(groups[group])}
            try:
                built[group] = from_mapping(groups[group], {**current, **changes}, prefix=_prefix(group))
            except ConfigError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        for group, cfg in built.items():
            apply(group, cfg)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
