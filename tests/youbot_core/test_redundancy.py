"""The redundancy resolution the product runs with: a weighted pseudoinverse (the base carries the
arm), a null-space posture task (the arm unfolds toward mid-range), and joint-limit holds that let
a joint outside its range come back. The capstone's plain law is the special case w = 1, k = 0."""

from __future__ import annotations


import numpy as np
import pytest

from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.control import column_scale, feedback_control, range_excess
from youbot_core.mecanum import f_matrix, h0_matrix
from youbot_core.model import DEFAULT_JOINT_LIMITS, end_effector_pose
from youbot_core.se3 import exp6
from youbot_core.simulate import simulate
from youbot_core.task import random_task

Q = np.array([0.3, -0.3, 0.2, 0.1, -0.2, -0.6, -1.4, 0.2, 0.0, 0.0, 0.0, 0.0])
XD = end_effector_pose(Q) @ exp6(np.array([0.05, -0.02, 0.03, 0.01, 0.02, -0.03]))
WIDE = np.array([[-10.0, 10.0]] * 5)  # no joint is ever held; the posture target is θ = 0
XN = XD @ exp6(np.array([0.001, 0.0, -0.002, 0.003, 0.0, 0.001]))


def je_times(fb) -> np.ndarray:
    """The twist J_e·(u, θ̇) that a FeedbackResult's speeds produce (J_e columns: u then θ̇)."""
    return fb.je @ np.concatenate([fb.controls[5:], fb.controls[:5]])


def test_the_null_space_posture_task_adds_no_end_effector_twist() -> None:
    plain = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=30.0, joint_limits=None)
    posture = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=30.0, posture_gain=3.0,
                               joint_limits=WIDE)  # wide: no hold; mid-range 0
    assert not np.allclose(plain.controls, posture.controls)  # the arm moves differently...
    np.testing.assert_allclose(je_times(posture), je_times(plain), atol=1e-9)  # ...for the same twist
    np.testing.assert_allclose(je_times(plain), plain.v, atol=1e-9)  # which is V (J_e full rank here)


def test_posture_motion_is_scaled_so_no_speed_passes_its_limit() -> None:
    limits = np.array([4.0] * 5 + [20.0] * 4)
    plain = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=30.0)
    assert np.all(np.abs(plain.controls) <= limits)
    for gain in (3.0, 300.0):  # 300/s would ask for far more than 4 rad/s of posture motion
        fb = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=30.0, posture_gain=gain,
                              joint_limits=WIDE, max_speed=limits)
        assert np.all(np.abs(fb.controls) <= limits + 1e-12)
        np.testing.assert_allclose(je_times(fb), je_times(plain), atol=1e-9)


def test_speed_scaling_keeps_the_twist_direction_where_clipping_bends_it() -> None:
    """A reference far away asks for more than the limits: ``scale`` shortens the twist, ``clip`` bends it."""
    limits = np.array([4.0] * 5 + [20.0] * 4)
    far = end_effector_pose(Q) @ exp6(np.array([0.6, -0.4, 0.5, 0.5, 0.8, -0.6]))
    free = feedback_control(Q, far, far, 40.0, 0.0, 0.01, wheel_weight=30.0, posture_gain=3.0, joint_limits=WIDE)
    worst = float(np.max(np.abs(free.controls) / limits))
    assert worst > 2.0  # the unscaled command is far above the limits
    scaled = feedback_control(Q, far, far, 40.0, 0.0, 0.01, wheel_weight=30.0, posture_gain=3.0, joint_limits=WIDE,
                              max_speed=limits, speed_limiting="scale")
    # The posture motion alone never pushes a speed past a limit; what is left is the task motion.
    assert scaled.speed_scale < 1.0 and np.max(np.abs(scaled.controls) / limits) == pytest.approx(1.0, abs=1e-12)
    twist = je_times(scaled)
    np.testing.assert_allclose(twist, scaled.speed_scale * scaled.v, rtol=0, atol=1e-9)  # V's direction, shorter
    # Clipping each speed of the same command (as NextState does) turns the twist away from V.
    unscaled = feedback_control(Q, far, far, 40.0, 0.0, 0.01, wheel_weight=30.0, posture_gain=3.0, joint_limits=WIDE,
                                max_speed=limits)
    clipped = unscaled.je @ np.concatenate([np.clip(unscaled.controls, -limits, limits)[5:],
                                            np.clip(unscaled.controls, -limits, limits)[:5]])
    cosine = clipped @ unscaled.v / (np.linalg.norm(clipped) * np.linalg.norm(unscaled.v))
    assert cosine < 0.999


def test_weighted_wheel_speeds_stay_in_the_range_of_h0_so_the_twist_round_trip_is_exact() -> None:
    fb = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=30.0, posture_gain=3.0,
                          joint_limits=DEFAULT_JOINT_LIMITS)
    u = fb.controls[5:]
    np.testing.assert_allclose(h0_matrix() @ (f_matrix() @ u), u, atol=1e-9)


def test_a_heavier_wheel_weight_moves_the_base_more_and_the_arm_less() -> None:
    light = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=1.0)
    heavy = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=30.0)
    assert np.linalg.norm(heavy.controls[:5]) < np.linalg.norm(light.controls[:5])
    assert np.linalg.norm(heavy.controls[5:]) > np.linalg.norm(light.controls[5:])


