"""Messages -> arrays: the run's signals per tick, aligned by header stamp.

Tick k of a run is stamped t_k = k·dt with dt = 0.01/K s (K = ``control.k``); a message
belongs to tick round(stamp/dt). Nothing here computes kinematics: poses go through
youbot_core.se3, the plan through youbot_core.trajectory.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from youbot_bag.errors import BagError
from youbot_bag import legacy
from youbot_bag.legacy import gripper_column
from youbot_cell.config import CELL, CellSimConfig
from youbot_core.sim_config import SimConfig
from youbot_core.errors import YoubotError
from youbot_core.model import ARM_JOINT_NAMES, N_ARM, WHEEL_JOINT_NAMES, continuous_heading
from youbot_core.se3 import SE3, quaternion_to_rotation, rp_to_trans, yaw_of
from youbot_core.stamps import stamp_to_ns
from youbot_core.task import CUBE_SIZE
from youbot_core.trajectory import FRAME_S, SEGMENT_NAMES, TrajectoryPlan

from youbot_description.generate import LIFT_CLAMP_JOINT
from youbot_ros import topics

from youbot_analysis.bag import Bag

# Recorded (absolute) names, from the graph's one registry.
PLAN, JOINT_STATES, GROUND_TRUTH, CUBE_POSE, EE_ERROR, DIAGNOSTICS, PLANT_RESULT, TASK_CONFIG, CLOCK = (
    topics.spec(name).path for name in (topics.PLAN, topics.JOINT_STATES, topics.GROUND_TRUTH, topics.CUBE_POSE,
                                        topics.EE_ERROR, topics.DIAGNOSTICS, topics.PLANT_RESULT, topics.TASK_CONFIG,
                                        topics.CLOCK))
LIFT_PATHS = {t.name: t.path for t in topics.LIFT_TOPICS}
#: Topics without which there is no run to analyse.
REQUIRED = (PLAN, JOINT_STATES, GROUND_TRUTH, EE_ERROR, CUBE_POSE)
#: Kinds of /diagnostics events that mean an input was refused.
REJECT_KINDS = ("bad_command", "hold", "timeout", "rejected")
#: Pose changes below this (m, or rad through the rotation matrix) are "not moving".
STILL_TOL = 1e-12
LIFT_BOOLS = topics.LIFT_SIGNALS


def stamp_ns(msg: Any) -> int:
    """Integer nanoseconds of a message's header stamp."""
    return stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)


def pose_se3(p: Any) -> SE3:
    """T of a geometry_msgs/Pose."""
    q = np.array([p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w], dtype=float)
    return rp_to_trans(quaternion_to_rotation(q), np.array([p.position.x, p.position.y, p.position.z], dtype=float))


@dataclass
class LiftSignals:
    """The lift node's topics, each as (times s, values).

    The lift publishes its signals and state on change, so a value holds from its message until
    the next one, or until ``end_s``, the run's last instant (s): the last robot state or lift
    message, whichever is later.
    """

    bools: dict[str, tuple[NDArray[np.float64], NDArray[np.bool_]]]
    states: tuple[NDArray[np.float64], list[str]]
    position: tuple[NDArray[np.float64], NDArray[np.float64]] | None
    pressures: tuple[NDArray[np.float64], NDArray[np.float64]] | None  # (n, 2): lift, clamp (Pa)
    diagnostics: list[tuple[float, dict[str, str], int]]  # (t, key-values, level)
    end_s: float
    clamp: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None  # jaw travel from open (m), if published

    def held_to_end(self, times: NDArray[np.float64], values: NDArray) -> tuple[NDArray[np.float64], NDArray]:
        """An on-change series with its last value repeated at ``end_s``, for a step plot.

        >>> lift = LiftSignals({}, (np.zeros(0), []), None, None, [], end_s=5.0)
        >>> lift.held_to_end(np.array([0.0, 2.0]), np.array([False, True]))
        (array([0., 2., 5.]), array([False,  True,  True]))
        """
        if len(times) == 0 or times[-1] >= self.end_s:
            return times, values
        return np.append(times, self.end_s), np.append(values, values[-1:], axis=0)


