"""NextState: the capstone's published figures, each mecanum odometry branch, Euler steps, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from youbot_core import InputError, next_state
from youbot_core.mecanum import SMALL_ROTATION, body_displacement, body_twist, f_matrix, odometry_step, wheel_speeds
from youbot_core.model import HALF_LENGTH_L, HALF_WIDTH_W, WHEEL_RADIUS_R

R, L, W = WHEEL_RADIUS_R, HALF_LENGTH_L, HALF_WIDTH_W


def drive(u: tuple[float, float, float, float], max_speed: object = 20.0, steps: int = 100) -> np.ndarray:
    """100 steps of dt = 0.01 s from the zero configuration with the arm still."""
    q = np.zeros(12)
    for _ in range(steps):
        q = next_state(q, [0, 0, 0, 0, 0, *u], 0.01, max_speed)
    return q


# --- the capstone's published figures ---------------------------------------------------------------


def test_all_wheels_forward_drives_x() -> None:
    # V_b = F u = (0, r·10, 0) = (0, 0.475, 0) m/s for 1 s: x = 0.475 m.
    q = drive((10, 10, 10, 10))
    np.testing.assert_allclose(q[:3], [0.0, 0.475, 0.0], atol=1e-12)


def test_alternating_wheels_drive_sideways() -> None:
    # V_b = (r/4)(0, 0, 40) = (0, 0, 0.475) m/s: y = 0.475 m.
    q = drive((-10, 10, -10, 10))
    np.testing.assert_allclose(q[:3], [0.0, 0.0, 0.475], atol=1e-12)


def test_left_back_right_forward_spins_in_place() -> None:
    # ω_bz = (r/4)·40/(l + w) = 0.475/0.385 = 1.2338 rad/s for 1 s, no translation.
    q = drive((-10, 10, 10, -10))
    assert q[0] == pytest.approx(0.475 / 0.385, abs=1e-12)
    assert q[0] == pytest.approx(1.2338, abs=5e-5)
    np.testing.assert_allclose(q[1:3], [0.0, 0.0], atol=1e-12)


def test_speed_limit_halves_the_distance() -> None:
    # u clipped from 10 to 5 rad/s: x = 0.475 / 2 = 0.2375 m.
    q = drive((10, 10, 10, 10), max_speed=5.0)
    assert q[1] == pytest.approx(0.2375, abs=1e-12)


def test_max_speed_as_a_9_vector_clips_each_component() -> None:
    # Limits: θ̇1 to 0.5, every wheel to 5. One step of dt = 0.1: θ1 = 0.05, θ2 = 0.3 (unclipped),
    # wheels at 0.5 rad, x = r·5·0.1 = 0.02375 m.
    limits = [0.5, 10, 10, 10, 10, 5, 5, 5, 5]
    q = next_state(np.zeros(12), [2, 3, 0, 0, 0, 10, 10, 10, 10], 0.1, limits)
    np.testing.assert_allclose(q[3:8], [0.05, 0.3, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(q[8:], [0.5] * 4, atol=1e-15)
    assert q[1] == pytest.approx(R * 5 * 0.1, abs=1e-15)


def test_negative_speeds_clip_symmetrically() -> None:
    q = next_state(np.zeros(12), [-9, 0, 0, 0, 0, 0, 0, 0, 0], 0.1, 2.0)
    assert q[3] == pytest.approx(-0.2, abs=1e-15)  # −2 rad/s · 0.1 s


# --- Euler steps of the arm and wheels --------------------------------------------------------------


def test_arm_and_wheels_take_a_first_order_euler_step() -> None:
    # θ_{k+1} = θ_k + θ̇ dt; w_{k+1} = w_k + u dt, with dt = 0.02.
    q0 = np.array([0.1, 0.2, 0.3, 0.1, -0.2, -0.5, -1.0, 0.3, 1.0, 2.0, 3.0, 4.0])
    controls = np.array([1.0, -2.0, 0.5, 0.25, -1.0, 3.0, -3.0, 2.0, -2.0])
    q = next_state(q0, controls, 0.02, 10.0)
    np.testing.assert_allclose(q[3:8], q0[3:8] + controls[:5] * 0.02, atol=1e-15)
    np.testing.assert_allclose(q[8:], q0[8:] + controls[5:] * 0.02, atol=1e-15)


def test_chassis_moves_in_its_own_heading() -> None:
    # φ = π/2: driving forward in {b} moves along +y_s. One step, u = 10, dt = 0.01: Δy = 0.00475 m.
    q0 = np.zeros(12)
    q0[0] = math.pi / 2
    q = next_state(q0, [0, 0, 0, 0, 0, 10, 10, 10, 10], 0.01, 20.0)
    np.testing.assert_allclose(q[:3], [math.pi / 2, 0.0, 0.00475], atol=1e-15)


def test_arm_speeds_do_not_move_the_chassis() -> None:
    q = next_state(np.zeros(12), [1, 1, 1, 1, 1, 0, 0, 0, 0], 0.01, 5.0)
    np.testing.assert_array_equal(q[:3], [0, 0, 0])


# --- mecanum kinematics and odometry branches ---------------------------------------------------------


def test_f_matrix_is_the_issue_formula() -> None:
    # F = (r/4)·[[−1/(l+w), 1/(l+w), 1/(l+w), −1/(l+w)], [1,1,1,1], [−1,1,−1,1]].
    k = 1 / (L + W)
    expected = (R / 4) * np.array([[-k, k, k, -k], [1, 1, 1, 1], [-1, 1, -1, 1]])
    np.testing.assert_allclose(f_matrix(), expected, atol=1e-16)


def test_wheel_speeds_invert_body_twist() -> None:
    # F H(0) = I₃: any planar twist survives the round trip.
    twist = np.array([0.3, -0.7, 0.2])
    np.testing.assert_allclose(body_twist(wheel_speeds(twist)), twist, atol=1e-14)


def test_small_rotation_branch_is_the_first_order_arc() -> None:
    # |ω| < SMALL_ROTATION: Δq_b = (ω, vx − vy·ω/2, vy + vx·ω/2); at ω = 0 a straight line.
    w = 0.5 * SMALL_ROTATION
    np.testing.assert_array_equal(body_displacement([w, 0.2, -0.1]), [w, 0.2 + 0.05 * w, -0.1 + 0.1 * w])
    np.testing.assert_array_equal(body_displacement([0.0, 0.2, -0.1]), [0.0, 0.2, -0.1])


def test_arc_branch_matches_the_closed_form() -> None:
    # MR eq. 13.35 with ω = π/2, vx = 1, vy = 0: a quarter circle of radius 2/π,
    # Δx = sin ω/ω = 2/π, Δy = (1 − cos ω)/ω = 2/π.
    np.testing.assert_allclose(body_displacement([math.pi / 2, 1.0, 0.0]), [math.pi / 2, 2 / math.pi, 2 / math.pi],
                               atol=1e-15)
    # ω = π/2, vx = 0, vy = 1: Δx = (cos ω − 1)/ω = −2/π, Δy = sin ω/ω = 2/π.
    np.testing.assert_allclose(body_displacement([math.pi / 2, 0.0, 1.0]), [math.pi / 2, -2 / math.pi, 2 / math.pi],
                               atol=1e-15)


def test_pure_spin_does_not_translate() -> None:
    np.testing.assert_allclose(body_displacement([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0], atol=1e-16)


def test_odometry_is_continuous_across_the_small_rotation_threshold() -> None:
    # Either side of the threshold (a few ulp apart) the two branches differ by O(ω²·v) ≈ 1e-18:
    # nothing but rounding. Δy ≈ vx·ω/2 = 5e-10 is kept on both sides.
    eps = np.finfo(float).eps
    below = body_displacement([SMALL_ROTATION * (1 - 4 * eps), 1.0, 0.5])
    above = body_displacement([SMALL_ROTATION * (1 + 4 * eps), 1.0, 0.5])
    np.testing.assert_allclose(below, above, rtol=0, atol=1e-15)
    assert above[2] - 0.5 == pytest.approx(0.5e-9, rel=1e-6)


def test_odometry_step_rotates_the_body_displacement_into_the_floor_frame() -> None:
    # φ = π/2 and a pure sideways (+y_b) motion of 1 rad per wheel (−1, 1, −1, 1):
    # Δy_b = r·4/4 = 0.0475 along +y_b, which is −x_s.
    q = odometry_step(np.array([math.pi / 2, 0.0, 0.0]), np.array([-1.0, 1.0, -1.0, 1.0]))
    np.testing.assert_allclose(q, [math.pi / 2, -0.0475, 0.0], atol=1e-15)


# --- bad input ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("config", "controls", "dt", "max_speed", "fragment"),
    [
        (np.full(12, np.nan), np.zeros(9), 0.01, 10.0, "config contains NaN"),
        (np.zeros(12), [np.nan] + [0] * 8, 0.01, 10.0, "controls contains NaN"),
        (np.zeros(11), np.zeros(9), 0.01, 10.0, "config must have 12 values, got 11"),
        (np.zeros(12), np.zeros(8), 0.01, 10.0, "controls must have 9 values, got 8"),
        (np.zeros(12), np.zeros(9), 0.0, 10.0, "dt must be > 0, got 0.0"),
        (np.zeros(12), np.zeros(9), -0.01, 10.0, "dt must be > 0, got -0.01"),
        (np.zeros(12), np.zeros(9), float("nan"), 10.0, "dt must be > 0"),
        (np.zeros(12), np.zeros(9), 0.01, [1.0] * 8, "max_speed must have 9 values, got 8"),
        (np.zeros(12), np.zeros(9), 0.01, 0.0, "max_speed must be > 0"),
    ],
)
def test_bad_input_raises_input_error_naming_the_value(config, controls, dt, max_speed, fragment: str) -> None:
    with pytest.raises(InputError) as info:
        next_state(config, controls, dt, max_speed)
    assert fragment in str(info.value)
