"""SE(3) exp/log: round trips, every branch (θ ≈ 0, θ ≈ π, generic), modern_robotics as an oracle."""

from __future__ import annotations

import math

import modern_robotics as mr
import numpy as np
import pytest
import scipy.linalg

from youbot_core.errors import InputError
from youbot_core.se3 import (
    NEAR_PI,
    SERIES_ANGLE,
    SMALL_ANGLE,
    adjoint,
    as_se3,
    exp3,
    exp3_along,
    exp6,
    exp6_along,
    log3,
    log6,
    one_minus_cos,
    rp_to_trans,
    skew,
    trans_inv,
    twist_matrix,
    x_minus_sin,
)

RNG_SEED = 20240611
#: An axis with no zero component: the near-π branch must not rely on an axis-aligned ω̂.
AXIS = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)


def random_rotations(n: int, rng: np.random.Generator, max_angle: float = math.pi) -> list[np.ndarray]:
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = rng.uniform(0.0, max_angle, size=n)
    return [a * t for a, t in zip(axes, angles)]


# --- exp3 -------------------------------------------------------------------------------------


def test_exp3_generic_branch_is_rodrigues_quarter_turn_about_z() -> None:
    # Rodrigues with θ = π/2, ω̂ = z: R = I + [z] + [z]² = [[0,-1,0],[1,0,0],[0,0,1]].
    np.testing.assert_allclose(exp3([0.0, 0.0, math.pi / 2]), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-9, 0.5 * SMALL_ANGLE])
def test_exp3_small_angle_branch_matches_closed_form(theta: float) -> None:
    # Below SMALL_ANGLE exp3 = I + [ω] + [ω]²/2; the exact sin θ/θ, (1−cos θ)/θ² differ by O(θ²)·θ.
    w = AXIS * theta
    exact = np.eye(3) + math.sin(theta) * skew(AXIS) + (1 - math.cos(theta)) * skew(AXIS) @ skew(AXIS)
    np.testing.assert_allclose(exp3(w), exact, atol=1e-17 + theta**3)


def test_exp3_is_continuous_across_the_small_angle_threshold() -> None:
    below, above = exp3(AXIS * SMALL_ANGLE * (1 - 1e-9)), exp3(AXIS * SMALL_ANGLE * (1 + 1e-9))
    # The two sides differ by the 1e-15 change in angle, not by a branch jump.
    np.testing.assert_allclose(below, above, atol=1e-14)


# --- log3 -------------------------------------------------------------------------------------


def test_log3_of_identity_is_zero() -> None:
    np.testing.assert_array_equal(log3(np.eye(3)), np.zeros(3))


@pytest.mark.parametrize("theta", [1e-12, 1e-9, 1e-7])
def test_log3_small_angle_branch_round_trips(theta: float) -> None:
    # θ < SMALL_ANGLE: log3 returns vee(R − Rᵀ)/2 = sin θ ω̂ ≈ θ ω̂ (error θ³/6, far below 1e-20 here).
    w = AXIS * theta
    np.testing.assert_allclose(log3(exp3(w)), w, rtol=1e-9, atol=1e-22)


def test_log3_generic_branch_round_trips_random_rotations() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for w in random_rotations(200, rng, max_angle=math.pi - 2 * NEAR_PI):
        np.testing.assert_allclose(log3(exp3(w)), w, atol=1e-12)


@pytest.mark.parametrize("eps", [1e-7, 1e-4, 0.5 * NEAR_PI])
def test_log3_near_pi_branch_round_trips_a_generic_axis(eps: float) -> None:
    # θ = π − eps lies in the near-π branch; the axis (1,2,3)/√14 is not axis-aligned, so reading
    # ω̂ off (R + I) alone would be wrong by O(eps). Expected: exactly ω̂(π − eps).
    w = AXIS * (math.pi - eps)
    np.testing.assert_allclose(log3(exp3(w)), w, atol=1e-13)


def test_log3_at_exactly_pi_returns_a_valid_log() -> None:
    # At θ = π the sign of ω̂ is ambiguous (R(π ω̂) = R(−π ω̂)); either is right, but the
    # angle must be π and exp3 of the answer must give R back.
    R = exp3(AXIS * math.pi)
    w = log3(R)
    assert np.linalg.norm(w) == pytest.approx(math.pi, abs=1e-12)
    assert abs(abs(float(w @ AXIS)) - math.pi) < 1e-12
    np.testing.assert_allclose(exp3(w), R, atol=1e-14)


