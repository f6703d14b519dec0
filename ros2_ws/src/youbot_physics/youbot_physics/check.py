"""The physics check of a recorded run: replay its scene-6 rows in MuJoCo and judge the grasp, the carry and the place.

:func:`replay` drives a :class:`~youbot_mujoco.engine.PhysicsWorld` through the rows (φ, x, y, θ1..θ5,
w1..w4, gripper) of a run, every ``dt`` s, each row cut into equal steps of at most
``PhysicsConfig.max_step_s``: positions are interpolated linearly between rows, rates are the rows'
differences over ``dt``, the gripper is the row's. After the last row the robot holds for
``settle_s``. Each row's instant is sampled: the cube, the physical end effector, the fingers'
forces and the forbidden contacts.

:func:`judge` reads the samples:

- **the grasp window**: from the gripper's first close to its next open;
- **the carry**: the grasp window after the fingers' closing time (``trajectory.gripper_time``,
  while the reference holds still), if the cube leaves its support in it (else nothing was carried);
- **grasped**: both fingers touch the cube at every sample of the carry (a row counts a touch any of
  its steps saw);
- **slip**: how far the cube moved in the gripper frame {e} from where it sat at the carry's start
  (m, and rad), until it touches a support again (``lifted_s``: from the carry's start to then);
- **placed**: at the end the cube is released (no finger touches it), within the task's tolerances of
  its goal in the floor plane, in height on the goal's surface (in a cell the platform's top at the end)
  and in yaw, and upright (tilted by at most the yaw tolerance);
- **collisions**: every contact of a forbidden pair (``engine.FORBIDDEN``), as events (first and last
  time, the two bodies, the deepest penetration).

Success (exit 0 of ``youbot-physics``): placed, and no forbidden collision.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from youbot_mujoco.config import PhysicsConfig, steps_per_row
from youbot_mujoco.engine import Drive, PhysicsWorld
from youbot_mujoco.mjcf import WorldSpec

from youbot_core.model import wrap_angle
from youbot_core.se3 import SE3, rotation_angle, trans_inv, yaw_of
from youbot_core.task import CUBE_SIZE, Task

#: Number of sample rows (one per CSV row, plus the settling) between progress callbacks.
PROGRESS_EVERY = 100


@dataclass(frozen=True)
class RunInput:
    """A recorded run, as the check needs it.

    ``rows`` (N, 13): φ, x, y, θ1..θ5, w1..w4, gripper, every ``dt`` s; ``task``: the task as it ran (in a
    cell, its goal on the platform); ``gripper_time_s``: how long the reference holds still while the
    gripper closes; ``lift``: the cell's lift (None outside a cell) and ``platform_m`` (N,) its platform
    top's height per row (m); ``source``: where the run came from (for the report).
    """

    rows: NDArray[np.float64]
    dt: float
    task: Task
    gripper_time_s: float
    lift: object = None  #: youbot_mujoco.mjcf.LiftGeometry or None
    platform_m: NDArray[np.float64] | None = None
    source: str = ""


@dataclass
class Samples:
    """Per sample (one per row and per settling row): time s, the cube's pose, the physical T_se, the two
    fingers' forces on the cube (N), the platform's height (m)."""

    t: list[float] = field(default_factory=list)
    cube: list[SE3] = field(default_factory=list)
    ee: list[SE3] = field(default_factory=list)
    fingers: list[tuple[float, float]] = field(default_factory=list)  #: the largest over the row's steps
    supported: list[bool] = field(default_factory=list)  #: the cube touched the floor or platform in the row
    gripper: list[bool] = field(default_factory=list)
    platform_m: list[float] = field(default_factory=list)


@dataclass(frozen=True)
class Collision:
    """One forbidden contact, from its first to its last step: the pair's name, the two bodies, times (s),
    the deepest penetration (m) and the largest normal force (N)."""

    kind: str
    bodies: tuple[str, str]
    start_s: float
    end_s: float
    depth_m: float
    force_n: float

    def as_dict(self) -> dict:
        return {"kind": self.kind, "bodies": list(self.bodies), "start_s": round(self.start_s, 6),
                "end_s": round(self.end_s, 6), "max_depth_m": self.depth_m, "max_force_n": self.force_n}


@dataclass(frozen=True)
class Replay:
    """What the replay produced: the samples, the collisions, the world (for its model text) and the step."""

    samples: Samples
    collisions: list[Collision]
    world: PhysicsWorld
    step_s: float


def world_spec(run: RunInput, physics: PhysicsConfig) -> WorldSpec:
    """The world of ``run``: its cube's start, its lift, a step that cuts each row evenly."""
    return WorldSpec(run.task.tsc_initial(), run.lift, physics, run.dt / steps_per_row(run.dt, physics))


