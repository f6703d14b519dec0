"""Write a bag the way the graph records one, from a real youbot_core.simulate run.

Uses the real rosbags Writer (rosbag2 v9, MCAP storage) and real Jazzy message types
serialised with typestore.serialize_cdr. It gives the analysis tests bags in seconds, with
holes, truncations and odd configs a real run would take minutes to produce; the topics, types,
stamps and diagnostics follow the graph's interface as it was before issue 32 (the gripper a 0/1
joint, /gripper/command, a Twist /cmd_vel, the reference a JointTrajectory of r11..pz), so these
tests also hold the analysis to reading old bags (tests/youbot_bringup checks the analysis of a real run
recorded with today's interfaces against youbot-sim).
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from youbot_core.sim_config import SimConfig
from youbot_core.cube import CubeState, cube_step
from youbot_bag.legacy import GRIPPER_JOINT
from youbot_core.model import ARM_JOINT_NAMES, WHEEL_JOINT_NAMES, end_effector_pose, wrap_angle
from youbot_core.se3 import rotation_to_quaternion, planar_pose, yaw_of
from youbot_core.simulate import SimResult
from youbot_core.stamps import ns_to_stamp, seconds_to_ns
from youbot_control.controller_node import LIMITED
from youbot_ros.convert import REFERENCE_NAMES

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
JOINTS = (*ARM_JOINT_NAMES, *WHEEL_JOINT_NAMES, GRIPPER_JOINT)


def stamp(ns: int):
    sec, nanosec = ns_to_stamp(ns)
    return T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)


def header(ns: int, frame: str = ""):
    return T["std_msgs/msg/Header"](stamp=stamp(ns), frame_id=frame)


def tick_ns(k: int, kk: int) -> int:
    return round(k * 10_000_000 / kk)


def pose(Tm: np.ndarray):
    q = rotation_to_quaternion(Tm[:3, :3])
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(Tm[0, 3]), y=float(Tm[1, 3]), z=float(Tm[2, 3])),
        orientation=T["geometry_msgs/msg/Quaternion"](x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])))


def vec3(x=0.0, y=0.0, z=0.0):
    return T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def twist(w, v):
    return T["geometry_msgs/msg/Twist"](linear=vec3(*v), angular=vec3(*w))


def odometry(ns: int, q3) -> object:
    cov = np.zeros(36)
    return T["nav_msgs/msg/Odometry"](
        header=header(ns, "odom"), child_frame_id="base_footprint",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(planar_pose(q3[1], q3[2], q3[0])), covariance=cov),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist((0, 0, 0), (0, 0, 0)), covariance=cov))


def joint_state(ns: int, names, position=(), velocity=()):
    return T["sensor_msgs/msg/JointState"](header=header(ns), name=list(names),
                                          position=np.asarray(position, dtype=float),
                                          velocity=np.asarray(velocity, dtype=float), effort=np.zeros(0))


def trajectory(ns: int, rows: np.ndarray, dt: float, first: int = 0):
    pts = []
    for i, row in enumerate(rows):
        sec, nanosec = ns_to_stamp(seconds_to_ns(i * dt))
        pts.append(T["trajectory_msgs/msg/JointTrajectoryPoint"](
            positions=np.asarray(row, dtype=float), velocities=np.zeros(0), accelerations=np.zeros(0),
            effort=np.zeros(0), time_from_start=T["builtin_interfaces/msg/Duration"](sec=sec, nanosec=nanosec)))
    return T["trajectory_msgs/msg/JointTrajectory"](header=header(ns, "odom"), joint_names=list(REFERENCE_NAMES),
                                                    points=pts)


def diag(ns: int, name: str, level: int, message: str, **values):
    kv = [T["diagnostic_msgs/msg/KeyValue"](key=k, value=str(v)) for k, v in values.items()]
    st = T["diagnostic_msgs/msg/DiagnosticStatus"](level=level, name=name, message=message, hardware_id="youbot",
                                                   values=kv)
    return T["diagnostic_msgs/msg/DiagnosticArray"](header=header(ns), status=[st])


def cube_track(cfg: SimConfig, result: SimResult) -> list[np.ndarray]:
    """T_sc per tick, replaying the plant's cube model on the recorded configurations and gripper."""
    cube = CubeState(cfg.task.tsc_initial())
    poses = [cube.pose]
    tce = cfg.task.tce_grasp()
    for i in range(len(result.configs) - 1):
        cube = cube_step(cube, end_effector_pose(result.configs[i + 1]), result.gripper[i], result.gripper[i + 1],
                         tce, cfg.plant.grasp_tolerance)
        poses.append(cube.pose)
    return poses


