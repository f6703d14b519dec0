"""The graph as it is launched: which executable runs each node of the declared graph
(:mod:`youbot_ros.topics`, and the workcell's layer :data:`youbot_cell.layer.CELL`), its start
order, parameters, remappings and whether it is required. Everything about topics (what the
recorder records, who publishes or takes what, which nodes share the /joint_states link, the
heartbeats) is derived from the declared graph, never written here again. ``youbot-launch``
(processes or in-process) and ``launch/pick_and_place.launch.py`` (``ros2 launch``) both build the
graph from here.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

# The recorded topics are the recorder's (derived from the declared graph); the graph's users take them from here too.
from youbot_bag.recorded import (CELL_TOPICS, JOINT_STATES_PATH, LIFT_TOPICS, RECORDED_TOPICS,  # noqa: F401
                                 ROBOT_TOPICS)
from youbot_cell.config import CellConfig
from youbot_cell.layer import CELL, declared
from youbot_core.errors import ConfigError, YoubotError
from youbot_ros import topics

#: Node-specific parameters each launch mode adds on top of the params file.
LOCKSTEP = "lockstep"
REALTIME = "realtime"


@dataclass(frozen=True)
class NodeSpec:
    """How one node of the declared graph is launched."""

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

    def io(self, cell: bool = False) -> topics.NodeIO:
        """Its endpoints in the declared graph (the recorder's: every topic the graph's nodes publish)."""
        if self.name == RECORDER.name:
            return topics.NodeIO(RECORDER.name, subscribes=declared(cell).published(), sim_time=self.use_sim_time)
        return declared(cell).node(self.name)

    def heartbeat(self, cell: bool = False) -> str | None:
        """A topic it publishes every tick (its path): when that goes quiet, the node is silent (None: not watched)."""
        beat = None if self.name == RECORDER.name else self.io(cell).heartbeat
        return None if beat is None else beat.path


#: Start order; they stop in reverse order, the recorder last of all.
NODES: tuple[NodeSpec, ...] = (
    NodeSpec("trajectory_node", "youbot_traj", "trajectory_node", "youbot_traj.trajectory_node:TrajectoryNode"),
    NodeSpec("odometry_node", "youbot_odom", "odometry_node", "youbot_odom.odometry_node:OdometryNode"),
    NodeSpec("controller_node", "youbot_control", "controller_node", "youbot_control.controller_node:ControllerNode"),
    NodeSpec("lift_node", "lift_hydraulics", "lift_node", "lift_hydraulics.node:LiftNode", required=False),
    # The plant owns time: it must not follow /clock itself.
    NodeSpec("plant_node", "youbot_sim", "plant_node", "youbot_sim.plant_node:PlantNode", use_sim_time=False),
)
RECORDER = NodeSpec("recorder", "youbot_bag", "recorder", "youbot_bag.recorder:Recorder")
#: The workcell's supervisor: only in a cell config (cell.enabled); it starts before the plant.
CELL_NODE = NodeSpec("cell_node", "youbot_cell", "cell_node", "youbot_cell.cell_node:CellNode")


def _cell_variant(spec: NodeSpec, module: str, cls: str) -> NodeSpec:
    return replace(spec, package="youbot_cell", executable=module, node_class=f"youbot_cell.{module}:{cls}")


#: In a workcell these run in place of the robot's nodes of the same name (same topics and parameters,
#: plus ``cell.*``): youbot_cell's subclasses, which fill the robot nodes' hooks with the cell's logic.
CELL_VARIANTS: dict[str, NodeSpec] = {
    spec.name: _cell_variant(spec, module, cls) for spec, module, cls in (
        (NODES[0], "cell_trajectory_node", "CellTrajectoryNode"),
        (NODES[2], "cell_controller_node", "CellControllerNode"),
        (NODES[3], "cell_lift_node", "CellLiftNode"),
        (NODES[4], "cell_plant_node", "CellPlantNode"),
    )}
#: Every node some graph starts (the robot's, the lift, and the cell's).
EVERY_NODE: tuple[NodeSpec, ...] = (*NODES, CELL_NODE, *CELL_VARIANTS.values())

if [n.name for n in NODES] != [n.name for n in topics.ROBOT.nodes] or CELL_NODE.name != CELL.nodes[0].name:
    raise RuntimeError("graph.NODES must launch exactly the declared graph's nodes (youbot_ros.topics.ROBOT, "
                       "youbot_cell.layer.CELL)")


@dataclass(frozen=True)
class DescriptionNode:
    """A standard node the ``ros2 launch`` file starts beside the graph on a real ROS 2 install.

    youbot-launch does not start these (robot_state_publisher and tf2_ros have no pip wheels);
    there the recorder writes the same topics into the bag when it closes (youbot_bag.scene).
    """

    name: str
    package: str
    executable: str
    namespace: str = ""
    robot_description: str = ""  #: its robot_description parameter (a URDF), '' for none
    arguments: tuple[str, ...] = ()


def _station_arguments(cell: CellConfig | None) -> tuple[str, ...]:
    from youbot_description.scene import LIFT_ROOT, lift_station

    x, y, yaw = lift_station(cell)
    return ("--x", repr(x), "--y", repr(y), "--z", "0.0", "--yaw", repr(yaw),
            "--frame-id", topics.ODOM_FRAME, "--child-frame-id", LIFT_ROOT)


def description_nodes(cell: CellConfig | None = None) -> tuple[DescriptionNode, ...]:
    """robot_state_publisher for the youBot (joint_states) and for the lift (lift/joint_states, in
    namespace lift), and the lift station's place in odom: the shipped lift at its station, or in a
    workcell (``cell.enabled``) the cell's lift at ``cell.lift_xy`` (youbot_description.scene)."""
    from youbot_description.scene import lift_urdf_text, urdf_text

    rsp = ("robot_state_publisher",) * 3
    return (
        DescriptionNode(*rsp, robot_description=urdf_text("youbot")),
        DescriptionNode(*rsp, namespace="lift", robot_description=lift_urdf_text(cell)),
        DescriptionNode("lift_station", "tf2_ros", "static_transform_publisher", arguments=_station_arguments(cell)),
    )