@dataclass
class RunSignals:
    """Everything the analysis needs, as arrays. Tick arrays are indexed by tick from 0."""

    cfg: CellSimConfig
    config_source: str  # "/task/config" or a sentence saying what was assumed instead
    plan: TrajectoryPlan
    plan_note: str
    reference: NDArray[np.float64]  # (N, 13) rows of /reference/plan
    times: NDArray[np.float64]  # (M,) s of the recorded states
    scene6: NDArray[np.float64]  # (M, 13) φ, x, y, J1..J5, W1..W4, gripper
    speeds: NDArray[np.float64]  # (M, 9) applied arm and wheel speeds, rad/s
    xerr: NDArray[np.float64]  # (M−1, 6)
    limited: NDArray[np.bool_]  # (M−1, 5)
    saturated: NDArray[np.bool_]  # (M−1,)
    cube: list[SE3]  # per recorded state tick
    grasped: bool
    placed: bool
    rejected: dict[str, int]
    plant_result: dict | None
    lift: LiftSignals | None
    latency_ns: dict[str, NDArray[np.int64]] = field(default_factory=dict)
    clock_log_ns: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    cell: Any = None  #: a workcell run's youbot_analysis.cell.CellBag, else None
    lift_params: Any = None  #: the lift's parameters as it ran (the bag's /lift/config), else None: the defaults

    @property
    def dt(self) -> float:
        """Servo period (s)."""
        return self.plan.dt


def load_config(bag: Bag) -> tuple[CellSimConfig, str, bool]:
    """(config, where it came from, exact?) from /task/config, else youbot_core's defaults."""
    msgs = bag.messages(TASK_CONFIG)
    if msgs:
        try:
            return CellSimConfig.from_flat(json.loads(msgs[0].data)), TASK_CONFIG, True
        except (ValueError, YoubotError) as exc:
            return CellSimConfig(), f"{TASK_CONFIG} is unusable ({exc}); youbot_core SimConfig defaults assumed", False
    return CellSimConfig(), f"no {TASK_CONFIG} in the bag: youbot_core SimConfig defaults assumed", False


def plan_of(cfg: SimConfig) -> TrajectoryPlan:
    """The plan the trajectory node computes from a config, the robot's or a workcell's (the gated cell plan)."""
    if cfg.layer_on() == CELL:
        from youbot_analysis.cell import plan_of as cell_plan_of

        return cell_plan_of(cfg).plan
    return cfg.plan()


def segment_starts_from_rows(rows: NDArray[np.float64], dt: float) -> list[float]:
    """Segment start times (s) from the reference alone, for a bag without its config.

    The gripper column gives the close (3) and open (7) segments; a motion segment
    starts and ends at rest (both time scalings have ṡ = 0 there), so the other
    boundaries are the interior local minima of the row-to-row step in each motion
    stretch: one in segments 1–2, two in 4–6. The retreat (8) starts where the rows
    start moving again after the open segment, the lift (4) likewise after close.
    """
    step = np.linalg.norm(np.diff(rows[:, :12], axis=0), axis=1)
    grip = rows[:, 12] >= 0.5
    edges = np.nonzero(np.diff(grip.astype(int)))[0] + 1
    if len(edges) < 2:
        return [0.0]
    close, open_ = int(edges[0]), int(edges[-1])

    def moving_again(start: int) -> int:
        nz = np.nonzero(step[start:] > STILL_TOL)[0]
        return start + int(nz[0]) if len(nz) else start

    def start_shape(b: int) -> float:
        # Near a boundary row b the steps grow/shrink by a fixed ratio: s(2/n)/s(1/n) − 1 → 7
        # (quintic) or 3 (cubic) on both sides, which tells row b from its neighbours.
        if b < 2 or b + 1 >= len(step):
            return np.inf
        tiny = 1e-300
        up = np.log(max(step[b + 1], tiny) / max(step[b], tiny))
        down = np.log(max(step[b - 2], tiny) / max(step[b - 1], tiny))
        return min(abs(up - np.log(r)) + abs(down - np.log(r)) for r in (7.0, 3.0))

    def interior_minima(a: int, b: int, count: int) -> list[int]:
        m = step[a:b - 1] + step[a + 1:b]  # m[i] ~ the speed through row a+i+1
        idx = [i for i in range(1, len(m) - 1) if m[i] < m[i - 1] and m[i] <= m[i + 1]]
        best = sorted(sorted(idx, key=lambda i: m[i])[:count])
        return [min(range(a + i - 1, a + i + 4), key=start_shape) for i in best]

    lift, retreat = moving_again(close), moving_again(open_)
    ticks = [0, *interior_minima(0, close, 1), close, lift, *interior_minima(lift, open_, 2), open_, retreat]
    return [round(t * dt, 12) for t in ticks]