def replay(run: RunInput, physics: PhysicsConfig | None = None, *,
           on_sample: Callable[[PhysicsWorld], None] | None = None,
           progress: Callable[[int], None] | None = None) -> Replay:
    """Drive MuJoCo through ``run``'s rows; ``on_sample(world)`` is called at every sample (the frames)."""
    from youbot_mujoco.engine import FORBIDDEN

    physics = physics or PhysicsConfig()
    rows = np.asarray(run.rows, dtype=float)
    n = steps_per_row(run.dt, physics)
    world = PhysicsWorld(world_spec(run, physics))
    platform = run.platform_m if run.platform_m is not None else np.zeros(len(rows))
    world.place(rows[0, :12], bool(rows[0, 12] >= 0.5), float(platform[0]))
    samples = Samples()
    open_events: dict[tuple, list] = {}
    collisions: list[Collision] = []
    settle_rows = round(physics.settle_s / run.dt)
    last = len(rows) - 1

    def sample(index: int, fingers: tuple[float, float], supported: bool) -> None:
        samples.t.append(index * run.dt)
        samples.cube.append(world.cube_pose())
        samples.ee.append(world.end_effector_pose())
        samples.fingers.append(fingers)
        samples.supported.append(supported)
        samples.gripper.append(gripper)
        samples.platform_m.append(level)
        if on_sample is not None:
            on_sample(world)

    def bookkeep(step_contacts) -> None:
        seen = set()
        for contact in step_contacts:
            key = (FORBIDDEN[frozenset(contact.groups)], *sorted(contact.bodies))
            seen.add(key)
            event = open_events.get(key)
            if event is None:
                open_events[key] = [world.time, world.time, contact.depth_m, contact.force_n]
            else:
                event[1] = world.time
                event[2] = max(event[2], contact.depth_m)
                event[3] = max(event[3], contact.force_n)
        for key in [k for k in open_events if k not in seen]:
            start, end, depth, force = open_events.pop(key)
            collisions.append(Collision(key[0], (key[1], key[2]), start, end, depth, force))

    gripper, level = bool(rows[0, 12] >= 0.5), float(platform[0])
    first = world.contacts()
    sample(0, first.finger_force_n, first.cube_supported)
    for i in range(last + settle_rows):
        a, b = min(i, last), min(i + 1, last)
        rate = (rows[b, :12] - rows[a, :12]) / run.dt
        lift_rate = (platform[b] - platform[a]) / run.dt
        gripper = bool(rows[a, 12] >= 0.5)
        fingers, supported = [0.0, 0.0], False
        for s in range(n):
            frac = s / n
            q = rows[a, :12] + frac * (rows[b, :12] - rows[a, :12])
            level = float(platform[a] + frac * (platform[b] - platform[a]))
            world.step(Drive(q[:3], rate[:3], q[3:8], rate[3:8], q[8:12], rate[8:12], gripper, level, lift_rate))
            contacts = world.contacts()
            bookkeep(contacts.forbidden)
            # A box on a box touches at points that come and go from step to step: a row counts a contact
            # that any of its steps saw, and its largest force.
            fingers = [max(fingers[0], contacts.finger_force_n[0]), max(fingers[1], contacts.finger_force_n[1])]
            supported = supported or contacts.cube_supported
        gripper, level = bool(rows[b, 12] >= 0.5), float(platform[b])
        sample(i + 1, (fingers[0], fingers[1]), supported)
        if progress is not None and (i + 1) % PROGRESS_EVERY == 0:
            progress(PROGRESS_EVERY)
    for key, (start, end, depth, force) in open_events.items():
        collisions.append(Collision(key[0], (key[1], key[2]), start, end, depth, force))
    collisions.sort(key=lambda c: (c.start_s, c.kind, c.bodies))
    return Replay(samples, collisions, world, run.dt / n)


def grasp_window(gripper: list[bool]) -> tuple[int, int] | None:
    """(first closed sample, first open sample after it) of the first close, or None if the gripper never closes;
    a gripper closed to the end gives the number of samples as the second.

    >>> grasp_window([False, True, True, False, True]), grasp_window([False, False]), grasp_window([False, True])
    ((1, 3), None, (1, 2))
    """
    closed = np.asarray(gripper, dtype=bool)
    starts = np.flatnonzero(closed[1:] & ~closed[:-1]) + 1
    if closed[0]:
        starts = np.concatenate([[0], starts])
    if len(starts) == 0:
        return None
    start = int(starts[0])
    opens = np.flatnonzero(~closed[start:])
    return start, start + int(opens[0]) if len(opens) else len(closed)


def carry_range(run: RunInput, s: Samples, start: int, stop: int) -> tuple[int, int] | None:
    """The carry's samples [k0, k1): from the fingers' closing time after the close (``start``) until the cube
    touches a support again after leaving it, or the gripper opens (``stop``); None if the cube never leaves
    its support while the gripper is closed (nothing was carried).

    The slip is measured from k0, where the fingers have closed and the cube still rests on its support.
    """
    k0 = start + int(round(run.gripper_time_s / run.dt))
    if k0 >= stop:
        return None
    supported = np.asarray(s.supported[k0:stop], dtype=bool)
    off = np.flatnonzero(~supported)
    if len(off) == 0:
        return None
    back = np.flatnonzero(supported[off[0]:])
    return k0, (k0 + int(off[0]) + int(back[0])) if len(back) else stop