def joint_state_nodes(cell: bool = False) -> tuple[str, ...]:
    """The nodes on the /joint_states link (and the recorder): they must agree on its QoS."""
    return (*declared(cell).on_link(topics.spec(topics.JOINT_STATES)), RECORDER.name)


def awaited_publishers(graph: Sequence[str]) -> tuple[str, ...]:
    """The recorded topics that some node of ``graph`` (node names, both sides of a split) publishes,
    /joint_states aside: the recorder takes /joint_states, which the plant's start waits for, only once
    it has matched a publisher on each of these, so no topic's first ticks go unrecorded while its
    discovery lags (a bag cut short by a crash would otherwise lack them)."""
    found = declared(CELL_NODE.name in graph).published(graph)
    return tuple(t.path for t in found if t.path != JOINT_STATES_PATH)


def cmd_vel_nodes(cell: bool = False) -> tuple[str, ...]:
    """The nodes on the /cmd_vel link (and the recorder): they must agree on its type (``link.cmd_vel_stamped``)."""
    return (*declared(cell).on_link(topics.spec(topics.CMD_VEL)), RECORDER.name)


#: The parameter that makes /cmd_vel a plain Twist on every node of its link.
CMD_VEL_STAMPED = "link.cmd_vel_stamped"


def cmd_vel_stamped(doc: dict) -> bool:
    """Whether a params document (every section of it) leaves /cmd_vel stamped: ``link.cmd_vel_stamped`` set in
    any node's section holds for the whole link, since its two ends and the recorder must agree.

    >>> cmd_vel_stamped({"controller_node": {"ros__parameters": {"link": {"cmd_vel_stamped": False}}}})
    False
    >>> cmd_vel_stamped({"a": {"ros__parameters": {"link.cmd_vel_stamped": True}},
    ...                  "b": {"ros__parameters": {"link": {"cmd_vel_stamped": False}}}})
    Traceback (most recent call last):
    ...
    youbot_core.errors.ConfigError: parameter 'link.cmd_vel_stamped' is true in a's section and false in b's: the nodes on the /cmd_vel link must agree (set it once)
    """
    from youbot_core.declared_params import flatten

    found: dict[str, bool] = {}
    for section, body in (doc or {}).items():
        params = flatten((body or {}).get("ros__parameters", {}) if isinstance(body, dict) else {})
        if CMD_VEL_STAMPED in params:
            found[section] = params[CMD_VEL_STAMPED]
    if len(set(found.values())) > 1:
        yes = next(k for k, v in found.items() if v)
        no = next(k for k, v in found.items() if not v)
        raise ConfigError(f"parameter '{CMD_VEL_STAMPED}' is true in {yes}'s section and false in {no}'s: "
                          "the nodes on the /cmd_vel link must agree (set it once)")
    return all(bool(v) for v in found.values())


