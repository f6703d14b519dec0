"""On a real Jazzy install the launch file starts robot_state_publisher with the shipped URDFs.

The launch description is built against tests/deploy's stand-ins for launch/launch_ros (they
are not installable here), on a real ament index holding youbot_core's config.
"""

from __future__ import annotations

import pytest

from youbot_bringup.graph import DESCRIPTION_NODES, NODES
from youbot_description import scene
from youbot_description.urdf import parse_urdf

from tests.deploy.test_launch_file import ament_index, launch  # noqa: F401 - ament_index is a fixture


def description_actions(tmp_path, monkeypatch, realtime: str = "false") -> list:
    _, _, actions = launch(monkeypatch, {"out": str(tmp_path / "run"), "realtime": realtime})
    return actions[len(NODES) + 1:]


def test_robot_state_publisher_gets_the_shipped_youbot_urdf(tmp_path, monkeypatch, ament_index):  # noqa: F811
    actions = description_actions(tmp_path, monkeypatch)
    assert [(a.package, a.executable, a.namespace) for a in actions] == [
        ("robot_state_publisher", "robot_state_publisher", ""),
        ("robot_state_publisher", "robot_state_publisher", "lift"),
        ("tf2_ros", "static_transform_publisher", ""),
    ]
    youbot, lift, _ = actions
    assert youbot.parameters[0]["robot_description"] == scene.urdf_text("youbot")
    assert lift.parameters[0]["robot_description"] == scene.urdf_text("lift")
    parse_urdf(youbot.parameters[0]["robot_description"])  # well formed, a tree


@pytest.mark.parametrize("realtime, sim_time", [("false", True), ("true", False)])
def test_description_nodes_follow_sim_time_in_lockstep_only(tmp_path, monkeypatch, ament_index, realtime,  # noqa: F811
                                                           sim_time):
    for action in description_actions(tmp_path, monkeypatch, realtime):
        assert action.parameters[0]["use_sim_time"] is sim_time, action.name


def test_the_static_transform_places_the_lift_at_its_station(tmp_path, monkeypatch, ament_index):  # noqa: F811
    (station,) = [a for a in description_actions(tmp_path, monkeypatch) if a.executable == "static_transform_publisher"]
    args = dict(zip(station.arguments[::2], station.arguments[1::2]))
    x, y, yaw = scene.LIFT_STATION
    assert (float(args["--x"]), float(args["--y"]), float(args["--yaw"])) == (x, y, yaw)
    assert (args["--frame-id"], args["--child-frame-id"]) == ("odom", scene.LIFT_ROOT)
    assert len(DESCRIPTION_NODES) == 3