def test_log3_at_pi_about_z_is_pi_times_z() -> None:
    # diag(−1, −1, 1) is the half turn about z.
    w = log3(np.diag([-1.0, -1.0, 1.0]))
    np.testing.assert_allclose(np.abs(w), [0, 0, math.pi], atol=1e-15)


def test_modern_robotics_log3_is_wrong_just_below_pi_and_ours_is_right() -> None:
    # θ = π − 1e-7 about z: MR's arccos((tr R − 1)/2) loses it and falls into its θ = π branch,
    # which returns the wrong angle ~3.18 rad. Ours: π − 1e-7 = 3.14159255...
    R = exp3([0.0, 0.0, math.pi - 1e-7])
    theirs = float(np.linalg.norm(mr.so3ToVec(mr.MatrixLog3(R))))
    ours = float(np.linalg.norm(log3(R)))
    assert theirs == pytest.approx(3.18, abs=0.01)
    assert ours == pytest.approx(math.pi - 1e-7, abs=1e-14)


def test_log3_branches_are_continuous_across_near_pi_threshold() -> None:
    eps_in, eps_out = NEAR_PI * (1 - 1e-6), NEAR_PI * (1 + 1e-6)
    w_in, w_out = log3(exp3(AXIS * (math.pi - eps_in))), log3(exp3(AXIS * (math.pi - eps_out)))
    # The true logs differ by AXIS·2e-9; a branch jump would show up far above that.
    np.testing.assert_allclose(w_in - w_out, AXIS * (eps_out - eps_in), atol=1e-11)


# --- exp6 / log6 --------------------------------------------------------------------------------


def test_exp6_pure_translation_branch() -> None:
    # ω = 0: exp([0, v]) = (I, v).
    np.testing.assert_array_equal(exp6(np.array([0, 0, 0, 1.0, 2.0, 3.0])), rp_to_trans(np.eye(3), [1, 2, 3]))


def test_exp6_generic_branch_quarter_turn_with_translation() -> None:
    # ω̂ = z, θ = π/2, vθ = x so v = (2/π)x. p = (θI + (1 − cos θ)[z] + (θ − sin θ)[z]²)v
    # = (2/π)(θx + y − (θ − 1)x) = (2/π)(1, 1, 0), using [z]x = y and [z]²x = −x.
    T = exp6(np.array([0, 0, math.pi / 2, 1.0, 0, 0]))
    np.testing.assert_allclose(T[:3, 3], [2 / math.pi, 2 / math.pi, 0.0], atol=1e-15)
    np.testing.assert_allclose(T[:3, :3], exp3([0, 0, math.pi / 2]), atol=1e-15)


@pytest.mark.parametrize("theta", [1e-12, 1e-9, 0.5 * SMALL_ANGLE])
def test_exp6_log6_small_rotation_branch_round_trips(theta: float) -> None:
    s = np.concatenate([AXIS * theta, [0.3, -0.2, 0.1]])
    np.testing.assert_allclose(log6(exp6(s)), s, atol=1e-15)


def test_log6_pure_translation_branch() -> None:
    np.testing.assert_array_equal(log6(rp_to_trans(np.eye(3), [1.0, -2.0, 0.5])), [0, 0, 0, 1.0, -2.0, 0.5])


@pytest.mark.parametrize("eps", [1e-7, 1e-4, 0.0])
def test_log6_near_pi_round_trips_the_transform(eps: float) -> None:
    # Near π log6 inherits log3's branch; G⁻¹ stays regular (cot(θ/2) → 0). At eps = 0 the sign of
    # ω̂ is free, so compare exp6(log6(T)) with T rather than the coordinates.
    s = np.concatenate([AXIS * (math.pi - eps), [0.4, -0.1, 0.7]])
    T = exp6(s)
    np.testing.assert_allclose(exp6(log6(T)), T, atol=1e-13)
    if eps > 0:
        np.testing.assert_allclose(log6(T), s, atol=1e-12)


def test_exp6_log6_round_trip_random_twists() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for w in random_rotations(200, rng, max_angle=math.pi - 2 * NEAR_PI):
        s = np.concatenate([w, rng.uniform(-2, 2, size=3)])
        np.testing.assert_allclose(log6(exp6(s)), s, atol=1e-11)


# --- modern_robotics as an oracle on random inputs ------------------------------------------------


