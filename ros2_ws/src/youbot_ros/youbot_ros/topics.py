"""The graph declared once: every topic and service with its type and QoS, and what each node publishes,
subscribes and serves.

Nodes create their handles with the relative names below, so ``--ros-args -r old:=new`` or a
namespace remaps them. :data:`ROBOT` declares the robot's and the lift's nodes; a layer on top adds
nodes and endpoints of its own (the workcell's :data:`youbot_cell.layer.CELL`, declared in that
package), and a :class:`Graph` of layers answers everything the tools derive: what the recorder
records and with which QoS, who publishes or takes a topic (the launcher's awaited publishers and
subscriber counts, the split launch's crossing endpoints, replay's inputs and outputs), which
nodes share the /joint_states link. ``tests/youbot_ros/test_endpoints.py`` starts every node and
compares its real endpoints with its declaration, both ways. The README's topic tables are
generated from it (:func:`markdown_table`) and a test keeps the two equal.

>>> JOINT_STATES, spec(JOINT_STATES).path, spec(JOINT_STATES).msgtype
('joint_states', '/joint_states', 'sensor_msgs/msg/JointState')
>>> spec("/task/config").qos
'latched'
>>> Graph((ROBOT,)).publishers_of(spec(ARM_COMMAND)), Graph((ROBOT,)).subscribers_of(spec(JOINT_STATES))
(('controller_node',), ('odometry_node', 'controller_node'))
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from youbot_ros import schemas

# --- robot -------------------------------------------------------------------------------------
CLOCK = "/clock"
JOINT_STATES = "joint_states"
GROUND_TRUTH = "ground_truth/odom"
CUBE_POSE = "cube/pose"
PLANT_RESULT = "plant/result"
TASK_CONFIG = "task/config"
ODOM = "odom"
PLAN = "reference/plan"
PATH = "reference/path"
REFERENCE = "reference/current"
ARM_COMMAND = "arm/command"
CMD_VEL = "cmd_vel"
EE_ERROR = "ee_error"
DIAGNOSTICS = "/diagnostics"
#: Before issue 32 only (no node has it now): the gripper's 0/1 command, a JointState ``gripper``; bags that
#: have it read through youbot_bag.legacy.
OLD_GRIPPER_COMMAND = "/gripper/command"

# --- lift ---------------------------------------------------------------------------------------
#: The lift's coil, contactor and switch signals, each on ``lift/<name>``, published on change, stamped with the
#: scan's t_k: a sensor_msgs/JointState of one named value (the signal's name, position 1.0 on, 0.0 off), so a
#: reader takes the stamp, never a receive time (bags before issue 32: std_msgs/Bool, youbot_bag.legacy).
LIFT_SIGNALS = ("y1", "yn1", "y2", "yn2", "pump", "b2", "a1")
_LIFT_SIGNAL_MEANING = {
    "y1": "coil Y1: raise",
    "yn1": "coil YN1: lower",
    "y2": "coil Y2: clamp",
    "yn2": "coil YN2: release",
    "pump": "pump contactor",
    "b2": "pressure switch B2: clamp pressure made",
    "a1": "limit switch A1: at home",
}
LIFT_SIGNAL_TOPICS = {name: f"lift/{name}" for name in LIFT_SIGNALS}
LIFT_STATE = "lift/state"
LIFT_JOINT_STATES = "lift/joint_states"
LIFT_PRESSURES = "lift/pressures"
#: lift/pressures' named values (Pa): the main cylinder's, the clamp circuit's and the pump line's.
LIFT_PRESSURE_NAMES = ("lift_pa", "clamp_pa", "line_pa")

# --- the workcell (cell.enabled) ----------------------------------------------------------------
#: The supervisor's outputs each tick (cell_node): a stamped vector of named values, carried as a
#: sensor_msgs/JointState whose ``name`` lists these fields and ``position`` holds their values
#: (booleans 0/1; ``mode``: the index in youbot_cell.supervisor.Mode; ``clearance_m`` in m).
CELL_STATUS = "cell/status"
CELL_STATUS_FIELDS = (
    "permit",
    "robot_clear",
    "robot_hold",
    "robot_inside",
    "clearance_m",
    "lift_ready",
    "work_done",
    "estop",
    "reset",
    "mode",
)
CELL_MODE = "cell/mode"
#: The lift's signals for the cell, every scan (lift_node in a cell), the same way: X1 (m), B2, a
#: latched fault, its E-stop, whether it asks to move, whether its sequence is over, and the
#: platform's position after the scan (m of stroke: the plant rests the cube on it).
LIFT_CELL_IO = "lift/cell_io"
LIFT_CELL_IO_FIELDS = ("x1_m", "b2", "fault", "estop", "wants_motion", "sequence_over", "platform_m")
#: The lift's physical truth every scan in a cell, for the recorder only (as the robot's
#: ground_truth/odom): the platform's position (m of stroke) and velocity (m/s), whether the clamps
#: physically hold, the coils, and the interlock's mode (its index in lift_hydraulics.interlock.Mode);
#: no node acts on it. The analysis checks the cross-interlocks on it.
LIFT_GROUND_TRUTH = "lift/ground_truth"
LIFT_GROUND_TRUTH_FIELDS = ("position_m", "velocity_m_s", "clamped", "y1", "yn1", "y2", "yn2", "mode")

# --- services ---------------------------------------------------------------------------------
PLANT_START = "plant/start"
LIFT_CLAMP = "lift/clamp"
LIFT_RAISE = "lift/raise"
LIFT_LOWER = "lift/lower"
LIFT_STOP = "lift/stop"
LIFT_RESET = "lift/reset"
LIFT_ESTOP = "lift/estop"
LIFT_FAULT = "lift/fault"
CELL_ESTOP = "cell/estop"
CELL_RESET = "cell/reset"

#: Frames (REP-105): odom -> base_footprint is the odometry's estimate (/odom, and /tf from it); the plant's
#: truth has its own frames, world -> base_footprint_truth (/ground_truth/odom). world -> odom is the identity
#: (the odometry starts at the true initial pose), on /tf_static.
ODOM_FRAME = "odom"
BASE_FRAME = "base_footprint"
WORLD_FRAME = "world"
TRUTH_FRAME = "base_footprint_truth"

#: QoS kinds, profiles in :mod:`youbot_ros.qos`: per-tick streams, and latched (published once
#: or on change, kept for every later subscriber). VOLATILE is /tf's, as tf2 broadcasts it
#: (reliable, volatile, depth 100); only the scene uses it. LINK is the /joint_states link's: a
#: stream, or best effort on a lossy link (``link.joint_states_best_effort``, which every node on it
#: must share). KEEP_ALL: reliable with an unbounded history (the lift's clock, which it must scan
#: tick by tick).
STREAM, LATCHED, VOLATILE, LINK, KEEP_ALL = "stream", "latched", "volatile", "link", "keep_all"

#: The reference's rows (/reference/plan, /reference/current) are no joints: a JointTrajectory whose 13
#: ``joint_names`` (youbot_ros.convert.REFERENCE_NAMES) name the capstone's row. No standard message carries
#: them without a loss: nav_msgs/Path has no place for the gripper, a quaternion does not give the rows'
#: rotation back bit for bit (the batch and the graph share them exactly), and moveit_msgs/RobotTrajectory (a
#: MultiDOFJointTrajectory and the fingers' JointTrajectory) is MoveIt's, no dependency of ours.
REFERENCE_LAYOUT = (
    "not joints: each point's positions are the capstone's row, T_se (the end effector in odom, "
    "frame_id) as r11 r12 r13 r21 r22 r23 r31 r32 r33 (rotation, row-major) and px py pz (m), "
    "then gripper (0 open, 1 closed)"
)


@dataclass(frozen=True)
class Topic:
    """One topic of the graph: its default (relative) name, type and QoS kind."""

    name: str
    msgtype: str  #: 'pkg/msg/Type'
    qos: str  #: one of the kinds above
    what: str = ""
    #: The plain type old consumers take instead, with ``link.cmd_vel_stamped: false`` ('' : none).
    unstamped: str = ""
    #: A std_msgs/String carrying JSON: its JSON Schema's file in :mod:`youbot_ros.schemas` ('' : none).
    schema: str = ""

    def type_on(self, stamped: bool = True) -> str:
        """Its type on a graph whose links are stamped (``link.cmd_vel_stamped``, the default) or not.

        >>> spec(CMD_VEL).type_on(True), spec(CMD_VEL).type_on(False), spec(ODOM).type_on(False)
        ('geometry_msgs/msg/TwistStamped', 'geometry_msgs/msg/Twist', 'nav_msgs/msg/Odometry')
        """
        return self.unstamped if self.unstamped and not stamped else self.msgtype

    @property
    def path(self) -> str:
        """The absolute name without remapping or namespace, as recorded: '/joint_states'."""
        return self.name if self.name.startswith("/") else "/" + self.name

    @property
    def type_name(self) -> str:
        """'sensor_msgs/JointState', as written in docs."""
        pkg, _, name = self.msgtype.split("/")
        return f"{pkg}/{name}"


ROBOT_TOPICS: tuple[Topic, ...] = (
    Topic(CLOCK, "rosgraph_msgs/msg/Clock", STREAM),
    Topic(JOINT_STATES, "sensor_msgs/msg/JointState", LINK),
    Topic(GROUND_TRUTH, "nav_msgs/msg/Odometry", STREAM, "the true chassis pose, world -> base_footprint_truth"),
    Topic(CUBE_POSE, "geometry_msgs/msg/PoseStamped", STREAM),
    Topic(PLANT_RESULT, "std_msgs/msg/String", LATCHED, "JSON verdict", schema=schemas.PLANT_RESULT),
    Topic(TASK_CONFIG, "std_msgs/msg/String", LATCHED, "JSON of the parameters", schema=schemas.TASK_CONFIG),
    Topic(
        ODOM,
        "nav_msgs/msg/Odometry",
        STREAM,
        "odom -> base_footprint, body twist; covariance grows with distance, turn and slip",
    ),
    Topic(PLAN, "trajectory_msgs/msg/JointTrajectory", LATCHED, f"every row, point i at i·Δt; {REFERENCE_LAYOUT}"),
    Topic(PATH, "nav_msgs/msg/Path", LATCHED),
    Topic(
        REFERENCE,
        "trajectory_msgs/msg/JointTrajectory",
        STREAM,
        f"rows k, k+1 at time_from_start 0, Δt, stamped t_k; {REFERENCE_LAYOUT}",
    ),
    Topic(
        ARM_COMMAND,
        "sensor_msgs/msg/JointState",
        STREAM,
        "arm_joint_1..5 velocity rad/s, gripper_finger_joint_l/r position m; NaN where not commanded",
    ),
    Topic(
        CMD_VEL,
        "geometry_msgs/msg/TwistStamped",
        STREAM,
        "F·u in base_footprint; link.cmd_vel_stamped false: Twist",
        unstamped="geometry_msgs/msg/Twist",
    ),
    Topic(EE_ERROR, "geometry_msgs/msg/TwistStamped", STREAM, "X_err"),
    Topic(
        DIAGNOSTICS,
        "diagnostic_msgs/msg/DiagnosticArray",
        STREAM,
        "a node's statuses together, one per kind, its health OK included; on change and at 1 Hz",
    ),
)
#: The lift's signals and state are published on change. They use the stream kind, not latched: both are
#: transient-local (a late subscriber gets the current value, the last of the history), but with depth 1 a
#: reader that falls one message behind loses the older change, and the recorder must record every change.
LIFT_TOPICS: tuple[Topic, ...] = (
    *(
        Topic(t, "sensor_msgs/msg/JointState", STREAM, f"{_LIFT_SIGNAL_MEANING[n]}: name {n}, position 1/0; on change")
        for n, t in LIFT_SIGNAL_TOPICS.items()
    ),
    Topic(
        LIFT_STATE,
        "sensor_msgs/msg/JointState",
        STREAM,
        "interlock mode: name the mode, position its index in lift/ground_truth's numbering; on change",
    ),
    Topic(
        LIFT_JOINT_STATES,
        "sensor_msgs/msg/JointState",
        STREAM,
        "lift_cylinder, lift_clamp: m, m/s, N; 10 Hz while changing, 1 Hz idle",
    ),
    Topic(
        LIFT_PRESSURES,
        "sensor_msgs/msg/JointState",
        STREAM,
        "names lift_pa, clamp_pa, line_pa: position Pa; with joint_states",
    ),
)
#: Only in a workcell: per tick, the supervisor's outputs and the lift's inputs to it.
CELL_TOPICS: tuple[Topic, ...] = (
    Topic(CELL_STATUS, "sensor_msgs/msg/JointState", STREAM, "permit, robot clear, robot hold, …: named values"),
    Topic(CELL_MODE, "std_msgs/msg/String", STREAM, "supervisor mode; on change"),
    Topic(LIFT_CELL_IO, "sensor_msgs/msg/JointState", STREAM, "X1, B2, fault, E-stop, motion request, …: named values"),
    Topic(
        LIFT_GROUND_TRUTH,
        "sensor_msgs/msg/JointState",
        STREAM,
        "platform, clamps and coils, the physical truth: named values",
    ),
)
#: The graph's topics in every run; a workcell adds :data:`CELL_TOPICS`.
TOPICS: tuple[Topic, ...] = ROBOT_TOPICS + LIFT_TOPICS

# --- the scene ----------------------------------------------------------------------------------
#: Not subscribed by the recorder: it writes them into the bag when it closes, from the recorded
#: joint states, odometry and cube pose (youbot_bag.scene), and serves them live with --foxglove
#: (youbot_bag.live). On a Jazzy install the launch file's robot_state_publisher nodes publish the
#: descriptions and the joints' transforms live. The lift's parameters (``lift/config``) the recorder
#: writes at the start, from the run's params file.
ROBOT_DESCRIPTION = "robot_description"
LIFT_DESCRIPTION = "lift/robot_description"
TF = "/tf"
TF_STATIC = "/tf_static"
SCENE_MARKERS = "scene/markers"
LIFT_CONFIG = "lift/config"


@dataclass(frozen=True)
class SceneTopic(Topic):
    """A topic of the scene (not of a graph node): who writes it, and who reads it."""

    writer: str = ""
    readers: str = "Foxglove, RViz"


SCENE_TOPICS: tuple[SceneTopic, ...] = (
    SceneTopic(
        LIFT_CONFIG,
        "std_msgs/msg/String",
        LATCHED,
        "JSON of the lift's parameters as it ran",
        writer="recorder at start, from the run's lift_node parameters",
    ),
    SceneTopic(
        ROBOT_DESCRIPTION,
        "std_msgs/msg/String",
        LATCHED,
        "the youBot URDF",
        writer="recorder at close; robot_state_publisher",
    ),
    SceneTopic(
        LIFT_DESCRIPTION,
        "std_msgs/msg/String",
        LATCHED,
        "the lift URDF as the run configured it; in a cell, the cell's lift",
        writer="recorder at close; robot_state_publisher (lift)",
    ),
    SceneTopic(
        TF_STATIC,
        "tf2_msgs/msg/TFMessage",
        LATCHED,
        "fixed joints, world -> odom, odom -> lift_base; one message",
        writer="recorder at close; robot_state_publisher",
    ),
    SceneTopic(
        TF,
        "tf2_msgs/msg/TFMessage",
        VOLATILE,
        "per tick: odom -> base_footprint (/odom), world -> base_footprint_truth, every moving joint, odom -> cube; "
        "the lift's joints",
        writer="recorder at close; robot_state_publisher",
    ),
    SceneTopic(
        SCENE_MARKERS,
        "visualization_msgs/msg/MarkerArray",
        LATCHED,
        "the cube, its start and goal, the lift's workpiece; in a cell, the lift zone",
        writer="recorder at close",
    ),
)


@dataclass(frozen=True)
class Service:
    """A service of the graph: its default (relative) name and type."""

    name: str
    srvtype: str  #: 'pkg/srv/Type'

    @property
    def path(self) -> str:
        return self.name if self.name.startswith("/") else "/" + self.name


def spec(name: str) -> Topic:
    """The registry entry of a topic, by relative or absolute name."""
    path = name if name.startswith("/") else "/" + name
    for topic in TOPICS + CELL_TOPICS + SCENE_TOPICS:
        if topic.path == path:
            return topic
    raise KeyError(f"no topic {name!r} in the graph's registry")


def _topics(*names: str) -> tuple[Topic, ...]:
    return tuple(spec(n) for n in names)


# --- who publishes, subscribes and serves what ----------------------------------------------------------


@dataclass(frozen=True)
class NodeIO:
    """One node's endpoints: the topics it publishes and subscribes, its services.

    ``sim_time``: the node follows ``/clock`` through rclpy's time source when it runs on sim time (the
    lockstep graph), which subscribes to it. ``heartbeat``: a topic it publishes every tick (a split
    launch calls the node silent when it goes quiet; None: not watched). ``qos``: the QoS kind of an
    endpoint whose kind is not its topic's (by topic path). A layer's entry for a node below it carries
    only what the layer adds (:meth:`plus`).
    """

    name: str
    publishes: tuple[Topic, ...] = ()
    subscribes: tuple[Topic, ...] = ()
    services: tuple[Service, ...] = ()
    sim_time: bool = True
    heartbeat: Topic | None = None
    qos: tuple[tuple[str, str], ...] = ()

    def qos_of(self, topic: Topic) -> str:
        """The QoS kind of this node's endpoint on ``topic``."""
        return dict(self.qos).get(topic.path, topic.qos)

    def plus(self, more: NodeIO) -> NodeIO:
        """This node with a layer's additions ``more`` (same name)."""
        if more.name != self.name:
            raise ValueError(f"{more.name}'s additions cannot extend {self.name}")
        return replace(
            self,
            publishes=self.publishes + more.publishes,
            subscribes=self.subscribes + more.subscribes,
            services=self.services + more.services,
            qos=self.qos + more.qos,
        )

    def inputs(self, *, sim_time: bool) -> tuple[Topic, ...]:
        """What it takes from other nodes: its subscriptions, and /clock when it runs on sim time."""
        clock = spec(CLOCK)
        return (
            (clock, *self.subscribes)
            if sim_time and self.sim_time and clock not in self.subscribes
            else self.subscribes
        )


