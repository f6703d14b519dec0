"""The JSON Schema of a workcell's ``/task/config``: the robot's groups and ``cell.*``, generated.

The cell's plant publishes :meth:`youbot_cell.config.CellSimConfig.to_flat` on ``/task/config``: the
robot's parameters (``youbot_ros``'s ``task_config.schema.json``) and the cell's group. This schema is
made by the same generator (:func:`youbot_ros.schemas.task_config_schema`) from
:data:`youbot_cell.config.GROUPS`, ships beside this module (and in ``share/youbot_cell/schemas/``), and
``python -m youbot_cell.schema`` writes it again after a parameter changes; a test keeps it equal to the
declarations.

>>> sorted(load()["properties"])[:2]
['cell.delay_ticks', 'cell.enabled']
"""

from __future__ import annotations

from typing import Any

from youbot_cell.config import GROUPS
from youbot_ros import schemas

#: The file's name, in this package.
CELL_TASK_CONFIG = "cell_task_config.schema.json"
PACKAGE = "youbot_cell"
#: Where it is in the repository, for links from the README (relative to its root).
REPO_DIR = "ros2_ws/src/youbot_cell/youbot_cell"


def cell_task_config_schema() -> dict[str, Any]:
    """The schema of a workcell's ``/task/config`` (every parameter of the robot's groups and ``cell.*``)."""
    return schemas.task_config_schema(GROUPS, schema_id=CELL_TASK_CONFIG, config="youbot_cell.config.CellSimConfig")


def load() -> dict[str, Any]:
    """The shipped schema."""
    return schemas.load(CELL_TASK_CONFIG, PACKAGE)


if __name__ == "__main__":
    print(schemas.write_schema(cell_task_config_schema(), PACKAGE))