def test_exp3_exp6_agree_with_modern_robotics() -> None:
    rng = np.random.default_rng(RNG_SEED + 1)
    for w in random_rotations(100, rng):
        np.testing.assert_allclose(exp3(w), mr.MatrixExp3(mr.VecToso3(w)), atol=1e-13)
        s = np.concatenate([w, rng.uniform(-2, 2, size=3)])
        np.testing.assert_allclose(exp6(s), mr.MatrixExp6(mr.VecTose3(s)), atol=1e-12)


def test_log3_log6_agree_with_modern_robotics_away_from_pi() -> None:
    # MR is only trusted away from π (see above): angles up to π − 0.1.
    rng = np.random.default_rng(RNG_SEED + 2)
    for w in random_rotations(100, rng, max_angle=math.pi - 0.1):
        R = exp3(w)
        np.testing.assert_allclose(log3(R), mr.so3ToVec(mr.MatrixLog3(R)), atol=1e-10)
        T = rp_to_trans(R, rng.uniform(-2, 2, size=3))
        np.testing.assert_allclose(log6(T), mr.se3ToVec(mr.MatrixLog6(T)), atol=1e-9)


def test_twist_matrix_agrees_with_modern_robotics() -> None:
    s = np.array([0.1, -0.2, 0.3, 1.0, 2.0, -3.0])
    np.testing.assert_array_equal(twist_matrix(s), mr.VecTose3(s))


# --- adjoint and trans_inv --------------------------------------------------------------------------


def random_transform(rng: np.random.Generator) -> np.ndarray:
    return rp_to_trans(exp3(random_rotations(1, rng)[0]), rng.uniform(-2, 2, size=3))


# --- the whole path at once (exp3_along, exp6_along) -------------------------------------------

#: Path parameters as the trajectory uses them: 0, interior values, and 1.
PATH_S = np.concatenate([[0.0, 1e-9], np.linspace(0.0, 1.0, 37)[1:-1], [1.0 - 1e-12, 1.0]])


@pytest.mark.parametrize("theta", [0.0, 0.5 * SMALL_ANGLE, 2.0 * SMALL_ANGLE, 1.0, math.pi - 1e-7, math.pi])
def test_exp6_along_equals_exp6_of_each_scaled_twist(theta: float) -> None:
    """One exp6 per path parameter is the specification; both branches (‖ω‖ below and above the
    small-angle threshold) and a twist just short of π are covered."""
    twist = np.concatenate([AXIS * theta, [0.3, -1.2, 0.7]])
    along = exp6_along(twist, PATH_S)
    assert along.shape == (len(PATH_S), 4, 4)
    # exp6's own Taylor branch (θ s < SMALL_ANGLE) drops O(θ²) terms: ~1e-13 here.
    assert np.max(np.abs(along - np.array([exp6(twist * s) for s in PATH_S]))) < 1e-12
    # An independent oracle: scipy's Padé matrix exponential of [S]θ s.
    oracle = np.array([scipy.linalg.expm(twist_matrix(twist * s)) for s in PATH_S])
    assert np.max(np.abs(along - oracle)) < 1e-14


@pytest.mark.parametrize("theta", [2.0 * SMALL_ANGLE, 1e-5, 1e-3, SERIES_ANGLE * (1 - 1e-12), SERIES_ANGLE * (1 + 1e-12)])
def test_exp6_keeps_full_precision_for_a_small_rotation_with_a_long_translation(theta: float) -> None:
    """v/θ is large here, so 1 − cos θ and θ − sin θ must not cancel (the naive form is off by
    ~4e-11 at θ = 2e-6); both sides of the series threshold."""
    twist = np.concatenate([AXIS * theta, [0.3, -1.2, 0.7]])
    assert np.max(np.abs(exp6(twist) - scipy.linalg.expm(twist_matrix(twist)))) < 1e-15


@pytest.mark.parametrize("x", [0.0, 1e-8, 1e-3, SERIES_ANGLE * (1 - 1e-12), SERIES_ANGLE * (1 + 1e-12), 1.0, math.pi])
def test_x_minus_sin_and_one_minus_cos_agree_with_their_series(x: float) -> None:
    """Closed-form expectations: the series to 15 terms, summed smallest first. Below the
    threshold x − sin x keeps ~1e-15; just above it the direct difference loses log10(6/x²) ≈ 2.8
    digits to cancellation, which is why the threshold is where it is."""
    x_minus_sin_series = sum((-1) ** (k + 1) * x ** (2 * k + 1) / math.factorial(2 * k + 1) for k in range(15, 0, -1))
    one_minus_cos_series = sum((-1) ** (k + 1) * x ** (2 * k) / math.factorial(2 * k) for k in range(15, 0, -1))
    rel = 4e-15 if x < SERIES_ANGLE or x > 0.5 else 2e-13
    assert x_minus_sin(x) == pytest.approx(x_minus_sin_series, rel=rel, abs=1e-300)
    assert one_minus_cos(x) == pytest.approx(one_minus_cos_series, rel=4e-15, abs=1e-300)
    assert np.allclose(x_minus_sin(np.array([x, x])), x_minus_sin(x), rtol=0, atol=0)


