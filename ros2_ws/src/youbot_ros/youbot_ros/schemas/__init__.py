"""JSON Schemas (draft 2020-12) of the graph's topics that carry JSON in a std_msgs/String, where no standard
message fits: ``/task/config`` (:data:`TASK_CONFIG`) and ``/plant/result`` (:data:`PLANT_RESULT`).

The files ship in this package (``share/youbot_ros/schemas/`` in the colcon install tree, and beside this
module), and the topics' declarations in :mod:`youbot_ros.topics` name them, so the README's topic table links
them. ``task_config.schema.json`` is generated from the declared parameters (:func:`task_config_schema`: every
robot group's every parameter, its type, range, choices and description); ``python -m youbot_ros.schemas``
writes it again after a parameter changes, and a test keeps the file equal to the declarations. A layer on top
generates its own from the same function with its groups added: a workcell's plant publishes ``cell.*`` too,
and ``youbot_cell.schema`` ships that schema (``cell_task_config.schema.json``).
``plant_result.schema.json`` is written by hand: ``youbot_core.plant_session.PlantSession.result`` and the
layers' additions (``ended`` in a workcell, ``engine`` on MuJoCo). Both forbid keys they do not list, so a
new key fails the test that validates a real run's messages until the schema names it.

>>> sorted(load(TASK_CONFIG)["properties"])[:2]
['control.anti_windup', 'control.integral_limit']
>>> load(PLANT_RESULT)["required"][:3]
['ticks', 'sim_time_s', 'grasped']
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from importlib import resources
from typing import Any

TASK_CONFIG = "task_config.schema.json"
PLANT_RESULT = "plant_result.schema.json"
#: Where the schemas are in the repository, for links from the README (relative to its root).
REPO_DIR = "ros2_ws/src/youbot_ros/youbot_ros/schemas"
DIALECT = "https://json-schema.org/draft/2020-12/schema"


def load(name: str, package: str = __name__) -> dict[str, Any]:
    """A shipped schema by file name (:data:`TASK_CONFIG`, :data:`PLANT_RESULT`) in ``package``."""
    return json.loads(resources.files(package).joinpath(name).read_text(encoding="utf-8"))


def _parameter(annotation: Any, meta: dict[str, Any]) -> dict[str, Any]:
    """The schema of one declared parameter (youbot_core.declared_params.param): type, range, choices, length."""
    text = str(annotation)
    out: dict[str, Any] = {"description": meta["doc"]}
    number: dict[str, Any] = {}
    for key, word in (("gt", "exclusiveMinimum"), ("ge", "minimum"), ("lt", "exclusiveMaximum"), ("le", "maximum")):
        if meta.get(key) is not None:
            number[word] = meta[key]
    if text in ("bool", "<class 'bool'>"):
        out["type"] = "boolean"
    elif text in ("str", "<class 'str'>"):
        out["type"] = "string"
        if meta.get("choices") is not None:
            out["enum"] = list(meta["choices"])
    elif text in ("int", "<class 'int'>"):
        out.update(type="integer", **number)
    elif text in ("float", "<class 'float'>"):
        out.update(type="number", **number)
    elif text.startswith("tuple") or text == "<class 'tuple'>":
        out.update(type="array", items={"type": "number", **number})
        if meta.get("length") is not None:
            out.update(minItems=meta["length"], maxItems=meta["length"])
    else:
        raise TypeError(f"no JSON Schema for a parameter of type {annotation!r}")
    return out


def task_config_schema(
    groups: Mapping[str, type] | None = None, *, schema_id: str = TASK_CONFIG, config: str = "SimConfig"
) -> dict[str, Any]:
    """The schema of ``/task/config``: one JSON object of every declared parameter of the groups (default the
    robot's, ``youbot_core.sim_config.GROUPS``; a layer passes its config's) by its flat name,
    ``"control.kp": 2.0``; all of them, nothing else. ``config``: the class that writes and reads it.

    >>> s = task_config_schema()
    >>> s["properties"]["control.kp"]["type"], s["properties"]["task.initial_config"]["minItems"]
    ('number', 8)
    """
    from youbot_core.declared_params import fields_of
    from youbot_core.sim_config import GROUPS
    from youbot_ros import topics

    task_topic = topics.spec(topics.TASK_CONFIG).path
    groups = GROUPS if groups is None else groups
    props = {
        f"{group}.{name}": _parameter(annotation, dict(fld.metadata))
        for group, cls in groups.items()
        for name, (annotation, fld) in fields_of(cls).items()
    }
    return {
        "$schema": DIALECT,
        "$id": schema_id,
        "title": task_topic,
        "description": f"std_msgs/String data on {task_topic} (latched, published once by plant_node): the run's "
        f"parameters as the plant runs them ({config}.to_flat), every group "
        f"({', '.join(groups)}) by flat name; SI units as each description says. "
        f"youbot-replay and youbot-analyze read it back ({config}.from_flat).",
        "type": "object",
        "properties": props,
        "required": sorted(props),
        "additionalProperties": False,
    }


def write_schema(schema: dict[str, Any], package: str = __name__) -> str:
    """Write ``schema`` as its ``$id`` (a file name) in ``package``'s directory; returns its path."""
    path = resources.files(package).joinpath(schema["$id"])
    text = json.dumps(schema, indent=2, sort_keys=False) + "\n"
    with resources.as_file(path) as p:
        p.write_text(text, encoding="utf-8")
        return str(p)


def write_task_config_schema() -> str:
    """Write ``task_config.schema.json`` beside this module from the declarations; returns its path."""
    return write_schema(task_config_schema())
