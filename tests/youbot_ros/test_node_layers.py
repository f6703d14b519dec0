"""The robot's nodes and the layers above them (the rig: tests/node_rig.py): given a workcell config they refuse."""

from __future__ import annotations

import pytest

from youbot_control.controller_node import ControllerNode
from youbot_core.sim_config import shipped_config
from youbot_ros.overrides import overrides_for
from youbot_sim.plant_node import PlantNode
from youbot_traj.trajectory_node import TrajectoryNode


@pytest.mark.parametrize("node_class", [TrajectoryNode, ControllerNode, PlantNode], ids=lambda c: c.__name__)
def test_a_robot_node_given_a_workcell_config_refuses_naming_the_layer_it_does_not_run(ros_context, node_class) -> None:
    """The robot's nodes import nothing of the workcell: given ``cell.enabled: true`` they would run as if the
    cell were off, so they refuse, and the launcher starts the cell's own nodes instead."""
    from youbot_core.errors import ConfigError

    cell = shipped_config("cell")
    name = {TrajectoryNode: "trajectory_node", ControllerNode: "controller_node", PlantNode: "plant_node"}[node_class]
    with pytest.raises(ConfigError, match=rf"^parameter 'cell.enabled' = true switches on the cell layer, which "
                                          rf"{name} does not run: start the layer's own {name}"):
        node_class(context=ros_context, parameter_overrides=overrides_for(cell, name))
