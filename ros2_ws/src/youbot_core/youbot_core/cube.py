"""The cube in the kinematic plant: grasped when the gripper closes around it, released onto the surface under it.

Grasp tolerances come from the gripper. Its fingers open to 7 cm and the cube is 5 cm,
so the cube centre may sit ±1 cm off the fingers' midpoint along the closing axis y_e
and still be caught. Across the fingers (x_e) the 2 cm finger pads must meet the
cube's 5 cm face: ±1.5 cm. Along the approach axis z_e the pads (2 cm long) must grip
below the cube's top edge and must not hit the floor: ±1.5 cm. A cube yawed by more
than 10° relative to the fingers is pushed, not gripped, so orientation error ≤ 10°.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from youbot_core.se3 import SE3, planar_pose, rotation_angle, trans_inv, yaw_of
from youbot_core.task import CUBE_SIZE


@dataclass(frozen=True)
class GraspTolerance:
    """How far from the nominal grasp the cube may be and still be caught (m, m, m, rad).

    Declared, with their defaults, as parameters of :class:`youbot_core.robot_plant.PlantConfig`
    (``PlantConfig().grasp_tolerance``).
    """

    closing_axis_m: float
    across_m: float
    approach_m: float
    angle_rad: float


@dataclass(frozen=True)
class CubeState:
    """Where the cube is: T_sc, and whether it rides in the gripper (then T_ec is fixed)."""

    pose: SE3
    attached: bool = False
    t_ec: SE3 | None = None
    grasped_ever: bool = False
    released: bool = False


def grasp_offsets(t_se: SE3, t_sc: SE3, tce_grasp: SE3) -> tuple[np.ndarray, float]:
    """(Δx, Δy, Δz) of the cube centre from its nominal place in {e} (m), and the angle error (rad)."""
    nominal = trans_inv(tce_grasp)  # T_ec at a perfect grasp
    actual = trans_inv(t_se) @ t_sc
    offset = actual[:3, 3] - nominal[:3, 3]
    angle = rotation_angle(nominal[:3, :3].T @ actual[:3, :3])
    return offset, angle


def within_grasp(t_se: SE3, t_sc: SE3, tce_grasp: SE3, tol: GraspTolerance) -> bool:
    """Whether closing the gripper at end-effector pose t_se catches the cube at t_sc."""
    offset, angle = grasp_offsets(t_se, t_sc, tce_grasp)
    limits = np.array([tol.across_m, tol.closing_axis_m, tol.approach_m])
    return bool(np.all(np.abs(offset) <= limits) and angle <= tol.angle_rad)


def settle_on_floor(t_sc: SE3, surface_m: float = 0.0) -> SE3:
    """A released cube comes to rest on the surface under it (the floor, or a platform ``surface_m``
    high): centre at z = surface_m + CUBE_SIZE/2, keeping x, y and yaw.

    >>> float(settle_on_floor(planar_pose(1.0, 2.0, 0.3, 0.4), 0.25)[2, 3])
    0.275
    """
    return planar_pose(float(t_sc[0, 3]), float(t_sc[1, 3]), yaw_of(t_sc), surface_m + CUBE_SIZE / 2)


def cube_step(
    cube: CubeState,
    t_se: SE3,
    gripper_was: float,
    gripper_now: float,
    tce_grasp: SE3,
    tol: GraspTolerance,
    support: Callable[[float, float], float] | None = None,
) -> CubeState:
    """Advance the cube by one tick given the end-effector pose and the gripper command edge.

    ``support(x, y)``: the height (m) of the surface under a point of the floor plane (None: the
    floor everywhere); a released cube settles on it.
    """
    closing = gripper_was < 0.5 <= gripper_now
    opening = gripper_was >= 0.5 > gripper_now
    if cube.attached:
        assert cube.t_ec is not None  # an attached cube always has its grasp offset
        pose = t_se @ cube.t_ec
        if opening:
            surface = 0.0 if support is None else support(float(pose[0, 3]), float(pose[1, 3]))
            return replace(cube, pose=settle_on_floor(pose, surface), attached=False, t_ec=None, released=True)
        return replace(cube, pose=pose)
    if closing and within_grasp(t_se, cube.pose, tce_grasp, tol):
        return replace(cube, attached=True, t_ec=trans_inv(t_se) @ cube.pose, grasped_ever=True)
    return cube