@dataclass(frozen=True)
class Layer:
    """Nodes of their own, and what they add to nodes of the layers below (by node name)."""

    name: str
    nodes: tuple[NodeIO, ...] = ()
    adds: tuple[NodeIO, ...] = ()


_LIFT_SERVICES = (
    Service(LIFT_CLAMP, "std_srvs/srv/SetBool"),
    Service(LIFT_RAISE, "std_srvs/srv/Trigger"),
    Service(LIFT_LOWER, "std_srvs/srv/Trigger"),
    Service(LIFT_STOP, "std_srvs/srv/Trigger"),
    Service(LIFT_RESET, "std_srvs/srv/Trigger"),
    Service(LIFT_ESTOP, "std_srvs/srv/SetBool"),
    Service(LIFT_FAULT, "std_srvs/srv/SetBool"),
)

#: The robot's graph: its nodes in start order (the plant, which owns /clock, last) and the lift.
ROBOT = Layer(
    "robot",
    nodes=(
        NodeIO(
            "trajectory_node",
            publishes=_topics(PLAN, PATH, REFERENCE, DIAGNOSTICS),
            subscribes=_topics(CLOCK),
            heartbeat=spec(REFERENCE),
        ),
        NodeIO(
            "odometry_node",
            publishes=_topics(ODOM, DIAGNOSTICS),
            subscribes=_topics(JOINT_STATES),
            heartbeat=spec(ODOM),
        ),
        NodeIO(
            "controller_node",
            publishes=_topics(ARM_COMMAND, CMD_VEL, EE_ERROR, DIAGNOSTICS),
            subscribes=_topics(JOINT_STATES, ODOM, REFERENCE),
            heartbeat=spec(ARM_COMMAND),
        ),
        # No heartbeat: the lift publishes on change (its state, signals; joint states at 1 Hz when idle), so a
        # quiet lift is no silence. Its side's plant /clock speaks for it. It scans on /clock (scan_source: clock).
        NodeIO(
            "lift_node",
            publishes=(
                *_topics(*LIFT_SIGNAL_TOPICS.values()),
                *_topics(LIFT_STATE, LIFT_JOINT_STATES, LIFT_PRESSURES, DIAGNOSTICS),
            ),
            subscribes=_topics(CLOCK),
            services=_LIFT_SERVICES,
            qos=((spec(CLOCK).path, KEEP_ALL),),
        ),
        # The plant owns time: it does not follow /clock itself.
        NodeIO(
            "plant_node",
            publishes=_topics(CLOCK, JOINT_STATES, GROUND_TRUTH, CUBE_POSE, PLANT_RESULT, TASK_CONFIG, DIAGNOSTICS),
            subscribes=_topics(PLAN, ARM_COMMAND, CMD_VEL),
            services=(Service(PLANT_START, "std_srvs/srv/Trigger"),),
            sim_time=False,
            heartbeat=spec(CLOCK),
        ),
    ),
)

