"""The JSON Schemas of /task/config and /plant/result (youbot_ros.schemas): shipped, installed, linked from the
README's topic table, equal to the declarations, and strict enough that a doctored message fails.

A real run's messages are validated in tests/youbot_bringup/test_replay_old_bags.py (it shares the short run it replays).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import pytest

from youbot_cell import schema as cell_schema
from youbot_cell.config import CELL_CONFIG, CellSimConfig
from youbot_core.sim_config import SHIPPED_CONFIGS, SimConfig, shipped_config
from youbot_ros import schemas, topics

ROOT = Path(__file__).resolve().parents[2]


def validator(name: str) -> jsonschema.Draft202012Validator:
    schema = cell_schema.load() if name == cell_schema.CELL_TASK_CONFIG else schemas.load(name)
    jsonschema.Draft202012Validator.check_schema(schema)  # the file is a valid draft 2020-12 schema
    return jsonschema.Draft202012Validator(schema)


def errors(name: str, doc: object) -> list[str]:
    return [e.message for e in validator(name).iter_errors(doc)]


def test_the_shipped_task_config_schema_is_the_declared_parameters() -> None:
    assert schemas.load(schemas.TASK_CONFIG) == schemas.task_config_schema(), \
        "regenerate: python -m youbot_ros.schemas"


def test_the_cells_task_config_schema_is_the_robots_with_the_cells_parameters() -> None:
    cell = cell_schema.load()
    assert cell == cell_schema.cell_task_config_schema(), "regenerate: python -m youbot_cell.schema"
    robot = schemas.load(schemas.TASK_CONFIG)
    assert {k: v for k, v in cell["properties"].items() if not k.startswith("cell.")} == robot["properties"]
    assert {k for k in cell["properties"] if k.startswith("cell.")} == {k for k in CellSimConfig().to_flat()
                                                                         if k.startswith("cell.")}


@pytest.mark.parametrize("config", [*SHIPPED_CONFIGS, CELL_CONFIG])
def test_every_shipped_config_as_the_plant_publishes_it_is_valid(config) -> None:
    """The robot's plant publishes SimConfig.to_flat (a cell's would not pass the robot's schema), the cell's
    plant CellSimConfig.to_flat."""
    if config == CELL_CONFIG:
        flat = CellSimConfig.from_file(shipped_config(config)).to_flat()
        assert errors(cell_schema.CELL_TASK_CONFIG, json.loads(json.dumps(flat))) == []
        assert any("cell.enabled" in e for e in errors(schemas.TASK_CONFIG, json.loads(json.dumps(flat))))
    else:
        flat = SimConfig.from_file(shipped_config(config)).to_flat()  # what run_config() publishes, as JSON
        assert errors(schemas.TASK_CONFIG, json.loads(json.dumps(flat))) == []
        assert errors(cell_schema.CELL_TASK_CONFIG, json.loads(json.dumps(flat))) != []  # no cell.* in it


def test_a_doctored_task_config_fails_naming_what_is_wrong() -> None:
    good = json.loads(json.dumps(SimConfig().to_flat()))
    assert errors(schemas.TASK_CONFIG, good) == []
    as_text = {**good, "control.kp": "2.0"}
    assert errors(schemas.TASK_CONFIG, as_text) == ["'2.0' is not of type 'number'"]
    negative = {**good, "control.kp": -1.0}
    assert errors(schemas.TASK_CONFIG, negative) == ["-1.0 is less than the minimum of 0.0"]
    short = {**good, "task.initial_config": good["task.initial_config"][:7]}
    assert len(errors(schemas.TASK_CONFIG, short)) == 1
    missing = {k: v for k, v in good.items() if k != "task.cube_goal"}
    assert errors(schemas.TASK_CONFIG, missing) == ["'task.cube_goal' is a required property"]
    unknown = {**good, "control.kp_typo": 2.0}
    assert len(errors(schemas.TASK_CONFIG, unknown)) == 1


def test_a_doctored_plant_result_fails() -> None:
    result = {"ticks": 2120, "sim_time_s": 21.19, "grasped": True, "placed": True, "cube_final": [0.0, -1.0, -1.5708],
              "cube_goal": [0.0, -1.0, -1.5708], "cube_final_height_m": 0.025, "cube_goal_height_m": 0.025,
              "cube_goal_position_error_m": 1e-6, "cube_goal_yaw_error_rad": 1e-7, "success": True,
              "speed_saturations": 0, "rejected_inputs": {}}
    assert errors(schemas.PLANT_RESULT, result) == []
    assert errors(schemas.PLANT_RESULT, {**result, "ended": "done", "safe_stop": "grasp missed"}) == []
    doctored = copy.deepcopy(result)
    doctored["success"] = "yes"
    assert errors(schemas.PLANT_RESULT, doctored) == ["'yes' is not of type 'boolean'"]
    assert errors(schemas.PLANT_RESULT, {**result, "cube_final": [0.0, -1.0]}) != []
    assert errors(schemas.PLANT_RESULT, {**result, "ended": "crashed"}) != []
    assert errors(schemas.PLANT_RESULT, {**result, "wall_time_s": 3.2}) != []  # result_file only, never published


def test_the_readme_topic_table_links_each_schema_and_the_package_installs_it() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    setup = (ROOT / "ros2_ws/src/youbot_ros/setup.py").read_text(encoding="utf-8")
    assert '"share/" + package_name + "/schemas"' in setup
    for topic in (topics.spec(topics.TASK_CONFIG), topics.spec(topics.PLANT_RESULT)):
        link = f"({schemas.REPO_DIR}/{topic.schema})"
        assert topic.schema and link in topics.markdown_table(topics.Graph((topics.ROBOT,)), (topic,))
        assert link in readme, "regenerate the README's topic table (youbot_ros.topics.markdown_table)"
        assert (ROOT / schemas.REPO_DIR / topic.schema).is_file()