@pytest.mark.parametrize("theta", [0.0, 0.5 * SMALL_ANGLE, 2.0 * SMALL_ANGLE, 2.0, math.pi])
def test_exp3_along_equals_exp3_of_each_scaled_rotation(theta: float) -> None:
    along = exp3_along(AXIS * theta, PATH_S)
    expected = np.array([exp3(AXIS * theta * s) for s in PATH_S])
    assert np.max(np.abs(along - expected)) < 1e-14


def test_exp6_along_ends_at_the_identity_and_the_full_twist() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for w in random_rotations(20, rng):
        twist = np.concatenate([w, rng.normal(size=3)])
        ends = exp6_along(twist, np.array([0.0, 1.0]))
        assert np.allclose(ends[0], np.eye(4), atol=1e-15)
        assert np.allclose(ends[1], mr.MatrixExp6(mr.VecTose3(twist)), atol=1e-12)


@pytest.mark.parametrize("s", [np.array([0.0, 1.5]), np.array([-0.1]), np.array([[0.5]]), np.array([np.nan])])
def test_exp_along_refuses_path_parameters_outside_0_1(s: np.ndarray) -> None:
    with pytest.raises(InputError, match=r"path parameters .* \[0, 1\]"):
        exp6_along(np.ones(6), s)
    with pytest.raises(InputError, match=r"path parameters .* \[0, 1\]"):
        exp3_along(np.ones(3), s)


def test_trans_inv_is_the_inverse_and_matches_modern_robotics() -> None:
    rng = np.random.default_rng(RNG_SEED + 3)
    for _ in range(50):
        T = random_transform(rng)
        np.testing.assert_allclose(trans_inv(T) @ T, np.eye(4), atol=1e-14)
        np.testing.assert_allclose(trans_inv(T), mr.TransInv(T), atol=1e-15)


def test_adjoint_maps_twists_like_conjugation() -> None:
    # Defining identity: [Ad_T V] = T [V] T⁻¹.
    rng = np.random.default_rng(RNG_SEED + 4)
    for _ in range(50):
        T, V = random_transform(rng), rng.normal(size=6)
        np.testing.assert_allclose(twist_matrix(adjoint(T) @ V), T @ twist_matrix(V) @ trans_inv(T), atol=1e-13)
        np.testing.assert_allclose(adjoint(T), mr.Adjoint(T), atol=1e-15)


def test_adjoint_is_a_homomorphism() -> None:
    # Ad_{T1 T2} = Ad_{T1} Ad_{T2}, and Ad_{T⁻¹} = Ad_T⁻¹.
    rng = np.random.default_rng(RNG_SEED + 5)
    T1, T2 = random_transform(rng), random_transform(rng)
    np.testing.assert_allclose(adjoint(T1 @ T2), adjoint(T1) @ adjoint(T2), atol=1e-13)
    np.testing.assert_allclose(adjoint(trans_inv(T1)), np.linalg.inv(adjoint(T1)), atol=1e-12)


# --- as_se3 -------------------------------------------------------------------------------------------


def test_as_se3_accepts_a_valid_transform() -> None:
    T = exp6(np.array([0.1, 0.2, 0.3, 1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(as_se3(T), T)


@pytest.mark.parametrize(
    ("matrix", "fragment"),
    [
        (np.eye(3), "must be a 4x4 matrix, got shape (3, 3)"),
        ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]], "bottom row is [0.0, 0.0, 1.0, 1.0]"),
        (np.diag([2.0, 1.0, 1.0, 1.0]), "not orthonormal and right-handed"),
        (np.diag([-1.0, 1.0, 1.0, 1.0]), "det = -1"),  # a reflection: orthonormal but left-handed
        (np.full((4, 4), np.nan), "contains NaN or inf"),
        ("not a matrix", "must be a 4x4 numeric matrix"),
    ],
)
def test_as_se3_rejects_non_se3_naming_the_value(matrix: object, fragment: str) -> None:
    with pytest.raises(InputError) as info:
        as_se3(matrix, "tsc_initial")
    assert "tsc_initial" in str(info.value)
    assert fragment in str(info.value)
