"""The lift in a workcell is youbot_cell's CellLiftNode: the lift's node with the cell's link in its hook.

lift_hydraulics knows no cell (tests/deploy/test_layers.py): its LiftNode declares the lift's parameters only
and, given a params file that switches the cell on, refuses to start rather than run the lift as if the cell
were off. The cell's variant declares ``cell.*`` too and fills :meth:`LiftNode.cell_link`: a raise without
the supervisor's robot clear is refused with the cell's reason. The graph starts the variant under the same
node name wherever a cell graph is made (youbot-launch, the in-process graph, the launch file and
youbot-replay all take their nodes from ``graph.with_cell``).
"""

from __future__ import annotations

import pytest
import rclpy
from std_srvs.srv import Trigger

from lift_hydraulics.node import LiftNode
from youbot_bringup.graph import CELL_VARIANTS, LOCKSTEP, NODES, graph_specs, node_parameters, with_cell
from youbot_cell.cell_lift_node import CellLiftNode
from youbot_cell.config import CELL_CONFIG, CellSimConfig
from youbot_core.errors import ConfigError
from youbot_core.sim_config import shipped_config
from youbot_ros import topics
from youbot_ros.overrides import overrides_for

CELL = shipped_config(CELL_CONFIG)


def _overrides(extra: dict | None = None):
    params = node_parameters(CELL_VARIANTS["lift_node"], mode=LOCKSTEP, cell=True,
                             graph=[s.name for s in graph_specs(cell=True)])
    return overrides_for(CELL, "lift_node", {**params, **(extra or {})})


def _raise(node, executor, spin_until, ros_context) -> Trigger.Response:
    probe = rclpy.create_node("cell_lift_probe", context=ros_context)
    executor.add_node(node)
    executor.add_node(probe)
    client = probe.create_client(Trigger, topics.LIFT_RAISE)
    assert spin_until(client.service_is_ready, timeout_s=10)
    future = client.call_async(Trigger.Request())
    assert spin_until(future.done, timeout_s=10)
    return future.result()


def test_the_lifts_own_node_refuses_a_workcell_config_naming_the_layer(ros_context) -> None:
    with pytest.raises(ConfigError, match=r"^parameter 'cell.enabled' = true switches on the cell layer, which "
                                          r"lift_node does not run: start the layer's own lift_node"):
        LiftNode(context=ros_context, parameter_overrides=_overrides())


def test_the_cells_lift_declares_the_cell_and_refuses_a_raise_without_robot_clear(ros_context, executor,
                                                                                   spin_until) -> None:
    node = CellLiftNode(context=ros_context, parameter_overrides=_overrides())
    assert node.get_name() == "lift_node"
    cell = CellSimConfig.from_file(CELL).cell
    assert node.get_parameter("cell.working_height_m").value == cell.working_height_m
    assert node.get_parameter("cell.enabled").value is True
    response = _raise(node, executor, spin_until, ros_context)
    assert not response.success and response.message == "raise refused: the robot is not clear of the lift zone"


def test_the_cells_lift_with_the_cell_switched_off_is_the_lift_alone(ros_context, executor, spin_until) -> None:
    node = CellLiftNode(context=ros_context, parameter_overrides=_overrides({"cell.enabled": False}))
    response = _raise(node, executor, spin_until, ros_context)
    assert "robot is not clear" not in response.message  # the interlock's own answer, no cell link
    assert node.count_publishers(topics.LIFT_CELL_IO) == 0


def test_every_cell_graph_starts_the_cells_lift_under_the_lifts_name() -> None:
    from youbot_bringup.replay import graph_specs_of, resolve_node

    lift = CELL_VARIANTS["lift_node"]
    assert (lift.name, lift.package, lift.executable, lift.node_class) == (
        "lift_node", "youbot_cell", "cell_lift_node", "youbot_cell.cell_lift_node:CellLiftNode")
    assert lift.load_class() is CellLiftNode and not lift.required  # --no-lift still leaves it out
    for specs in (with_cell(NODES, True), graph_specs(cell=True), graph_specs_of(True)):
        assert [s for s in specs if s.name == "lift_node"] == [lift]
    for specs in (with_cell(NODES, False), graph_specs(), graph_specs_of(False)):
        assert [s.node_class for s in specs if s.name == "lift_node"] == ["lift_hydraulics.node:LiftNode"]
    # youbot-replay of a workcell's bag re-runs the cell's lift, of a robot's the lift's own (installed executables)
    assert resolve_node("lift_node", None, cell=True)[1][0].endswith("/lib/youbot_cell/cell_lift_node")
    assert resolve_node("lift_node", None, cell=False)[1][0].endswith("/lib/lift_hydraulics/lift_node")
