"""The lift zone, and how far the robot is from it, from the robot's measured configuration.

The lift zone is a vertical cylinder of radius R about the lift's axis, the point (x_L, y_L) on
the floor: everything the platform, the clamps and the workpiece can sweep. Seen from above, the
robot is two shapes:

- the base, its footprint rectangle (:data:`~youbot_core.model.FOOTPRINT_LENGTH` ×
  :data:`~youbot_core.model.FOOTPRINT_WIDTH`, centred on {b}, turned by φ);
- the arm, the four segments between its joint points (arm base, shoulder, elbow, wrist, {e};
  :func:`~youbot_core.model.arm_joint_points`), each grown by a link margin that covers the links'
  own width, the gripper and a held cube.

Heights do not matter: the zone is a cylinder of unbounded height, so only the floor-plane
projection counts (a hand held high over the platform is as much inside as one at its level).
The *clearance* is the smallest distance from the axis to either shape, less R: positive means the
robot is wholly outside.

>>> zone = LiftZone(axis_xy=(1.0, 0.0), radius_m=0.3)
>>> outline = RobotOutline(link_margin_m=0.05)
>>> folded = np.zeros(12)  # at the origin, arm straight up: the {e} point is 0.232 m ahead of {b}
>>> c = clearance(folded, zone, outline)
>>> round(c.base_m, 4), round(c.arm_m, 4)  # 1 − 0.29 − 0.3; 1 − (0.1662 + 0.033) − 0.05 − 0.3
(0.41, 0.4508)
>>> c.outside
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.errors import InputError
from youbot_core.model import CONFIG_LEN, FOOTPRINT_LENGTH, FOOTPRINT_WIDTH, T_B0, arm_joint_points


@dataclass(frozen=True)
class LiftZone:
    """The keep-out cylinder: axis at ``axis_xy`` (m, in {s}), radius ``radius_m`` (m, > 0)."""

    axis_xy: tuple[float, float]
    radius_m: float

    def __post_init__(self) -> None:
        if len(self.axis_xy) != 2 or not all(math.isfinite(float(v)) for v in self.axis_xy):
            raise InputError(f"the lift zone's axis must be two finite coordinates (m), got {self.axis_xy!r}")
        if not (math.isfinite(self.radius_m) and self.radius_m > 0.0):
            raise InputError(f"the lift zone's radius must be > 0 m, got {self.radius_m!r}")


@dataclass(frozen=True)
class RobotOutline:
    """What of the robot must stay out of the zone: the base's footprint (half sizes, m) and the
    margin (m, ≥ 0) around the arm's skeleton."""

    link_margin_m: float
    half_length_m: float = FOOTPRINT_LENGTH / 2.0
    half_width_m: float = FOOTPRINT_WIDTH / 2.0

    def __post_init__(self) -> None:
        for name in ("link_margin_m", "half_length_m", "half_width_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise InputError(f"the robot outline's {name} must be a finite distance >= 0 m, got {value!r}")


@dataclass(frozen=True)
class Clearance:
    """How far the robot's base and arm are outside the zone's wall (m; negative: inside)."""

    base_m: float
    arm_m: float

    @property
    def robot_m(self) -> float:
        """The smaller of the two: the robot's clearance."""
        return min(self.base_m, self.arm_m)

    @property
    def outside(self) -> bool:
        """The whole robot is outside the zone (on the wall counts as inside)."""
        return self.robot_m > 0.0


def distance_to_rectangle(point: NDArray[np.float64], half_length: float, half_width: float) -> float:
    """Distance (m) from a point, in the rectangle's own frame, to the rectangle [±a] × [±b]
    (0 inside it).

    >>> distance_to_rectangle(np.array([3.0, 4.0]), 0.0, 0.0), distance_to_rectangle(np.array([0.1, 0.0]), 1.0, 1.0)
    (5.0, 0.0)
    """
    return math.hypot(max(abs(point[0]) - half_length, 0.0), max(abs(point[1]) - half_width, 0.0))


def distances_to_segments(point: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray:
    """Distances (m) from a point to each segment a[i]–b[i] in the plane ((n, 2) each). A zero-length
    segment (a = b, the arm seen straight from above) is its one point.

    >>> distances_to_segments(np.array([1.0, 1.0]), np.array([[0.0, 0.0], [3.0, 4.0]]), np.array([[2.0, 0.0], [3.0, 4.0]]))
    array([1.        , 3.60555128])
    """
    ab, ap = b - a, point - a
    length_sq = np.einsum("ij,ij->i", ab, ab)
    along = np.einsum("ij,ij->i", ap, ab) / np.where(length_sq == 0.0, 1.0, length_sq)
    t = np.where(length_sq == 0.0, 0.0, np.clip(along, 0.0, 1.0))
    off = ap - t[:, None] * ab
    return np.hypot(off[:, 0], off[:, 1])


def distance_to_segment(point: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """:func:`distances_to_segments` of one segment.

    >>> distance_to_segment(np.array([1.0, 1.0]), np.array([0.0, 0.0]), np.array([2.0, 0.0]))
    1.0
    >>> distance_to_segment(np.array([3.0, 4.0]), np.zeros(2), np.zeros(2))
    5.0
    """
    return float(distances_to_segments(point, a[None], b[None])[0])


def arm_skeleton_xy(config: NDArray[np.float64]) -> NDArray[np.float64]:
    """The arm's joint points (:func:`~youbot_core.model.arm_joint_points`) in {s}, seen from above:
    shape (5, 2), m."""
    phi, x, y = float(config[0]), float(config[1]), float(config[2])
    points_0 = arm_joint_points(config[3:8])
    c, s = math.cos(phi), math.sin(phi)
    x_b = T_B0[0, 3] + points_0[:, 0]  # {0} is translated, not turned, in {b}
    y_b = T_B0[1, 3] + points_0[:, 1]
    return np.column_stack([x + c * x_b - s * y_b, y + s * x_b + c * y_b])


def clearance(config: NDArray[np.float64], zone: LiftZone, outline: RobotOutline) -> Clearance:
    """The base's and the arm's clearance from the zone for a measured configuration
    (φ, x, y, θ1..θ5, …; rad and m; wheel angles, if given, are not used)."""
    q = np.asarray(config, dtype=float).reshape(-1)
    if q.size not in (8, CONFIG_LEN) or not np.all(np.isfinite(q[:8])):
        raise InputError(f"a robot configuration is (phi, x, y, theta1..theta5[, w1..w4]), finite; got {q.size} values")
    axis = np.asarray(zone.axis_xy, dtype=float)
    phi, x, y = q[0], q[1], q[2]
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = axis[0] - x, axis[1] - y
    axis_b = np.array([c * dx + s * dy, -s * dx + c * dy])  # the axis in the base's frame
    base = distance_to_rectangle(axis_b, outline.half_length_m, outline.half_width_m)
    skeleton = arm_skeleton_xy(q)
    arm = float(distances_to_segments(axis, skeleton[:-1], skeleton[1:]).min())
    return Clearance(base - zone.radius_m, arm - outline.link_margin_m - zone.radius_m)