def lift_records(n_ticks: int, dt: float, **overrides):
    """The lift node's scan per /clock tick (auto sequence), as the node runs it."""
    from lift_hydraulics.emulator import EmulatorState, scan
    from lift_hydraulics.interlock import Command, InterlockConfig
    from lift_hydraulics.lift_params import LiftParams
    from lift_hydraulics.sequence import SequenceState, next_command
    from youbot_core.declared_params import from_mapping, to_mapping

    params = from_mapping(LiftParams, {**to_mapping(LiftParams()), **overrides})
    config = InterlockConfig.from_params(params)
    emu, seq, last = EmulatorState(), SequenceState(), None
    out = []
    for k in range(n_ticks):
        t = k * dt
        seq, command = next_command(seq, t, last, params)
        emu, last = scan(replace(emu, t=t), command if command is not None else Command.NONE, False, frozenset(),
                         params, config, dt)
        out.append((last, seq.phase.value))
    return out, params


def write_sim_bag(path: Path, cfg: SimConfig, result: SimResult, *, with_config: bool = True,
                  with_result: bool = True, lift: dict | None = None, skip_topics: tuple[str, ...] = (),
                  realtime_jitter_ns: int = 0, late_controller_ticks: int = 0,
                  per_event_diagnostics: bool = False, missing_error_ticks: frozenset[int] = frozenset()) -> Path:
    """A rosbag2 directory at ``path`` recording ``result`` as the graph would.

    ``per_event_diagnostics``: joint-limit holds and speed saturations as bags before the diagnostics'
    aggregation had them (one status per tick that has one); else as ``NodeDiagnostics`` publishes
    them (a status per kind, at each change from the first on).

    ``late_controller_ticks``: the controller's first step comes at that tick (a realtime
    controller that missed the first states), so no /ee_error is recorded before it.
    ``missing_error_ticks``: ticks whose /ee_error is not recorded (a realtime controller that missed them).
    """
    k, dt = cfg.control.k, cfg.dt
    n = len(result.configs)
    rows = result.plan.rows
    cubes = cube_track(cfg, result)
    rng = np.random.default_rng(0)
    msgs: list[tuple[str, int, object]] = []  # (topic, log ns, msg)

    def add(topic, ns, msg):
        if topic not in skip_topics:
            msgs.append((topic, ns, msg))

    flat = cfg.to_flat()
    if with_config:
        add("/task/config", 0, T["std_msgs/msg/String"](data=json.dumps(flat)))
    add("/reference/plan", 0, trajectory(0, rows, dt))
    speeds = np.zeros((n, 9))
    speeds[1:] = np.diff(result.configs[:, 3:12], axis=0) / dt
    limited_before: tuple | None = None  # None: no joint_limit status yet
    clipped_before: bool | None = None
    for i in range(n):
        ns = tick_ns(i, k)
        log = ns + (int(rng.integers(0, realtime_jitter_ns)) if realtime_jitter_ns else 0)
        q = result.configs[i]
        add("/clock", ns, T["rosgraph_msgs/msg/Clock"](clock=stamp(ns)))
        add("/joint_states", log, joint_state(ns, JOINTS, [*q[3:12], result.gripper[i]], [*speeds[i], 0.0]))
        add("/ground_truth/odom", log, odometry(ns, q[:3]))
        add("/odom", log, odometry(ns, q[:3]))
        add("/cube/pose", log, T["geometry_msgs/msg/PoseStamped"](header=header(ns, "odom"), pose=pose(cubes[i])))
        if i < n - 1:
            add("/reference/current", log, trajectory(ns, rows[i:i + 2], dt))
            w, v = result.xerr[i, :3], result.xerr[i, 3:]
            if i >= late_controller_ticks and i not in missing_error_ticks:
                add("/ee_error", log, T["geometry_msgs/msg/TwistStamped"](header=header(ns, "end_effector"),
                                                                           twist=twist(w, v)))
            add("/arm/command", log, joint_state(ns, ARM_JOINT_NAMES, (), speeds[i + 1, :5]))
            add("/gripper/command", log, joint_state(ns, [GRIPPER_JOINT], [rows[i + 1, 12]]))
            add("/cmd_vel", log, twist((0, 0, 0), (0, 0, 0)))
            limited = {ARM_JOINT_NAMES[j]: LIMITED for j in np.nonzero(result.limited[i])[0]}
            ns1 = tick_ns(i + 1, k)
            count = int(result.saturated[: i + 1].sum())
            if per_event_diagnostics:
                if limited:
                    add("/diagnostics", log, diag(ns, "controller_node: controller", 0, "joint limit avoidance",
                                                  kind="joint_limit", **limited))
                if result.saturated[i]:
                    add("/diagnostics", ns1, diag(ns1, "plant_node: plant", 0, "speed saturation",
                                                  kind="speed_saturation", count=count))
                continue
            if (limited or limited_before is not None) and tuple(limited) != limited_before:
                add("/diagnostics", log, diag(ns, "controller_node: joint_limit", 0,
                                              "joint limit avoidance" if limited else "no joint limited",
                                              kind="joint_limit", **limited))
                limited_before = tuple(limited)
            clipped = bool(result.saturated[i])
            if (clipped or clipped_before is not None) and clipped != clipped_before:
                add("/diagnostics", ns1, diag(ns1, "plant_node: speed_saturation", 0,
                                              "speed saturation" if clipped else "no speed saturated",
                                              kind="speed_saturation", saturated=clipped, count=count))
                clipped_before = clipped
    if lift is not None:
        recs, _ = lift_records(n, dt, **lift)
        last: dict[str, object] = {}
        for i, (r, phase) in enumerate(recs):
            ns = tick_ns(i, k)
            # Signals and the state on change, as lift_node publishes them.
            for name, value in ((n, bool(getattr(r, n))) for n in ("y1", "yn1", "y2", "b2", "a1")):
                if last.get(name) != value:
                    add(f"/lift/{name}", ns, T["std_msgs/msg/Bool"](data=value))
                    last[name] = value
            if last.get("state") != r.state:
                add("/lift/state", ns, T["std_msgs/msg/String"](data=r.state))
                last["state"] = r.state
            add("/lift/joint_states", ns, joint_state(ns, ["lift_cylinder"], [r.position_m], [r.velocity_m_s]))
            add("/lift/pressures", ns, T["std_msgs/msg/Float64MultiArray"](
                layout=T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0),
                data=np.array([r.lift_pressure_pa, r.clamp_pressure_pa])))
            level = 2 if r.fault else (1 if r.refused else 0)
            add("/diagnostics", ns, diag(ns, "lift_node: interlock", level, r.refused or r.state, state=r.state,
                                         fault=r.fault or "", refused=r.refused or "", sequence=phase))
    if with_result:
        s = result.summary()
        res = {"ticks": n, "sim_time_s": round((n - 1) * dt, 9), "grasped": s["grasped"], "placed": s["placed"],
               "cube_final": s["cube_final"], "cube_goal_position_error_m": s["cube_goal_position_error_m"],
               "cube_goal_yaw_error_rad": s["cube_goal_yaw_error_rad"], "success": s["success"],
               "speed_saturations": s["speed_saturations"], "rejected_inputs": {}}
        add("/plant/result", tick_ns(n - 1, k), T["std_msgs/msg/String"](data=json.dumps(res)))
    msgs.sort(key=lambda m: m[1])
    types = {}
    for topic, _, msg in msgs:
        types.setdefault(topic, msg.__msgtype__)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {t: writer.add_connection(t, mt, typestore=TS) for t, mt in types.items()}
        for topic, ns, msg in msgs:
            writer.write(conns[topic], ns, TS.serialize_cdr(msg, msg.__msgtype__))
    return path
