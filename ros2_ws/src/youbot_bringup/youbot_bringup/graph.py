"""The graph, described once: nodes, executables, parameters, remappings, what is required,
and the topics the recorder records. ``youbot-launch`` (processes or in-process) and
``launch/pick_and_place.launch.py`` (``ros2 launch``) both build the graph from here.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

from youbot_ros import topics

#: Node-specific parameters each launch mode adds on top of the params file.
LOCKSTEP = "lockstep"
REALTIME = "realtime"


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph."""

    name: str
    package: str
    executable: str
    node_class: str  #: "module:Class", for in-process runs
    required: bool = True  #: the launch fails if this node dies
    use_sim_time: bool = True
    remappings: tuple[tuple[str, str], ...] = ()
    extra_parameters: dict = field(default_factory=dict)

    def load_class(self) -> type:
        """The Node subclass (imported on demand)."""
        module, _, cls = self.node_class.partition(":")
        return getattr(importlib.import_module(module), cls)


#: Start order; they stop in reverse order, the recorder last of all.
NODES: tuple[NodeSpec, ...] = (
    NodeSpec("trajectory_node", "youbot_traj", "trajectory_node", "youbot_traj.trajectory_node:TrajectoryNode"),
    NodeSpec("odometry_node", "youbot_odom", "odometry_node", "youbot_odom.odometry_node:OdometryNode"),
    NodeSpec("controller_node", "youbot_control", "controller_node", "youbot_control.controller_node:ControllerNode"),
    NodeSpec("lift_node", "lift_hydraulics", "lift_node", "lift_hydraulics.node:LiftNode", required=False),
    # The plant owns time: it must not follow /clock itself.
    NodeSpec("plant_node", "youbot_sim", "plant_node", "youbot_sim.plant_node:PlantNode", use_sim_time=False),
)
RECORDER = NodeSpec("recorder", "youbot_bringup", "recorder", "youbot_bringup.recorder:Recorder")



@dataclass(frozen=True)
class DescriptionNode:
    """A standard node the ``ros2 launch`` file starts beside the graph on a real ROS 2 install.

    youbot-launch does not start these (robot_state_publisher and tf2_ros have no pip wheels);
    there the recorder writes the same topics into the bag when it closes (youbot_bringup.scene).
    """

    name: str
    package: str
    executable: str
    namespace: str = ""
    urdf: str = ""  #: 'youbot' or 'lift': the robot_description parameter is that shipped URDF
    arguments: tuple[str, ...] = ()


def _station_arguments() -> tuple[str, ...]:
    from youbot_description.scene import LIFT_ROOT, LIFT_STATION

    x, y, yaw = LIFT_STATION
    return ("--x", repr(x), "--y", repr(y), "--z", "0.0", "--yaw", repr(yaw),
            "--frame-id", topics.ODOM_FRAME, "--child-frame-id", LIFT_ROOT)


#: robot_state_publisher for the youBot (joint_states) and for the lift (lift/joint_states, in
#: namespace lift), and the lift station's place in odom.
DESCRIPTION_NODES: tuple[DescriptionNode, ...] = (
    DescriptionNode("robot_state_publisher", "robot_state_publisher", "robot_state_publisher", urdf="youbot"),
    DescriptionNode("robot_state_publisher", "robot_state_publisher", "robot_state_publisher", namespace="lift",
                    urdf="lift"),
    DescriptionNode("lift_station", "tf2_ros", "static_transform_publisher", arguments=_station_arguments()),
)

#: Subscribers the plant waits for on joint_states before the first tick: odometry,
#: controller and the recorder.
JOINT_STATE_SUBSCRIBERS = 3

#: (topic, type) of everything recorded, from the one registry in youbot_ros.topics.
ROBOT_TOPICS: tuple[tuple[str, str], ...] = tuple((t.path, t.msgtype) for t in topics.ROBOT_TOPICS)
LIFT_TOPICS: tuple[tuple[str, str], ...] = tuple((t.path, t.msgtype) for t in topics.LIFT_TOPICS)
RECORDED_TOPICS = ROBOT_TOPICS + LIFT_TOPICS


#: Nodes on the /joint_states link: they must agree on its QoS.
JOINT_STATE_NODES = ("plant_node", "odometry_node", "controller_node", "recorder")


def node_parameters(spec: NodeSpec, *, mode: str, result_file: str = "", recording: bool = True,
                    lossy_states: bool = False) -> dict:
    """The parameters a launch adds for ``spec`` (beyond the params file)."""
    # Realtime runs on wall time throughout: the plant stamps t_0 + k·dt on its wall timer.
    params = {"use_sim_time": spec.use_sim_time and mode == LOCKSTEP, **spec.extra_parameters}
    if spec.name == RECORDER.name:
        params["log_receive_time"] = mode == REALTIME
    if lossy_states and spec.name in JOINT_STATE_NODES:
        params["link.joint_states_best_effort"] = True
    if spec.name == "plant_node":
        params.update({
            "plant_node.realtime": mode == REALTIME,
            "plant_node.min_subscribers": JOINT_STATE_SUBSCRIBERS - (0 if recording else 1),
            "plant_node.result_file": result_file,
        })
    return params