#: Every topic a graph node may publish, in the order the recorder records them.
GRAPH_TOPICS: tuple[Topic, ...] = TOPICS + CELL_TOPICS


@dataclass(frozen=True)
class Graph:
    """A graph of layers (the robot's first): its nodes with every layer's additions, and what follows
    from them."""

    layers: tuple[Layer, ...]

    @property
    def nodes(self) -> tuple[NodeIO, ...]:
        """Every node in start order, each with the endpoints the layers above add to it."""
        found: dict[str, NodeIO] = {}
        for layer in self.layers:
            for node in layer.nodes:
                found[node.name] = node
            for more in layer.adds:
                if more.name not in found:
                    raise ValueError(f"layer {layer.name!r} adds to {more.name}, which no layer below has")
                found[more.name] = found[more.name].plus(more)
        return tuple(found.values())

    def node(self, name: str) -> NodeIO:
        for n in self.nodes:
            if n.name == name:
                return n
        raise KeyError(f"no node {name!r} in the graph; its nodes are {', '.join(n.name for n in self.nodes)}")

    def publishers_of(self, topic: Topic) -> tuple[str, ...]:
        return tuple(n.name for n in self.nodes if topic in n.publishes)

    def subscribers_of(self, topic: Topic) -> tuple[str, ...]:
        """The nodes that subscribe to ``topic`` explicitly (not through use_sim_time's /clock)."""
        return tuple(n.name for n in self.nodes if topic in n.subscribes)

    def published(self, names: Sequence[str] | None = None) -> tuple[Topic, ...]:
        """Every topic some node (of ``names``, default all) publishes, in :data:`GRAPH_TOPICS` order: what the
        recorder records."""
        nodes = [n for n in self.nodes if names is None or n.name in names]
        return tuple(t for t in GRAPH_TOPICS if any(t in n.publishes for n in nodes))

    def on_link(self, topic: Topic) -> tuple[str, ...]:
        """The nodes with an endpoint on ``topic`` (for /joint_states: the nodes that must share its QoS)."""
        return tuple(n.name for n in self.nodes if topic in n.publishes or topic in n.subscribes)

    @property
    def services(self) -> tuple[Service, ...]:
        return tuple(s for n in self.nodes for s in n.services)


def markdown_table(graph: Graph, topics: tuple[Topic, ...] = TOPICS, *, recorded: bool = True) -> str:
    """A README topic table, generated from the declarations: who publishes and who subscribes (with the
    recorder, which records every topic a node publishes)."""
    lines = ["| topic | type | QoS | publisher | subscribers |", "|---|---|---|---|---|"]
    for t in topics:
        what = "; ".join(
            [
                *([t.what] if t.what else []),
                *([f"schema [`{t.schema}`]({schemas.REPO_DIR}/{t.schema})"] if t.schema else []),
            ]
        )
        what = f" ({what})" if what else ""
        if isinstance(t, SceneTopic):
            pub, subs = t.writer, t.readers
        else:
            pub = ", ".join(n.removesuffix("_node") for n in graph.publishers_of(t))
            readers = [n.removesuffix("_node") for n in graph.subscribers_of(t)]
            if t.path == CLOCK:
                readers.insert(0, "all nodes (use_sim_time)")
            subs = ", ".join([*readers, *(["recorder"] if recorded else [])])
        lines.append(f"| `{t.path}` | {t.type_name}{what} | {t.qos} | {pub} | {subs} |")
    return "\n".join(lines)