def test_a_joint_outside_its_range_may_move_back_but_not_further_out() -> None:
    # θ3 = θ4 = 0 lies above the −0.2 upper limit (a straight elbow): range_excess is 0.2 each.
    np.testing.assert_allclose(range_excess(np.array([0.0, 0.0, 0.0, 0.0, 0.0]), DEFAULT_JOINT_LIMITS),
                               [0, 0, 0.2, 0.2, 0])
    start = SimConfig.from_file(shipped_config("default")).override("task", initial_config=[0.0] * 8)
    result = simulate(start)
    assert result.summary()["success"]
    thetas = result.configs[:, 3:8]
    excess = range_excess(thetas, DEFAULT_JOINT_LIMITS)
    assert np.all(np.diff(excess, axis=0) <= 1e-12)  # never further out...
    assert excess[-1].max() == 0.0  # ...and back inside by the end


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_random_tasks_from_random_starts_succeed(seed) -> None:
    """Tasks nobody tuned for (youbot_core.task.random_task: cube start and goal anywhere in a 4 m
    square, any yaw, a random robot start). Benchmark B7 runs many more of them, with the product's
    law against the textbook's; these three are placed by the product's."""
    cfg = SimConfig.from_file(shipped_config("default")).override("task", **random_task(np.random.default_rng(seed)))
    s = simulate(cfg).summary()
    assert s["success"], s
    assert s["cube_goal_position_error_m"] <= 0.01 and s["cube_goal_yaw_error_rad"] <= 0.0349


# --- optimality: the weighted solve is the minimum of its weighted norm, not just a solution ---------------


def _speeds(fb) -> np.ndarray:
    """A FeedbackResult's speeds in J_e's column order (u1..u4, θ̇1..θ̇5)."""
    return np.concatenate([fb.controls[5:], fb.controls[:5]])


def _null_space(je: np.ndarray) -> np.ndarray:
    """(9, 3): an orthonormal basis of J_e's null space (J_e has full row rank here)."""
    _, s, vt = np.linalg.svd(je)
    assert s[-1] > 1e-3 * s[0]
    return vt[6:].T


@pytest.mark.parametrize("w", [1.0, 30.0])
def test_the_weighted_solution_is_the_closed_form_weighted_least_norm_solution(w: float) -> None:
    # min ‖S⁻¹x‖ subject to J x = V has the closed form x* = S² Jᵀ (J S² Jᵀ)⁻¹ V (Lagrange multipliers).
    fb = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=w)
    S2 = np.diag(column_scale(w) ** 2)
    expected = S2 @ fb.je.T @ np.linalg.solve(fb.je @ S2 @ fb.je.T, fb.v)
    np.testing.assert_allclose(_speeds(fb), expected, atol=1e-9, rtol=0)


def test_no_other_solution_has_a_smaller_weighted_norm() -> None:
    # Every other solution is x + N c (N spans null(J_e)); its weighted norm ‖S⁻¹(x + N c)‖ is larger.
    w = 30.0
    fb = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=w)
    x, N, s_inv = _speeds(fb), _null_space(fb.je), 1.0 / column_scale(w)
    best = np.linalg.norm(s_inv * x)
    rng = np.random.default_rng(4)
    for _ in range(200):
        other = x + N @ rng.normal(scale=10.0 ** rng.uniform(-4, 0), size=3)
        np.testing.assert_allclose(fb.je @ other, fb.v, atol=1e-9)  # also a solution...
        assert np.linalg.norm(s_inv * other) > best  # ...with a larger weighted norm
    # The plain pinv's solution is one of them: smaller in the plain norm, larger in the weighted one.
    plain = _speeds(feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=1.0))
    assert np.linalg.norm(plain) < np.linalg.norm(x) and np.linalg.norm(s_inv * plain) > best


def test_the_posture_solution_is_the_solution_closest_to_the_preferred_speeds() -> None:
    # With no speed limit in the way (α = 1), x = argmin ‖S⁻¹(x − θ̇₀)‖ subject to J x = V:
    # x = θ̇₀ + S² Jᵀ (J S² Jᵀ)⁻¹ (V − J θ̇₀).
    from youbot_core.control import posture_rates

    w, k = 30.0, 3.0
    fb = feedback_control(Q, XD, XN, 2.0, 0.0, 0.01, wheel_weight=w, posture_gain=k, joint_limits=WIDE)
    assert fb.posture_scale == 1.0 and fb.limited_joints == ()
    preferred = posture_rates(Q[3:8], WIDE, k)
    S2 = np.diag(column_scale(w) ** 2)
    expected = preferred + S2 @ fb.je.T @ np.linalg.solve(fb.je @ S2 @ fb.je.T, fb.v - fb.je @ preferred)
    x = _speeds(fb)
    np.testing.assert_allclose(x, expected, atol=1e-9, rtol=0)
    N, s_inv = _null_space(fb.je), 1.0 / column_scale(w)
    rng = np.random.default_rng(5)
    best = np.linalg.norm(s_inv * (x - preferred))
    for _ in range(100):
        other = x + N @ rng.normal(scale=0.1, size=3)
        assert np.linalg.norm(s_inv * (other - preferred)) > best