def node_parameters(spec: NodeSpec, *, mode: str, result_file: str = "", recording: bool = True,
                    lossy_states: bool = False, cell: bool = False, graph: Sequence[str] = (),
                    stamped_cmd_vel: bool = True) -> dict:
    """The parameters a launch adds for ``spec`` (beyond the params file); ``graph``: the names of
    every node of the run (both sides of a split), for the recorder's :func:`awaited_publishers`;
    ``stamped_cmd_vel`` false (:func:`cmd_vel_stamped` of the params file): a plain Twist /cmd_vel on every
    node of its link."""
    # Realtime runs on wall time throughout: the plant stamps t_0 + k·dt on its wall timer.
    params = {"use_sim_time": spec.use_sim_time and mode == LOCKSTEP, **spec.extra_parameters}
    if spec.name == RECORDER.name:
        params["log_receive_time"] = mode == REALTIME
        params["await_publishers"] = ",".join(awaited_publishers(graph))
    if lossy_states and spec.name in joint_state_nodes(cell):
        params["link.joint_states_best_effort"] = True
    if not stamped_cmd_vel and spec.name in cmd_vel_nodes(cell):
        params[CMD_VEL_STAMPED] = False
    if spec.name == "plant_node":
        states = topics.spec(topics.JOINT_STATES)
        params.update({
            "plant_node.realtime": mode == REALTIME,
            "plant_node.min_subscribers": len(declared(cell).subscribers_of(states)) + (1 if recording else 0),
            "plant_node.result_file": result_file,
        })
    return params


# --- a graph split across hosts ---------------------------------------------------------------

class NodeSelectionError(YoubotError):
    """A node list names a node the graph does not have (or has left out)."""


def graph_specs(*, lift: bool = True, record: bool = True, cell: bool = False) -> tuple[NodeSpec, ...]:
    """Every process of the graph in start order, the recorder first: what a whole launch starts
    (a workcell adds ``cell_node`` before the plant, and needs the lift)."""
    if cell and not lift:
        raise NodeSelectionError("a workcell (cell.enabled) needs the lift node: drop --no-lift, or the cell")
    return (*((RECORDER,) if record else ()), *(n for n in with_cell(NODES, cell) if lift or n.name != "lift_node"))


def with_cell(nodes: Sequence[NodeSpec], cell: bool) -> tuple[NodeSpec, ...]:
    """``nodes`` as a workcell runs them when ``cell``: the cell's variants in place of the robot's nodes,
    and ``cell_node`` before the plant."""
    if not cell:
        return tuple(nodes)
    cellular = [CELL_VARIANTS.get(n.name, n) for n in nodes]
    out = [n for n in cellular if n.name != "plant_node"]
    return (*out, CELL_NODE, *(n for n in cellular if n.name == "plant_node"))


