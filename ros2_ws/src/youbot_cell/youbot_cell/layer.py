"""The workcell as a layer of the declared graph (:mod:`youbot_ros.topics`): its node and what it adds.

``cell_node`` joins the robot's measurements with the lift's scan and publishes the supervisor's
status; the robot's trajectory, controller and plant, and the lift, take that status (their
workcell variants in this package), the lift publishes its scan for the cell and its physical
truth, and the plant takes the lift's scan.
"""

from __future__ import annotations

from youbot_ros.topics import (CELL_ESTOP, CELL_MODE, CELL_RESET, CELL_STATUS, DIAGNOSTICS, JOINT_STATES,
                               LIFT_CELL_IO, LIFT_GROUND_TRUTH, ODOM, ROBOT, Graph, Layer, NodeIO, Service, spec)

_STATUS, _LIFT_IO = spec(CELL_STATUS), spec(LIFT_CELL_IO)

CELL = Layer("cell", nodes=(
    NodeIO("cell_node", publishes=(_STATUS, spec(CELL_MODE), spec(DIAGNOSTICS)),
           subscribes=(spec(JOINT_STATES), spec(ODOM), _LIFT_IO),
           services=(Service(CELL_ESTOP, "std_srvs/srv/SetBool"), Service(CELL_RESET, "std_srvs/srv/Trigger")),
           heartbeat=_STATUS),
), adds=(
    NodeIO("trajectory_node", subscribes=(_STATUS,)),
    NodeIO("controller_node", subscribes=(_STATUS,)),
    NodeIO("lift_node", publishes=(_LIFT_IO, spec(LIFT_GROUND_TRUTH)), subscribes=(_STATUS,)),
    NodeIO("plant_node", subscribes=(_STATUS, _LIFT_IO)),
))


def declared(cell: bool = False) -> Graph:
    """The declared graph: the robot's layer, and in a workcell the cell's on top.

    >>> [n.name for n in declared(cell=True).nodes][-1], "cell_node" in [n.name for n in declared().nodes]
    ('cell_node', False)
    """
    return Graph((ROBOT, CELL) if cell else (ROBOT,))
