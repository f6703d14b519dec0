"""TrajectoryGenerator: the eight-segment pick-and-place reference for the end-effector.

Segments: 1 to the standoff above the cube, 2 down to the grasp, 3 close the gripper,
4 back up to the standoff, 5 to the standoff above the goal, 6 down, 7 open, 8 up.

Each segment's duration comes from its distance and rotation at a peak linear and
angular speed, rounded *up* to a whole 0.01 s so segment boundaries fall on the
animation frames for every k. The servo period is 0.01/k s, and the plan has exactly
one row per servo tick from t = 0 to t = T inclusive::

    N = round(T · k / 0.01) + 1

(modern_robotics' ScrewTrajectory spaces N points over T, so its spacing is T/(N−1),
not 0.01/k, and it truncates N with int(); this module does neither).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.declared_params import from_mapping, param
from youbot_core.errors import InputError, UnreachableError
from youbot_core.model import WRIST_Z_RANGE, reach_error, wrist_height
from youbot_core.se3 import SE3, as_se3, exp3_along, exp6_along, log3, log6, rotation_angle, se3_to_row, trans_inv

#: The animation frame (s): CoppeliaSim plays one CSV row per 0.01 s.
FRAME_S = 0.01


def servo_period(k: int) -> float:
    """The servo period (s) at ``k`` servo ticks (and reference rows) per frame.

    >>> servo_period(10)
    0.001
    """
    return FRAME_S / k


#: Peak of ds/dt·T for each time scaling: 3/2 (cubic), 15/8 (quintic).
PEAK_RATE = {"cubic": 1.5, "quintic": 1.875}
SEGMENT_NAMES = (
    "standoff",
    "grasp",
    "close",
    "lift",
    "carry",
    "place",
    "open",
    "retreat",
)
#: Gripper state (0 open, 1 closed) held during each segment.
SEGMENT_GRIPPER = (0, 0, 1, 1, 1, 1, 0, 0)
#: Shortest gripper segment (s): the youBot gripper needs 0.625 s to open or close.
MIN_GRIPPER_TIME = 0.625


@dataclass(frozen=True)
class TrajectoryOptions:
    """How the reference moves between its key poses."""

    max_linear_speed: float = param(0.3, "peak end-effector linear speed along a segment, m/s", gt=0.0)
    max_angular_speed: float = param(0.8, "peak end-effector angular speed along a segment, rad/s", gt=0.0)
    gripper_time: float = param(1.0, "duration of the close and open segments, s", ge=MIN_GRIPPER_TIME)
    min_segment_time: float = param(0.5, "shortest motion segment, s", gt=0.0)
    path: str = param("screw", "path shape: constant screw, or straight-line cartesian", choices=("screw", "cartesian"))
    scaling: str = param("quintic", "time scaling polynomial", choices=("cubic", "quintic"))


def time_scaling(tau: NDArray[np.float64] | float, scaling: str) -> NDArray[np.float64]:
    """s(τ) for normalised time τ = t/T in [0, 1]: 3τ²−2τ³ or 10τ³−15τ⁴+6τ⁵.

    Both start and end at rest (ṡ = 0); the quintic also has s̈ = 0 at both ends.

    >>> time_scaling(np.array([0.0, 0.5, 1.0]), "quintic")
    array([0. , 0.5, 1. ])
    """
    t = np.asarray(tau, dtype=float)
    if scaling == "cubic":
        return 3.0 * t**2 - 2.0 * t**3
    if scaling == "quintic":
        return 10.0 * t**3 - 15.0 * t**4 + 6.0 * t**5
    raise InputError(f"time scaling must be 'cubic' or 'quintic', got {scaling!r}")


def segment_duration(start: SE3, end: SE3, opts: TrajectoryOptions) -> float:
    """The shortest whole-frame duration (s) keeping the peak speeds within the limits.

    The rotation is the angle of R_startᵀ R_end. The distance is what the frame origin
    travels: the chord on a cartesian path; on a screw path the origin moves at the constant
    speed |v| of log(X_start⁻¹ X_end), so its path length is |v| (≥ the chord). A time
    scaling's peak speed is PEAK_RATE·distance/T.
    """
    if opts.path == "screw":
        distance = float(np.linalg.norm(log6(trans_inv(start) @ end)[3:]))
    else:
        distance = float(np.linalg.norm(end[:3, 3] - start[:3, 3]))
    angle = rotation_angle(start[:3, :3].T @ end[:3, :3])
    peak = PEAK_RATE[opts.scaling]
    needed = max(peak * distance / opts.max_linear_speed, peak * angle / opts.max_angular_speed, opts.min_segment_time)
    # Round up to whole frames; the 1e-9 keeps an exact multiple from rounding up once more.
    return round(math.ceil(needed / FRAME_S - 1e-9) * FRAME_S, 9)


def interpolate(start: SE3, end: SE3, s: NDArray[np.float64], path: str) -> NDArray[np.float64]:
    """Poses along a path at path parameters s (shape (n,)) -> (n, 4, 4).

    screw: X(s) = X_start exp(log(X_start⁻¹ X_end) s); cartesian: p linear, R(s) = R_start exp(log(R_startᵀR_end) s).
    """
    if path == "screw":
        return start @ exp6_along(log6(trans_inv(start) @ end), s)
    if path == "cartesian":
        out = np.zeros((len(s), 4, 4))
        out[:, 3, 3] = 1.0
        out[:, :3, :3] = start[:3, :3] @ exp3_along(log3(start[:3, :3].T @ end[:3, :3]), s)
        out[:, :3, 3] = start[:3, 3] + s[:, None] * (end[:3, 3] - start[:3, 3])
        return out
    raise InputError(f"path must be 'screw' or 'cartesian', got {path!r}")


@dataclass(frozen=True)
class TrajectoryPlan:
    """A reference trajectory and its timing.

    ``rows`` is (N, 13): r11..r33, px, py, pz, gripper. ``segment_starts_s`` (8) are
    the segment start times; ``duration_s`` the total, so N = round(T·k/0.01) + 1.
    """

    rows: NDArray[np.float64]
    k: int
    segment_starts_s: tuple[float, ...]
    segment_durations_s: tuple[float, ...]
    key_poses: tuple[SE3, ...]
    #: The segments' names (:data:`SEGMENT_NAMES`, or a cell's longer list).
    segment_names: tuple[str, ...] = SEGMENT_NAMES

    @property
    def dt(self) -> float:
        """Servo period (s)."""
        return servo_period(self.k)

    @property
    def duration_s(self) -> float:
        """Total duration (s)."""
        return float(sum(self.segment_durations_s))

    def segment_of_tick(self, tick: int) -> int:
        """Index 0..7 (0.. the last segment) of the segment that row ``tick`` belongs to."""
        t = tick * self.dt
        idx = int(np.searchsorted(np.asarray(self.segment_starts_s) - 1e-9 * self.dt, t, side="right")) - 1
        return min(max(idx, 0), len(self.segment_names) - 1)

    def segment_start_tick(self, name: str) -> int:
        """The row at which segment ``name`` begins."""
        return round(self.segment_starts_s[self.segment_names.index(name)] / self.dt)


def key_poses(tse_initial: SE3, tsc_initial: SE3, tsc_final: SE3, tce_grasp: SE3, tce_standoff: SE3) -> tuple[SE3, ...]:
    """The nine poses the segments run between: initial, standoff, grasp, grasp, standoff, ..."""
    standoff_a = tsc_initial @ tce_standoff
    grasp_a = tsc_initial @ tce_grasp
    standoff_b = tsc_final @ tce_standoff
    grasp_b = tsc_final @ tce_grasp
    return (tse_initial, standoff_a, grasp_a, grasp_a, standoff_a, standoff_b, grasp_b, grasp_b, standoff_b)


#: The poses a plan is made from, in TrajectoryGenerator's argument order (see :meth:`Task.poses`).
POSE_NAMES = ("tse_initial", "tsc_initial", "tsc_final", "tce_grasp", "tce_standoff")


def plan_trajectory(*poses_in: SE3, k: int = 1, options: TrajectoryOptions = TrajectoryOptions()) -> TrajectoryPlan:
    """Plan the eight segments from the five poses of :data:`POSE_NAMES`; see :func:`trajectory_generator`."""
    if len(poses_in) != len(POSE_NAMES):
        raise InputError(f"a plan takes the {len(POSE_NAMES)} poses {', '.join(POSE_NAMES)}; got {len(poses_in)}")
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise InputError(f"k must be an integer >= 1 (reference rows per 0.01 s), got {k!r}")
    k = int(k)
    poses = key_poses(*(as_se3(T, name) for T, name in zip(poses_in, POSE_NAMES, strict=True)))
    check_reach(poses)
    return plan_through(poses, SEGMENT_NAMES, SEGMENT_GRIPPER, k, options)


def check_reach(poses: Sequence[SE3]) -> None:
    """Raise UnreachableError if the arm cannot reach the grasps or standoffs of :func:`key_poses`."""
    for label, pose in (
        ("grasp at the cube's start", poses[2]),
        ("standoff at the cube's start", poses[1]),
        ("grasp at the cube's goal", poses[6]),
        ("standoff at the cube's goal", poses[5]),
    ):
        problem = reach_error(pose)
        if problem:
            raise UnreachableError(f"{label} is unreachable: {problem}")


@dataclass(frozen=True)
class ReachExcursion:
    """Where a plan's reference leaves the arm's reach: which rows (ticks), in which segments, how far."""

    rows_out: int  #: rows out of reach
    rows: int  #: rows of the plan
    first_row: int  #: the first row out of reach (its tick)
    last_row: int  #: the last one
    segments: tuple[str, ...]  #: the segments those rows belong to, in order
    extreme: str  #: "up to z = 0.545 m" or "down to z = ... m": the wrist's furthest height out of reach
    reach_m: tuple[float, float]  #: the wrist heights the arm reaches (m)


def reach_excursion(plan: TrajectoryPlan) -> ReachExcursion | None:
    """The rows of the reference out of the arm's reach (the wrist point outside ``WRIST_Z_RANGE``), or None.

    :func:`check_reach` holds the key poses to the reach; between them a screw path (the capstone's)
    can rise or dip out of it on a long segment that also turns. Such a plan still runs: the robot
    lags the reference there and catches up, in youbot-sim as in the graph, whose controller tracks
    what it is given. A cartesian path keeps every row between its segment's ends.

    >>> from youbot_core.task import Task
    >>> e = reach_excursion(plan_trajectory(*Task(cube_initial=(2.5, 1.5, 0.5), cube_goal=(-2.0, -1.0, 1.0)).poses()))
    >>> e.rows_out, e.rows, e.segments, e.extreme
    (902, 5608, ('standoff',), 'up to z = 0.690 m')
    >>> reach_excursion(plan_trajectory(*Task().poses())) is None
    True
    """
    rows = plan.rows
    wrist_z = wrist_height(rows[:, 11], rows[:, 8])  # rows: r11..r33 (8 is r33), px, py, pz (11)
    low, high = WRIST_Z_RANGE
    out = np.flatnonzero((wrist_z < low) | (wrist_z > high))
    if out.size == 0:
        return None
    names = tuple(dict.fromkeys(plan.segment_names[plan.segment_of_tick(int(i))] for i in out))
    z = wrist_z[out]
    extreme = f"up to z = {z.max():.3f} m" if z.max() > high else f"down to z = {z.min():.3f} m"
    return ReachExcursion(int(out.size), len(rows), int(out[0]), int(out[-1]), names, extreme, (low, high))


def reach_warning(plan: TrajectoryPlan) -> str | None:
    """One line when rows of the reference leave the arm's reach (:func:`reach_excursion`), or None when none does.

    >>> from youbot_core.task import Task
    >>> plan = plan_trajectory(*Task(cube_initial=(2.5, 1.5, 0.5), cube_goal=(-2.0, -1.0, 1.0)).poses())
    >>> print(reach_warning(plan))  # doctest: +ELLIPSIS
    warning: the reference leaves the arm's reach on 902 of 5608 rows (segment standoff; the wrist up to z = 0.690 m,
    ...
    >>> reach_warning(plan_trajectory(*Task().poses())) is None
    True
    """
    e = reach_excursion(plan)
    if e is None:
        return None
    low, high = e.reach_m
    return (
        f"warning: the reference leaves the arm's reach on {e.rows_out} of {e.rows} rows "
        f"(segment{'s' if len(e.segments) > 1 else ''} {', '.join(e.segments)}; the wrist {e.extreme}, the arm "
        f"reaches z in [{low:.3f}, {high:.3f}] m): the robot lags it there; trajectory.path: cartesian keeps "
        "each segment between its ends"
    )


def plan_through(
    poses: Sequence[SE3], names: Sequence[str], gripper: Sequence[int], k: int, options: TrajectoryOptions
) -> TrajectoryPlan:
    """The reference through ``poses`` (one more than segments): segment i runs from pose i to
    pose i+1 holding ``gripper[i]``; a segment named "close" or "open" lasts ``gripper_time``, every
    other one :func:`segment_duration`. The eight-segment task and a cell's longer reference
    (``youbot_cell.cell_plan``) are both planned here."""
    if not (len(names) == len(gripper) == len(poses) - 1):
        raise InputError(
            f"a plan through {len(poses)} poses has {len(poses) - 1} segments; got {len(names)} names "
            f"and {len(gripper)} gripper states"
        )
    durations = []
    for seg, name in enumerate(names):
        if name in ("close", "open"):
            durations.append(round(math.ceil(options.gripper_time / FRAME_S - 1e-9) * FRAME_S, 9))
        else:
            durations.append(segment_duration(poses[seg], poses[seg + 1], options))
    ticks = [round(d * k / FRAME_S) for d in durations]
    rows = np.empty((sum(ticks) + 1, 13))
    at = 0
    for seg, n in enumerate(ticks):
        s = time_scaling(np.arange(n) / n, options.scaling)
        X = interpolate(poses[seg], poses[seg + 1], s, options.path)
        rows[at : at + n, :12] = X[:, :3, :].reshape(n, 12)[:, [0, 1, 2, 4, 5, 6, 8, 9, 10, 3, 7, 11]]
        rows[at : at + n, 12] = gripper[seg]
        at += n
    rows[at, :12] = se3_to_row(poses[-1])
    rows[at, 12] = gripper[-1]
    starts = tuple(round(float(x) * FRAME_S / k, 9) for x in np.concatenate([[0], np.cumsum(ticks)[:-1]]))
    return TrajectoryPlan(rows, k, starts, tuple(durations), tuple(poses), tuple(names))


def trajectory_generator(
    tse_initial: SE3,
    tsc_initial: SE3,
    tsc_final: SE3,
    tce_grasp: SE3,
    tce_standoff: SE3,
    k: int = 1,
    **options: object,
) -> NDArray[np.float64]:
    """The capstone's TrajectoryGenerator: an (N, 13) reference, one row per 0.01/k s.

    ``options`` are the fields of :class:`TrajectoryOptions` (peak speeds, gripper_time,
    path 'screw'|'cartesian', scaling 'cubic'|'quintic').

    >>> from youbot_core.task import Task
    >>> t = Task()
    >>> rows = trajectory_generator(t.tse_initial(), t.tsc_initial(), t.tsc_final(), t.tce_grasp(), t.tce_standoff(),
    ...                             k=1)
    >>> rows.shape[1], float(rows[0, 12]), float(rows[-1, 12])
    (13, 0.0, 0.0)
    """
    opts = from_mapping(TrajectoryOptions, options)
    return plan_trajectory(tse_initial, tsc_initial, tsc_final, tce_grasp, tce_standoff, k=k, options=opts).rows