def select_nodes(names: str, graph: Sequence[NodeSpec]) -> list[NodeSpec]:
    """The nodes of ``graph`` named in the comma-separated ``names``, in the graph's start order.

    >>> [s.name for s in select_nodes("plant_node, lift_node", graph_specs())]
    ['lift_node', 'plant_node']
    >>> select_nodes("plant,lift_node", graph_specs())
    Traceback (most recent call last):
    ...
    youbot_bringup.graph.NodeSelectionError: unknown node 'plant'; the graph's nodes are recorder, trajectory_node, odometry_node, controller_node, lift_node, plant_node
    """
    wanted = [n.strip() for n in names.split(",") if n.strip()]
    known = [s.name for s in graph]
    everything = [s.name for s in graph_specs()]
    for name in wanted:
        if name not in known:
            why = ("unknown node" if name not in everything else "this launch leaves out node")
            raise NodeSelectionError(f"{why} {name!r}; the graph's nodes are {', '.join(known)}")
    if not wanted:
        raise NodeSelectionError(f"no node named in {names!r}; the graph's nodes are {', '.join(known)}")
    return [s for s in graph if s.name in wanted]


def inputs(spec: NodeSpec, mode: str, cell: bool = False) -> tuple[str, ...]:
    """The topics ``spec`` takes from other nodes in ``mode`` (paths): its declared subscriptions, and in
    lockstep the /clock a use_sim_time node follows; in a workcell (``cell``) the cell's additions too.

    The recorder takes every recorded topic.

    >>> inputs(NODES[1], LOCKSTEP), inputs(NODES[1], REALTIME)
    (('/clock', '/joint_states'), ('/joint_states',))
    >>> inputs(NODES[-1], LOCKSTEP, cell=True)[-2:]
    ('/cell/status', '/lift/cell_io')
    """
    sim_time = spec.use_sim_time and mode == LOCKSTEP
    return tuple(t.path for t in spec.io(cell).inputs(sim_time=sim_time))


def publishers_of(topic: str, cell: bool = False) -> tuple[str, ...]:
    """The graph nodes that publish ``topic`` (a path), from the declared graph.

    >>> publishers_of("/arm/command"), publishers_of("/diagnostics", cell=True)
    (('controller_node',), ('trajectory_node', 'odometry_node', 'controller_node', 'lift_node', 'plant_node', 'cell_node'))
    """
    return declared(cell).publishers_of(topics.spec(topic))


PUBLISHER, SUBSCRIPTION = "publisher", "subscription"


@dataclass(frozen=True)
class Endpoint:
    """A publisher or a subscription of one node on one topic."""

    node: str
    topic: str
    kind: str  #: PUBLISHER or SUBSCRIPTION

    def __str__(self) -> str:
        return f"{self.node}'s {self.topic} {self.kind}"


def crossing_endpoints(local: Sequence[NodeSpec], remote: Sequence[NodeSpec], mode: str) -> tuple[Endpoint, ...]:
    """What this side of a split needs from the other before the run can work: the remote publishers of
    every topic a local node takes, and the remote subscriptions to every topic a local node publishes.

    >>> robot = select_nodes("plant_node,lift_node", graph_specs())
    >>> workstation = [s for s in graph_specs() if s not in robot]
    >>> [str(e) for e in crossing_endpoints(robot, workstation, REALTIME)][:4]
    ["recorder's /clock subscription", "recorder's /joint_states subscription", "recorder's /ground_truth/odom subscription", "recorder's /cube/pose subscription"]
    >>> [str(e) for e in crossing_endpoints(robot, workstation, REALTIME) if e.kind == PUBLISHER]
    ["trajectory_node's /reference/plan publisher", "controller_node's /arm/command publisher", "controller_node's /cmd_vel publisher"]
    """
    here = {s.name for s in local}
    there = {s.name for s in remote}
    cell = CELL_NODE.name in here | there  # a workcell's graph: the cell's and the lift's topics cross too
    found: list[Endpoint] = []
    for spec in remote:
        found += [Endpoint(spec.name, t, SUBSCRIPTION) for t in inputs(spec, mode, cell)
                  if here & set(publishers_of(t, cell))]
    for spec in local:
        found += [Endpoint(p, t, PUBLISHER) for t in inputs(spec, mode, cell) for p in publishers_of(t, cell)
                  if p in there]
    return tuple(dict.fromkeys(found))
