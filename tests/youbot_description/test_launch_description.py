"""On a real Jazzy install the launch file starts robot_state_publisher with the shipped URDFs,
and for a workcell's params file with the cell's lift where the cell puts it.

The launch description is built against tests/deploy's stand-ins for launch/launch_ros (they
are not installable here), on a real ament index holding youbot_core's config.
"""

from __future__ import annotations

import pytest

from youbot_bringup.graph import NODES, description_nodes
from youbot_cell.config import CellSimConfig
from youbot_description import scene
from youbot_description.urdf import parse_urdf

from tests.youbot_cell.cellgraph import cell_params
from tests.deploy.test_launch_file import ament_index, launch  # noqa: F401 - ament_index is a fixture

from .test_cell_scene import boxes


def description_actions(tmp_path, monkeypatch, realtime: str = "false", **arguments: str) -> list:
    _, _, actions = launch(monkeypatch, {"out": str(tmp_path / "run"), "realtime": realtime, **arguments})
    return actions[len(NODES) + 1:]


def station_pose(actions) -> tuple[float, float, float]:
    """(x, y, yaw) of the static transform odom -> lift_base the launch starts."""
    (station,) = [a for a in actions if a.executable == "static_transform_publisher"]
    args = dict(zip(station.arguments[::2], station.arguments[1::2]))
    assert (args["--z"], args["--frame-id"], args["--child-frame-id"]) == ("0.0", "odom", scene.LIFT_ROOT)
    return float(args["--x"]), float(args["--y"]), float(args["--yaw"])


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
    assert station_pose(description_actions(tmp_path, monkeypatch)) == scene.LIFT_STATION
    assert len(description_nodes()) == 3


@pytest.mark.parametrize("cell", [{}, {"lift_xy": [0.8, -1.4], "platform_half_size_m": 0.25, "zone_radius_m": 0.5}],
                         ids=["shipped", "moved"])
def test_a_cell_params_file_gives_the_lift_publisher_the_cells_lift_at_the_cells_place(  # noqa: F811
        tmp_path, monkeypatch, ament_index, cell):
    params = cell_params(tmp_path, cell=cell)
    expected = CellSimConfig.from_file(params).cell
    actions = description_actions(tmp_path, monkeypatch, params_file=str(params))
    youbot, lift = (a for a in actions if a.package == "robot_state_publisher")
    urdf = lift.parameters[0]["robot_description"]
    assert urdf == scene.lift_urdf_text(expected) != scene.urdf_text("lift")
    ((platform, _),) = boxes(urdf)["lift_platform"]
    assert platform[:2] == pytest.approx((2 * expected.platform_half_size_m,) * 2)
    assert youbot.parameters[0]["robot_description"] == scene.urdf_text("youbot")
    assert station_pose(actions) == (expected.lift_xy[0], expected.lift_xy[1], 0.0)
