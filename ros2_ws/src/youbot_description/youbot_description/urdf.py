"""A URDF read with the standard library (``xml.etree``), and its kinematics as robot_state_publisher computes them.

Each joint carries parent -> child as its ``<origin>`` (xyz, then fixed-axis roll-pitch-yaw)
followed by its motion: a rotation by the position about ``axis`` (revolute, continuous), or a
translation by the position along ``axis`` (prismatic). A ``<mimic>`` joint takes
``multiplier * position + offset`` of the joint it follows. Fixed joints go on /tf_static, the
others on /tf (robot_state_publisher 3.3 semantics). Positions may be arrays: every function
here works on n samples at once, so a whole run is one call.

Quaternions are (x, y, z, w), the ROS order.

>>> robot = parse_urdf('''<robot name="r"><link name="a"/><link name="b"/>
...   <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
...     <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
...   </joint></robot>''')
>>> robot.root, [j.name for j in robot.moving_joints]
('a', ['j'])
>>> xyz, quat = joint_transform(robot.joint("j"), np.array([np.pi / 2]))
>>> np.round(xyz, 6).tolist(), np.round(quat, 6).tolist()
([[1.0, 0.0, 0.0]], [[0.0, 0.0, 0.707107, 0.707107]])
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from youbot_core.errors import InputError

#: Joint types this reader knows; floating and planar joints are not used by our robots.
MOVING_TYPES = ("revolute", "continuous", "prismatic")
JOINT_TYPES = ("fixed", *MOVING_TYPES)


class UrdfError(InputError):
    """A URDF is malformed: bad XML, an unknown joint type, a missing link, not a tree."""


@dataclass(frozen=True)
class Joint:
    """One URDF joint. ``xyz`` (m) and ``rpy`` (rad) are its origin in the parent link."""

    name: str
    type: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)  #: the URDF default
    lower: float | None = None
    upper: float | None = None
    mimic: tuple[str, float, float] | None = None  #: (joint followed, multiplier, offset)

    @property
    def origin_quaternion(self) -> NDArray[np.float64]:
        """The origin's rotation as a quaternion (x, y, z, w)."""
        return rpy_to_quaternion(*self.rpy)


@dataclass(frozen=True)
class Robot:
    """A parsed URDF: its links and joints, the joints in tree order (parents before children)."""

    name: str
    links: tuple[str, ...]
    joints: tuple[Joint, ...]
    root: str

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"URDF {self.name!r} has no joint {name!r}")

    @property
    def fixed_joints(self) -> tuple[Joint, ...]:
        return tuple(j for j in self.joints if j.type == "fixed")

    @property
    def moving_joints(self) -> tuple[Joint, ...]:
        return tuple(j for j in self.joints if j.type != "fixed")

    def with_mimics(self, positions: Mapping[str, ArrayLike]) -> dict[str, NDArray[np.float64]]:
        """``positions`` plus every mimic joint whose leader is given (robot_state_publisher adds them the same way)."""
        out = {name: np.asarray(value, dtype=float) for name, value in positions.items()}
        for j in self.moving_joints:
            if j.mimic is not None and j.mimic[0] in out and j.name not in out:
                leader, multiplier, offset = j.mimic
                out[j.name] = multiplier * out[leader] + offset
        return out

    def link_poses(self, positions: Mapping[str, ArrayLike]) -> dict[str, NDArray[np.float64]]:
        """Every link's pose in the root link, (n, 4, 4), for n samples of the joint positions.

        Every moving joint must be given (directly or through a mimic); KeyError names the first missing one.
        """
        q = self.with_mimics(positions)
        n = max((np.size(v) for v in q.values()), default=1)
        poses = {self.root: np.broadcast_to(np.eye(4), (n, 4, 4))}
        for j in self.joints:
            if j.type == "fixed":
                value = np.zeros(n)
            elif j.name in q:
                value = np.broadcast_to(q[j.name], (n,))
            else:
                raise KeyError(f"no position for joint {j.name!r} of URDF {self.name!r}")
            poses[j.child] = poses[j.parent] @ transform_matrices(*joint_transform(j, value))
        return poses


def _floats(text: str | None, default: tuple[float, ...], what: str) -> tuple[float, ...]:
    if text is None:
        return default
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        raise UrdfError(f"{what} must be numbers, got {text!r}") from None
    if len(values) != len(default):
        raise UrdfError(f"{what} must have {len(default)} numbers, got {text!r}")
    return values