def reference_plan(bag: Bag, cfg: CellSimConfig, exact_cfg: bool) -> tuple[TrajectoryPlan, NDArray[np.float64], str]:
    """(plan, recorded rows, note): the config's plan if it reproduces the recorded rows, else one from the rows."""
    msg = bag.messages(PLAN)[0]
    rows = np.array([list(p.positions) for p in msg.points], dtype=float)
    if rows.ndim != 2 or rows.shape[1] != 13:
        raise BagError(f"{PLAN} must have 13 positions per point, got shape {rows.shape}")
    if len(msg.points) > 1:
        t1 = msg.points[1].time_from_start
        dt = stamp_to_ns(t1.sec, t1.nanosec) * 1e-9
        k = max(1, round(FRAME_S / dt))
        if k != cfg.control.k:
            cfg = cfg.override("control", k=k)
    try:
        plan = plan_of(cfg)
    except YoubotError as exc:
        plan, why = None, f"the config's plan fails ({exc})"
    else:
        same = plan.rows.shape == rows.shape and float(np.max(np.abs(plan.rows - rows))) <= 1e-9
        why = "" if same else "the config's plan differs from the recorded one"
    if plan is not None and not why:
        note = "segment starts from plan_trajectory on " + ("the recorded config" if exact_cfg else "the defaults")
        return plan, rows, note
    starts = segment_starts_from_rows(rows, cfg.dt)
    ends = [*starts[1:], (len(rows) - 1) * cfg.dt]
    durations = tuple(round(b - a, 12) for a, b in zip(starts, ends))
    plan = TrajectoryPlan(rows, cfg.control.k, tuple(starts), durations, ())
    return plan, rows, f"{why}: segment starts estimated from the recorded reference (gripper column, rest points)"


#: Field paths of a geometry_msgs/Pose (position, then the quaternion x y z w) and of a Twist (ω, then v).
POSE_FIELDS = ("position.x", "position.y", "position.z", "orientation.x", "orientation.y", "orientation.z",
               "orientation.w")
TWIST_FIELDS = ("angular.x", "angular.y", "angular.z", "linear.x", "linear.y", "linear.z")


def _attr(msg: Any, path: str) -> Any:
    for name in path.split("."):
        msg = getattr(msg, name)
    return msg


