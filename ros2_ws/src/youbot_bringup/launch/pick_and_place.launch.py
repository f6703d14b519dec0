"""``ros2 launch youbot_bringup pick_and_place.launch.py``: the youBot pick-and-place graph.

The nodes, executables, remappings, launch parameters and which nodes are required all come
from ``youbot_bringup.graph``, the description ``youbot-launch`` uses too; nothing is
repeated here. Launch arguments:

- ``params_file``: ROS 2 params YAML (default: youbot_core's ``config/default.yaml``);
- ``realtime``: ``true`` makes the plant tick on a wall timer instead of in lockstep;
- ``out``: run directory; the recorder writes ``OUT/bag`` (it must not exist yet) and the
  plant ``OUT/result.json``;
- ``nodes``: start only these processes (comma-separated names of youbot_bringup.graph, the
  recorder included; default: all), for a graph split across machines as
  ``youbot-launch --nodes`` does: ``nodes:=plant_node,lift_node`` on the robot, the rest on
  the workstation. An unknown name fails the launch naming the known ones.

A workcell params file (``cell.enabled``, e.g. youbot_core's ``config/cell.yaml``) starts
``cell_node`` before the plant, as ``youbot-launch --config`` does.

When a required node exits (the plant, when the task is done) the whole launch shuts down,
which closes the bag. DDS discovery follows ``ROS_AUTOMATIC_DISCOVERY_RANGE`` of the shell.

Beside the graph it starts ``youbot_bringup.graph.description_nodes``: robot_state_publisher
with the shipped youBot URDF (``/robot_description``, ``/tf_static``, ``/tf`` from
``/joint_states``), a second one in namespace ``lift`` with the lift URDF, and a static
transform placing the lift in ``odom``, so RViz or Foxglove show the robot live. For a workcell
params file (``cell.enabled``) the lift is the cell's: its platform, at ``cell.lift_xy``.

The launch modules are imported inside the functions, so this file can be imported (and
tested) where ``launch``/``launch_ros`` are not installed.
"""

from __future__ import annotations

import os

PARAMS_FILE = "params_file"
REALTIME = "realtime"
OUT = "out"
NODES_ARG = "nodes"
#: youbot_core/config/default.yaml, installed to share/youbot_core/config/.
DEFAULT_CONFIG = ("youbot_core", "config", "default.yaml")


def _truthy(text: str) -> bool:
    value = text.strip().lower()
    if value not in ("true", "false", "1", "0"):
        raise ValueError(f"launch argument {REALTIME}:={text!r} must be true or false")
    return value in ("true", "1")


def _nodes(context) -> list:
    """The Node actions, built once the launch arguments are known."""
    from launch.actions import Shutdown
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    from youbot_bringup.graph import (LOCKSTEP, RECORDER, cmd_vel_stamped, description_nodes, graph_specs,
                                      node_parameters, select_nodes)
    from youbot_core.declared_params import read_params_file
    from youbot_bringup.graph import REALTIME as REALTIME_MODE
    from youbot_cell.config import CellSimConfig

    mode = REALTIME_MODE if _truthy(LaunchConfiguration(REALTIME).perform(context)) else LOCKSTEP
    out = os.path.abspath(LaunchConfiguration(OUT).perform(context))
    os.makedirs(out, exist_ok=True)  # the recorder needs the bag's parent directory
    params_file = LaunchConfiguration(PARAMS_FILE)
    result_file = os.path.join(out, "result.json")
    # A workcell params file (cell.enabled) adds cell_node and places the cell's lift, as youbot-launch does.
    cell = CellSimConfig.from_file(params_file.perform(context)).cell
    # link.cmd_vel_stamped in any section holds for the whole /cmd_vel link, as youbot-launch applies it.
    stamped = cmd_vel_stamped({name: {"ros__parameters": p} for name, p in
                               read_params_file(params_file.perform(context)).items()})

    def node(spec, arguments=()):
        return Node(
            package=spec.package,
            executable=spec.executable,
            name=spec.name,
            arguments=list(arguments),
            parameters=[params_file, node_parameters(spec, mode=mode, result_file=result_file, cell=cell.enabled,
                                                     graph=[s.name for s in graph_specs(cell=cell.enabled)],
                                                     stamped_cmd_vel=stamped)],
            remappings=[tuple(r) for r in spec.remappings],
            output="screen",
            # A required node ending (the plant reporting the task done, or a crash) ends the launch.
            on_exit=[Shutdown(reason=f"{spec.name} exited")] if spec.required else None,
        )

    def description(spec):
        parameters = [{"use_sim_time": mode == LOCKSTEP}]
        if spec.robot_description:
            parameters[0]["robot_description"] = spec.robot_description
        namespace = {"namespace": spec.namespace} if spec.namespace else {}
        return Node(package=spec.package, executable=spec.executable, name=spec.name, **namespace,
                    arguments=list(spec.arguments), parameters=parameters, output="screen")

    # Recorder first, as youbot-launch starts it: it must see the plant's first messages.
    names = LaunchConfiguration(NODES_ARG).perform(context)
    graph = graph_specs(cell=cell.enabled)
    chosen = select_nodes(names, graph) if names.strip() else list(graph)
    # robot_state_publisher runs beside the plant: on a split launch, on the robot's side.
    descriptions = [description(spec) for spec in description_nodes(cell)] if any(
        s.name == "plant_node" for s in chosen) else []
    return [node(spec, ["--out", os.path.join(out, "bag")] if spec == RECORDER else ()) for spec in chosen] + descriptions


def generate_launch_description():
    """The launch description: four arguments and the graph of youbot_bringup.graph."""
    from ament_index_python.packages import get_package_share_directory
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction

    package, *rest = DEFAULT_CONFIG
    default_params = os.path.join(get_package_share_directory(package), *rest)
    return LaunchDescription([
        DeclareLaunchArgument(PARAMS_FILE, default_value=default_params,
                              description="ROS 2 params YAML for every node"),
        DeclareLaunchArgument(REALTIME, default_value="false",
                              description="true: the plant ticks on a wall timer (zero-order hold); false: lockstep"),
        DeclareLaunchArgument(OUT, default_value="youbot_run",
                              description="run directory: OUT/bag (must not exist) and OUT/result.json"),
        DeclareLaunchArgument(NODES_ARG, default_value="",
                              description="comma-separated processes to start (default all): a graph split "
                                          "across machines, e.g. plant_node,lift_node on the robot"),
        OpaqueFunction(function=_nodes),
    ])