def surface_under(run: RunInput, pose: SE3, platform_m: float) -> float:
    """Height (m) of what a cube at ``pose`` rests on: the platform's top over the platform, else the floor."""
    lift = run.lift
    if lift is None:
        return 0.0
    half_x, half_y = lift.platform_size[0] / 2, lift.platform_size[1] / 2
    over = abs(pose[0, 3] - lift.xy[0]) <= half_x and abs(pose[1, 3] - lift.xy[1]) <= half_y
    return platform_m if over else 0.0


def judge(run: RunInput, rep: Replay) -> dict:
    """The verdict (physics.json's ``verdict``) from a replay's samples."""
    s, task = rep.samples, run.task
    forces = np.array(s.fingers, dtype=float).reshape(-1, 2)
    window = grasp_window(s.gripper)
    out: dict = {"grasp_window_s": None, "carry_s": None, "lifted_s": None, "grasped": False,
                 "fingers_lost_at_s": None, "max_slip_m": None, "max_slip_rad": None}
    if window is not None:
        start, stop = window
        out["grasp_window_s"] = [s.t[start], s.t[min(stop, len(s.t) - 1)]]
        carry = carry_range(run, s, start, stop)
        if carry is not None:
            k0, k1 = carry
            out["carry_s"] = [s.t[k0], s.t[stop - 1]]
            out["lifted_s"] = [s.t[k0], s.t[k1 - 1]]
            touching = (forces[k0:stop] > 0.0).all(axis=1)
            lost = np.flatnonzero(~touching)
            out["grasped"] = bool(len(lost) == 0)
            out["fingers_lost_at_s"] = None if len(lost) == 0 else s.t[k0 + int(lost[0])]
            t_ec0 = trans_inv(s.ee[k0]) @ s.cube[k0]
            slips, turns = [], []
            for k in range(k0, k1):
                t_ec = trans_inv(s.ee[k]) @ s.cube[k]
                slips.append(float(np.linalg.norm(t_ec[:3, 3] - t_ec0[:3, 3])))
                turns.append(float(rotation_angle(t_ec0[:3, :3].T @ t_ec[:3, :3])))
            out["max_slip_m"], out["max_slip_rad"] = max(slips), max(turns)
    final = s.cube[-1]
    goal = task.tsc_final()
    surface = surface_under(run, final, s.platform_m[-1])
    if run.lift is not None and surface_under(run, goal, s.platform_m[-1]) > 0.0:
        goal[2, 3] = s.platform_m[-1] + CUBE_SIZE / 2  # the platform may have moved since the place
    pos_err = math.hypot(final[0, 3] - goal[0, 3], final[1, 3] - goal[1, 3])
    height_err = abs(final[2, 3] - goal[2, 3])
    yaw_err = abs(wrap_angle(yaw_of(final) - yaw_of(goal)))
    tilt = math.acos(max(-1.0, min(1.0, float(final[2, 2]))))
    released = bool(forces[-1].max() <= 0.0) and not s.gripper[-1]
    placed = bool(released and pos_err <= task.place_tolerance_m and height_err <= task.place_tolerance_m
                  and yaw_err <= task.place_tolerance_rad and tilt <= task.place_tolerance_rad)
    out.update({
        "placed": placed,
        "released": released,
        "cube_final": [float(final[0, 3]), float(final[1, 3]), float(final[2, 3]), float(yaw_of(final))],
        "cube_goal": [float(goal[0, 3]), float(goal[1, 3]), float(goal[2, 3]), float(yaw_of(goal))],
        "cube_goal_position_error_m": float(pos_err),
        "cube_goal_height_error_m": float(height_err),
        "cube_goal_yaw_error_rad": float(yaw_err),
        "cube_tilt_rad": float(tilt),
        "cube_surface_m": float(surface),
        "tolerance_m": task.place_tolerance_m,
        "tolerance_rad": task.place_tolerance_rad,
        "max_finger_force_n": float(forces.max()) if len(forces) else 0.0,
        "collisions": [c.as_dict() for c in rep.collisions],
    })
    out["success"] = bool(placed and not rep.collisions)
    return out


def series(run: RunInput, rep: Replay, verdict: dict) -> dict[str, NDArray[np.float64]]:
    """The plot's series: time, cube height, slip in {e} (from the carry's start; NaN outside it), finger forces."""
    s = rep.samples
    t = np.array(s.t)
    height = np.array([c[2, 3] for c in s.cube])
    slip = np.full(len(t), np.nan)
    if verdict["lifted_s"] is not None:
        k0 = int(round(verdict["lifted_s"][0] / run.dt))
        k1 = int(round(verdict["lifted_s"][1] / run.dt)) + 1
        t_ec0 = trans_inv(s.ee[k0]) @ s.cube[k0]
        for k in range(k0, k1):
            slip[k] = np.linalg.norm((trans_inv(s.ee[k]) @ s.cube[k])[:3, 3] - t_ec0[:3, 3])
    return {"t": t, "cube_height_m": height, "slip_m": slip, "fingers_n": np.array(s.fingers).reshape(-1, 2)}