def scalar_table(bag: Bag, topic: str, paths: tuple[str, ...]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """(header stamps ns, (n, len(paths)) values) of every message of ``topic``.

    In bulk from the payloads when the messages share one layout (the graph's per-tick topics),
    else message by message; both give the same arrays.
    """
    cols = bag.columns(topic)
    if cols is not None and all(p in cols.numbers for p in paths):
        return bag.stamps_ns(topic), cols.stacked(*paths)
    msgs = bag.messages(topic)
    values = np.array([[_attr(m, p) for p in paths] for m in msgs], dtype=float).reshape(len(msgs), len(paths))
    return np.array([stamp_ns(m) for m in msgs], dtype=np.int64), values


def joint_table(bag: Bag) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(stamps ns, (n, 9) positions of arm+wheels, (n, 9) velocities, (n,) gripper state 0/1) by joint name
    (the gripper from the fingers, or from an old bag's ``gripper`` joint: :func:`youbot_bag.legacy.gripper_column`)."""
    names = (*ARM_JOINT_NAMES, *WHEEL_JOINT_NAMES)
    cols = bag.columns(JOINT_STATES)
    if cols is not None and {"name", "position", "velocity"} <= {*cols.strings, *cols.numbers}:
        recorded = list(cols.strings["name"])
        index = {n: i for i, n in enumerate(recorded)}
        missing = [n for n in names if n not in index]
        if missing:
            raise BagError(f"{JOINT_STATES} is missing joints {missing}")
        position, velocity = cols.numbers["position"], cols.numbers["velocity"]
        if position.shape[1] == len(recorded):
            columns = [index[n] for n in names]
            vel = velocity[:, columns] if velocity.shape[1] == len(recorded) else np.full((cols.n, len(names)), np.nan)
            grip = gripper_column(index, position)
            return bag.stamps_ns(JOINT_STATES), position[:, columns].astype(float), vel.astype(float), \
                grip.astype(float)
    msgs = bag.messages(JOINT_STATES)
    return (np.array([stamp_ns(m) for m in msgs], dtype=np.int64), *_joint_arrays(msgs))


def _joint_arrays(msgs: list[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(M, 9) positions of arm+wheels, (M, 9) velocities, (M,) gripper state, by joint name, message by message."""
    names = (*ARM_JOINT_NAMES, *WHEEL_JOINT_NAMES)
    pos, vel, grip = [], [], []
    for m in msgs:
        index = {n: i for i, n in enumerate(m.name)}
        missing = [n for n in names if n not in index]
        if missing:
            raise BagError(f"{JOINT_STATES} is missing joints {missing}")
        pos.append([m.position[index[n]] for n in names])
        vel.append([m.velocity[index[n]] for n in names] if len(m.velocity) == len(m.name) else [np.nan] * 9)
        grip.append(float(gripper_column(index, np.array([m.position], dtype=float))[0]))
    return (np.array(pos, dtype=float).reshape(-1, 9), np.array(vel, dtype=float).reshape(-1, 9),
            np.array(grip, dtype=float))


def tick_rows(stamps_ns: NDArray[np.int64], dt: float, origin_ns: int = 0) -> dict[int, int]:
    """Row of each tick, by header stamp since ``origin_ns`` (a later duplicate wins), as :func:`by_tick`.

    >>> tick_rows(np.array([0, 10_000_000, 20_000_000, 20_000_001]), 0.01)
    {0: 0, 1: 1, 2: 3}
    """
    return {round((int(s) - origin_ns) * 1e-9 / dt): i for i, s in enumerate(stamps_ns)}


def poses_se3(rows: NDArray[np.float64]) -> list[SE3]:
    """T of each (x, y, z, qx, qy, qz, qw) row."""
    return [rp_to_trans(quaternion_to_rotation(r[3:7]), r[:3]) for r in rows]


def by_tick(msgs: list[Any], dt: float, origin_ns: int = 0) -> dict[int, Any]:
    """Messages keyed by the tick of their header stamp since ``origin_ns`` (a later duplicate wins)."""
    return {round((stamp_ns(m) - origin_ns) * 1e-9 / dt): m for m in msgs}


def _diag_values(status: Any) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


#: A joint's value in a ``joint_limit`` diagnostic that marks it limited: today's word, and the older bags' one.
LIMITED_VALUES = frozenset({"limited", "held"})


def limited_joints(values: dict[str, str]) -> list[int]:
    """Indices of the arm joints a ``joint_limit`` diagnostic marks as limited (one key per joint; bags recorded
    before the word was settled say "held").

    >>> limited_joints({"kind": "joint_limit", "arm_joint_3": "limited", "arm_joint_4": "limited"})
    [2, 3]
    >>> limited_joints({"kind": "joint_limit", "arm_joint_1": "held"})
    [0]
    """
    return [i for i, name in enumerate(ARM_JOINT_NAMES) if values.get(name) in LIMITED_VALUES]


def _events(bag: Bag, dt: float, n_steps: int, origin_ns: int = 0) -> tuple[NDArray[np.bool_], NDArray[np.bool_], dict[str, int]]:
    """Per-step joint-limit holds (controller, stamped t_k), speed saturations (plant, stamped t_{k+1})
    and the rejected inputs by kind.

    A status named after its kind (``controller_node: joint_limit``) is a state: it holds from its
    stamp until the next status of that name, since the node publishes every change
    (``youbot_ros.diagnostics``). A rejection count is the highest ``count`` its status reached. A bag
    recorded before the aggregation (one status per event, named ``controller_node: controller``)
    marks the event's own tick only.
    """
    limited = np.zeros((n_steps, N_ARM), dtype=bool)
    saturated = np.zeros(n_steps, dtype=bool)
    counts: dict[tuple[str, str], int] = {}
    states: dict[tuple[str, str], list[tuple[int, list[int] | bool]]] = {}
    for msg in bag.messages(DIAGNOSTICS):
        tick = round((stamp_ns(msg) - origin_ns) * 1e-9 / dt)
        for st in msg.status:
            values = _diag_values(st)
            kind = values.get("kind", "")
            if kind == "joint_limit":
                states.setdefault((st.name, kind), []).append((tick, limited_joints(values)))
            elif kind == "speed_saturation":
                states.setdefault((st.name, kind), []).append((tick - 1, values.get("saturated", "True") == "True"))
            elif kind in REJECT_KINDS:
                counts[st.name, kind] = max(counts.get((st.name, kind), 0), int(values.get("count", "1")))
    for (name, kind), entries in states.items():
        entries.sort(key=lambda entry: entry[0])  # stable: of two at one stamp the later one wins
        is_state = name.endswith(f": {kind}")
        for i, (step, active) in enumerate(entries):
            end = (entries[i + 1][0] if i + 1 < len(entries) else n_steps) if is_state else step + 1
            lo, hi = max(step, 0), min(end, n_steps)
            if lo >= hi or not active:
                continue
            if kind == "joint_limit":
                limited[lo:hi, active] = True
            else:
                saturated[lo:hi] = True
    rejected: dict[str, int] = {}
    for (_, kind), count in counts.items():
        rejected[kind] = rejected.get(kind, 0) + count
    return limited, saturated, rejected


def grasp_and_place(cube: list[SE3], gripper: NDArray[np.float64], surface_m: float = 0.0) -> tuple[bool, bool]:
    """From the cube track: grasped = it moved while the gripper was closed; placed = after the
    gripper last opened it lies on the surface under it (centre CUBE_SIZE/2 above ``surface_m``,
    the floor or a cell's platform) and does not move in the floor plane or turn to the end (it
    may ride a platform up or down)."""
    if len(cube) < 2:
        return False, False
    poses = np.array(cube)
    moved = np.max(np.abs(np.diff(poses[:, :3, :], axis=0)), axis=(1, 2)) > STILL_TOL
    closed = gripper[1:] >= 0.5
    carried = np.nonzero(moved & closed)[0]
    if len(carried) == 0:
        return False, False
    openings = np.nonzero((gripper[:-1] >= 0.5) & (gripper[1:] < 0.5))[0] + 1
    openings = openings[openings > carried[0]]
    if len(openings) == 0:
        return True, False
    j = int(openings[-1])
    planar = np.max(np.abs(np.diff(poses[:, :3, :], axis=0)[:, [0, 1], 3]), axis=1) > STILL_TOL
    turned = np.max(np.abs(np.diff(poses[:, :3, :3], axis=0)), axis=(1, 2)) > STILL_TOL
    still_after = not np.any((planar | turned)[j:])
    on_floor = abs(poses[-1, 2, 3] - (surface_m + CUBE_SIZE / 2)) <= 1e-9 and abs(poses[-1, 2, 2] - 1.0) <= 1e-9
    return True, bool(still_after and on_floor)


def _lift(bag: Bag, origin_ns: int = 0, robot_end_s: float = 0.0) -> LiftSignals | None:
    if not any(bag.topics.get(path) for path in LIFT_PATHS.values()):
        return None

    def series(topic: str) -> tuple[NDArray[np.float64], list[Any]]:
        """(times s, messages): the messages' stamps, never their receive times (an old bag's unstamped
        lift messages: their log times, :func:`youbot_bag.legacy.lift_time_ns`)."""
        items = bag.topics.get(topic, [])
        times = [legacy.lift_time_ns(t, m) for t, m in items]
        return (np.array(times, dtype=np.int64) - origin_ns) * 1e-9, [m for _, m in items]

    bools = {}
    for name in LIFT_BOOLS:
        t, ms = series(LIFT_PATHS[topics.LIFT_SIGNAL_TOPICS[name]])
        if ms:
            bools[name] = (t, np.array([bool(legacy.lift_value(m)) for m in ms]))
    t, ms = series(LIFT_PATHS[topics.LIFT_STATE])
    states = (t, [str(legacy.lift_value(m)) for m in ms])
    t, ms = series(LIFT_PATHS[topics.LIFT_JOINT_STATES])
    position = ((np.array([stamp_ns(m) for m in ms], dtype=np.int64) - origin_ns) * 1e-9,
                np.array([m.position[0] for m in ms])) if ms else None
    with_clamp = [m for m in ms if LIFT_CLAMP_JOINT in m.name]
    clamp = ((np.array([stamp_ns(m) for m in with_clamp], dtype=np.int64) - origin_ns) * 1e-9,
             np.array([m.position[list(m.name).index(LIFT_CLAMP_JOINT)] for m in with_clamp])) if with_clamp else None
    t, ms = series(LIFT_PATHS[topics.LIFT_PRESSURES])
    pressures = (t, np.array([legacy.lift_pressures(m)[:2] for m in ms], dtype=float)) if ms else None
    diags = []
    for _, msg in bag.topics.get(DIAGNOSTICS, []):
        for st in msg.status:
            if st.name.startswith("lift_node"):
                level = st.level if isinstance(st.level, int) else int.from_bytes(bytes(st.level), "little")
                diags.append(((stamp_ns(msg) - origin_ns) * 1e-9, _diag_values(st), level))
    last = [(legacy.lift_time_ns(*bag.topics[path][-1]) - origin_ns) * 1e-9 for path in LIFT_PATHS.values()
            if bag.topics.get(path)]
    return LiftSignals(bools, states, position, pressures, diags, max([robot_end_s, *last]), clamp)


def extract(bag: Bag) -> RunSignals:
    """The run's signals; BagError if a required topic is missing."""
    bag.require(*REQUIRED)
    cfg, source, exact = load_config(bag)
    plan, reference, plan_note = reference_plan(bag, cfg, exact)
    if cfg.control.k != plan.k:
        cfg = cfg.override("control", k=plan.k)
    dt = plan.dt
    # Lockstep stamps start at 0; a realtime run stamps wall time, so ticks count from the first state.
    js_stamps, js_pos, js_vel, js_grip = joint_table(bag)
    origin = int(js_stamps.min()) if len(js_stamps) else 0
    gt_stamps, gt_rows = scalar_table(bag, GROUND_TRUTH, tuple(f"pose.pose.{f}" for f in POSE_FIELDS))
    cube_stamps, cube_rows = scalar_table(bag, CUBE_POSE, tuple(f"pose.{f}" for f in POSE_FIELDS))
    js, gt, cubes = (tick_rows(st, dt, origin) for st in (js_stamps, gt_stamps, cube_stamps))
    ticks = sorted(set(js) & set(gt) & set(cubes))
    if not ticks:
        raise BagError(f"{bag.path}: no tick has all of {JOINT_STATES}, {GROUND_TRUTH} and {CUBE_POSE}")
    err_stamps, err_rows = scalar_table(bag, EE_ERROR, tuple(f"twist.{f}" for f in TWIST_FIELDS))
    err = tick_rows(err_stamps, dt, origin)
    # A realtime controller can miss the first states (its odometry or reference came later): the
    # run starts at the first controlled tick. A truncated bag can leave holes in the states: keep the
    # leading run of consecutive state ticks from there. A controlled tick whose /ee_error is missing (a
    # realtime controller that missed a tick) is a hole in X_err, marked NaN: X_err spans the run.
    first = next((t for t in ticks if t in err), None)
    if first is None:
        raise BagError(f"{EE_ERROR} has no message at the recorded state ticks")
    ticks = ticks[ticks.index(first):]
    ticks = [t for i, t in enumerate(ticks) if t == ticks[0] + i]
    rows = [js[t] for t in ticks]
    pos, vel, grip = js_pos[rows], js_vel[rows], js_grip[rows]
    chassis = np.array([[yaw_of(T), T[0, 3], T[1, 3]] for T in poses_se3(gt_rows[[gt[t] for t in ticks]])])
    # A quaternion gives φ in (−π, π]; youbot-sim's φ runs on past ±π when the robot turns far.
    chassis[:, 0] = continuous_heading(chassis[:, 0], start=float(cfg.task.initial_robot_config()[0]))
    scene6 = np.column_stack([chassis, pos, grip])
    cube = poses_se3(cube_rows[[cubes[t] for t in ticks]])
    xerr = xerr_with_holes(err_rows.reshape(-1, 6), [err.get(t) for t in ticks[:-1]])
    if len(xerr) == 0:
        raise BagError(f"{EE_ERROR} has no message at the recorded state ticks")
    limited, saturated, rejected = _events(bag, dt, len(xerr), origin)
    cell = None
    surface = 0.0
    if cfg.cell.enabled:
        from youbot_analysis.cell import read_cell

        cell = read_cell(bag, cfg, ticks, lambda msgs, dt_: by_tick(msgs, dt_, origin))
        final = cube[-1]
        if cfg.cell.on_platform(float(final[0, 3]), float(final[1, 3])):
            surface = cfg.cell.platform_height_m(float(cell.truth[-1, 0]))
    grasped, placed = grasp_and_place(cube, grip, surface)
    results = bag.messages(PLANT_RESULT)
    plant_result = None
    if results:
        try:
            plant_result = json.loads(results[-1].data)
        except ValueError:
            plant_result = {"unparsable": results[-1].data[:200]}
    latency = {}
    for topic in bag.topics:
        stamps = bag.stamps_ns(topic) if topic != CLOCK else None  # the Clock's time is no header
        if stamps is not None:
            latency[topic] = bag.log_times_ns(topic) - stamps
    clock_log = bag.log_times_ns(CLOCK)
    return RunSignals(cfg, source, plan, plan_note, reference, np.array(ticks) * dt, scene6, vel, xerr, limited,
                      saturated, cube, grasped, placed, rejected, plant_result, _lift(bag, origin, ticks[-1] * dt), latency,
                      clock_log, cell, recorded_lift_params(bag))


def recorded_lift_params(bag: Bag) -> Any:
    """The lift's LiftParams from the bag's /lift/config (the recorder writes it from the run's lift_node
    section), or None (an older bag, or no lift): then the lift is drawn from the defaults."""
    from youbot_bag.scene import lift_params_from

    msgs = bag.messages(topics.spec(topics.LIFT_CONFIG).path)
    if not msgs:
        return None
    try:
        return lift_params_from(json.loads(msgs[-1].data))
    except ValueError:
        return None


def xerr_with_holes(rows: NDArray[np.float64], at: Sequence[int | None]) -> NDArray[np.float64]:
    """X_err per controlled step: ``rows[at[i]]``, or NaN where ``at[i]`` is None (no /ee_error at that tick).

    >>> xerr_with_holes(np.array([[1.0] * 6, [2.0] * 6]), [1, None, 0])[:, 0]
    array([ 2., nan,  1.])
    """
    out = np.full((len(at), 6), np.nan)
    known = [i for i, j in enumerate(at) if j is not None]
    out[known] = rows[[at[i] for i in known]]
    return out


def segment_labels(starts: tuple[float, ...] | list[float]) -> list[str]:
    """'1 standoff', ... for the segment starts that are known."""
    names = SEGMENT_NAMES if len(starts) == len(SEGMENT_NAMES) else [""] * len(starts)
    return [f"{i + 1} {n}".strip() for i, n in enumerate(names)]


