"""The cube model: grasp tolerances, rigid carrying, release onto the floor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from youbot_core.robot_plant import PlantConfig
from youbot_core.cube import CubeState, cube_step, grasp_offsets, settle_on_floor, within_grasp
from youbot_core.se3 import exp3, planar_pose, rp_to_trans, trans_inv, yaw_of
from youbot_core.task import CUBE_SIZE, Task

TASK = Task()
TSC = TASK.tsc_initial()
TCE = TASK.tce_grasp()
TOL = PlantConfig().grasp_tolerance
#: The end-effector exactly at the nominal grasp.
TSE = TSC @ TCE


def ee_offset(d_e: list[float]) -> np.ndarray:
    """An end-effector pose that sees the cube centre displaced by d_e in {e}.

    T_se' = T_se·Trans(−d) gives T_e'c = Trans(d)·T_ec, so the offset is exactly d.
    """
    return TSE @ rp_to_trans(np.eye(3), -np.asarray(d_e, dtype=float))


def ee_rotated(axis: list[float], angle: float) -> np.ndarray:
    """The end-effector turned by ``angle`` about an axis of {e} through the grasp point."""
    return TSE @ rp_to_trans(exp3(np.asarray(axis, dtype=float) * -angle), np.zeros(3))


def test_nominal_grasp_has_zero_offset() -> None:
    offset, angle = grasp_offsets(TSE, TSC, TCE)
    np.testing.assert_allclose(offset, 0.0, atol=1e-15)
    assert angle == pytest.approx(0.0, abs=1e-12)


def test_tolerances_follow_from_the_gripper() -> None:
    # Fingers open to 7 cm, cube 5 cm: (7 − 5)/2 = 1 cm each way along the closing axis.
    assert TOL.closing_axis_m == pytest.approx((0.07 - CUBE_SIZE) / 2)


# Each tolerance, just inside (accepted) and just outside (rejected), both signs.
@pytest.mark.parametrize(
    ("axis", "limit"),
    [(1, TOL.closing_axis_m), (0, TOL.across_m), (2, TOL.approach_m)],
    ids=["closing_axis_y_e", "across_x_e", "approach_z_e"],
)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_position_tolerance_inside_and_outside(axis: int, limit: float, sign: float) -> None:
    inside, outside = np.zeros(3), np.zeros(3)
    inside[axis], outside[axis] = sign * (limit - 1e-4), sign * (limit + 1e-4)
    assert within_grasp(ee_offset(inside), TSC, TCE, TOL)
    assert not within_grasp(ee_offset(outside), TSC, TCE, TOL)


def test_closing_axis_is_y_e_and_one_centimetre() -> None:
    # 9 mm off along y_e is caught, 11 mm is not; 11 mm along x_e (tolerance 15 mm) still is.
    assert within_grasp(ee_offset([0, 0.009, 0]), TSC, TCE, TOL)
    assert not within_grasp(ee_offset([0, 0.011, 0]), TSC, TCE, TOL)
    assert within_grasp(ee_offset([0.011, 0, 0]), TSC, TCE, TOL)


@pytest.mark.parametrize("axis", [[0, 0, 1], [1, 0, 0], [0, 1, 0]])
def test_orientation_tolerance_inside_and_outside(axis: list[float]) -> None:
    # 10° = 0.1745 rad: 0.17 rad accepted, 0.18 rad rejected, about any axis through the grasp point.
    assert within_grasp(ee_rotated(axis, 0.17), TSC, TCE, TOL)
    assert not within_grasp(ee_rotated(axis, 0.18), TSC, TCE, TOL)


def test_closing_within_tolerance_attaches_rigidly() -> None:
    cube = cube_step(CubeState(TSC), ee_offset([0, 0.005, 0]), 0.0, 1.0, TCE, TOL)
    assert cube.attached and cube.grasped_ever
    # The cube keeps its pose at the moment of grasp (no snapping to the fingers) ...
    np.testing.assert_allclose(cube.pose, TSC, atol=1e-15)
    # ... and then rides with the end-effector: move the hand 0.3 m up and turn it 0.5 rad.
    moved = planar_pose(0.2, -0.1, 0.5, 0.3) @ ee_offset([0, 0.005, 0])
    carried = cube_step(cube, moved, 1.0, 1.0, TCE, TOL)
    np.testing.assert_allclose(trans_inv(moved) @ carried.pose, cube.t_ec, atol=1e-12)


def test_closing_outside_tolerance_does_not_attach() -> None:
    cube = cube_step(CubeState(TSC), ee_offset([0, 0.02, 0]), 0.0, 1.0, TCE, TOL)
    assert not cube.attached and not cube.grasped_ever
    np.testing.assert_array_equal(cube.pose, TSC)


def test_never_attaches_when_the_gripper_closes_far_away() -> None:
    # Close 0.5 m above the cube, then bring the closed gripper down onto it: no grasp, because
    # only the closing edge grasps (a closed gripper cannot scoop the cube up).
    far = planar_pose(0, 0, 0, 0.5) @ TSE
    cube = cube_step(CubeState(TSC), far, 0.0, 1.0, TCE, TOL)
    for _ in range(3):
        cube = cube_step(cube, TSE, 1.0, 1.0, TCE, TOL)
    assert not cube.attached and not cube.grasped_ever
    np.testing.assert_array_equal(cube.pose, TSC)


def test_gripper_staying_open_never_attaches() -> None:
    cube = cube_step(CubeState(TSC), TSE, 0.0, 0.0, TCE, TOL)
    assert not cube.attached


def test_release_settles_on_the_floor_keeping_x_y_and_yaw() -> None:
    # Grasp, carry to (0.3, −0.8) at 0.2 m up with the cube yawed by −1.2 rad, then open.
    cube = cube_step(CubeState(TSC), TSE, 0.0, 1.0, TCE, TOL)
    lift = planar_pose(0.3, -0.8, -1.2, 0.2) @ planar_pose(-1.0, 0.0, 0.0)  # moves TSC to (0.3, −0.8) yawed
    cube = cube_step(cube, lift @ TSE, 1.0, 1.0, TCE, TOL)
    held = cube.pose
    released = cube_step(cube, lift @ TSE, 1.0, 0.0, TCE, TOL)
    assert not released.attached and released.released and released.grasped_ever
    assert released.pose[2, 3] == pytest.approx(0.025, abs=1e-15)  # centre at CUBE_SIZE/2
    np.testing.assert_allclose(released.pose[:2, 3], held[:2, 3], atol=1e-15)
    assert yaw_of(released.pose) == pytest.approx(yaw_of(held), abs=1e-12)
    assert yaw_of(released.pose) == pytest.approx(-1.2, abs=1e-12)
    np.testing.assert_allclose(released.pose[:3, 2], [0, 0, 1], atol=1e-15)  # flat on the floor


def test_released_cube_stays_put_when_the_hand_moves_away() -> None:
    cube = cube_step(CubeState(TSC), TSE, 0.0, 1.0, TCE, TOL)
    cube = cube_step(cube, TSE, 1.0, 0.0, TCE, TOL)
    after = cube_step(cube, planar_pose(0, 0, 0, 0.4) @ TSE, 0.0, 0.0, TCE, TOL)
    np.testing.assert_array_equal(after.pose, cube.pose)


def test_settle_on_floor_of_a_tilted_cube_uses_the_x_axis_heading() -> None:
    # A cube tipped 0.3 rad about x and yawed 0.7 rad lands flat, yaw 0.7 (heading of x_c).
    tilted = planar_pose(0.1, 0.2, 0.7, 0.4) @ rp_to_trans(exp3([0.3, 0, 0]), np.zeros(3))
    flat = settle_on_floor(tilted)
    np.testing.assert_allclose(flat, planar_pose(0.1, 0.2, 0.7, CUBE_SIZE / 2), atol=1e-15)
    assert math.isclose(yaw_of(flat), 0.7, abs_tol=1e-12)