def _joint(el: ET.Element) -> Joint:
    name = el.get("name") or ""
    kind = el.get("type") or ""
    if kind not in JOINT_TYPES:
        raise UrdfError(f"joint {name!r} has type {kind!r}; this reader knows {', '.join(JOINT_TYPES)}")
    parent, child = el.find("parent"), el.find("child")
    if parent is None or child is None or not parent.get("link") or not child.get("link"):
        raise UrdfError(f"joint {name!r} needs <parent link=...> and <child link=...>")
    origin = el.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, (0.0, 0.0, 0.0), f"joint {name!r} origin xyz")
    rpy = _floats(origin.get("rpy") if origin is not None else None, (0.0, 0.0, 0.0), f"joint {name!r} origin rpy")
    axis_el = el.find("axis")
    axis = _floats(axis_el.get("xyz") if axis_el is not None else None, (1.0, 0.0, 0.0), f"joint {name!r} axis")
    norm = math.sqrt(sum(a * a for a in axis))
    if kind != "fixed" and not norm > 0.0:
        raise UrdfError(f"joint {name!r} has a zero axis")
    limit = el.find("limit")
    lower = upper = None
    if limit is not None and kind in ("revolute", "prismatic"):
        lower, upper = (float(limit.get(k, "0")) for k in ("lower", "upper"))
    mimic_el = el.find("mimic")
    mimic = None
    if mimic_el is not None:
        mimic = (mimic_el.get("joint") or "", float(mimic_el.get("multiplier", "1")), float(mimic_el.get("offset", "0")))
    return Joint(name, kind, parent.get("link"), child.get("link"), xyz, rpy,
                 tuple(a / norm for a in axis) if norm > 0 else axis, lower, upper, mimic)


def parse_urdf(text: str) -> Robot:
    """The robot of a URDF document; UrdfError if it is not a well-formed tree of known joints."""
    try:
        root_el = ET.fromstring(text)
    except ET.ParseError as exc:
        raise UrdfError(f"URDF is not well-formed XML: {exc}") from None
    if root_el.tag != "robot":
        raise UrdfError(f"URDF root element must be <robot>, got <{root_el.tag}>")
    links = tuple(el.get("name") or "" for el in root_el.findall("link"))
    joints = [_joint(el) for el in root_el.findall("joint")]
    known = set(links)
    for j in joints:
        for end in (j.parent, j.child):
            if end not in known:
                raise UrdfError(f"joint {j.name!r} names link {end!r}, which the URDF does not define")
        if j.mimic is not None and j.mimic[0] not in {k.name for k in joints}:
            raise UrdfError(f"joint {j.name!r} mimics {j.mimic[0]!r}, which the URDF does not define")
    children = [j.child for j in joints]
    if len(set(children)) != len(children):
        raise UrdfError("a link has two parent joints: the URDF is not a tree")
    roots = [link for link in links if link not in set(children)]
    if len(roots) != 1:
        raise UrdfError(f"a URDF has exactly one root link, this one has {roots}")
    ordered: list[Joint] = []
    frontier = [roots[0]]
    while frontier:  # breadth first from the root: parents before children
        link = frontier.pop(0)
        for j in joints:
            if j.parent == link:
                ordered.append(j)
                frontier.append(j.child)
    if len(ordered) != len(joints):
        raise UrdfError("some joints are not connected to the root link")
    return Robot(root_el.get("name") or "", links, tuple(ordered), roots[0])


# --- transforms -------------------------------------------------------------------------------

def rpy_to_quaternion(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """URDF rpy (fixed axes x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll)) as a quaternion (x, y, z, w).

    >>> np.round(rpy_to_quaternion(0.0, 0.0, np.pi), 6).tolist()
    [0.0, 0.0, 1.0, 0.0]
    """
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def quaternion_multiply(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """a ⊗ b for quaternions (x, y, z, w), broadcast over leading axes."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def quaternion_matrices(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) in (x, y, z, w) order."""
    x, y, z, w = np.moveaxis(np.asarray(quat, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)


def transform_matrices(xyz: NDArray[np.float64], quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """Homogeneous transforms (n, 4, 4) of translations (n, 3) and quaternions (n, 4)."""
    xyz, quat = np.atleast_2d(xyz), np.atleast_2d(quat)
    n = max(len(xyz), len(quat))
    T = np.zeros((n, 4, 4))
    T[:, :3, :3] = quaternion_matrices(quat)
    T[:, :3, 3] = xyz
    T[:, 3, 3] = 1.0
    return T


def joint_transform(joint: Joint, position: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Parent -> child of ``joint`` at n positions (rad or m): translations (n, 3) and quaternions (n, 4).

    Revolute and continuous: origin, then a rotation by the position about the axis
    (q_origin ⊗ (axis·sin(θ/2), cos(θ/2))). Prismatic: origin, then the axis (turned into the
    parent by the origin's rotation) times the position. Fixed: the origin (the position is ignored).
    """
    position = np.atleast_1d(np.asarray(position, dtype=float))
    n = len(position)
    q_origin = joint.origin_quaternion
    xyz = np.broadcast_to(np.asarray(joint.xyz, dtype=float), (n, 3)).copy()
    axis = np.asarray(joint.axis, dtype=float)
    if joint.type in ("revolute", "continuous"):
        half = position / 2.0
        motion = np.column_stack([np.outer(np.sin(half), axis), np.cos(half)])
        return xyz, quaternion_multiply(q_origin, motion)
    quat = np.broadcast_to(q_origin, (n, 4)).copy()
    if joint.type == "prismatic":
        xyz += np.outer(position, quaternion_matrices(q_origin) @ axis)
    return xyz, quat
