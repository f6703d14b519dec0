"""Parameter overrides for in-process nodes, read from the same params YAML as --params-file."""

from __future__ import annotations

from pathlib import Path

from rclpy.parameter import Parameter

from youbot_core.declared_params import node_params, read_params_file


def _ros_value(value: object) -> object:
    # ROS arrays are homogeneous: a YAML list like [1.0, 0, 0] becomes all floats.
    if isinstance(value, list) and any(isinstance(v, float) for v in value):
        return [float(v) for v in value]
    return value


def overrides_for(path: str | Path, node_name: str, extra: dict | None = None) -> list[Parameter]:
    """The parameters ``node_name`` gets from ``path`` (``/**`` plus its own section), plus ``extra``."""
    values = node_params(read_params_file(path), node_name)
    values.update(extra or {})
    return [Parameter(name, value=_ros_value(v)) for name, v in values.items()]
