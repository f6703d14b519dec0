"""FeedbackControl: the capstone's published test, an independent modern_robotics oracle, joint limits."""

from __future__ import annotations

import numpy as np
import modern_robotics as mr
import pytest

from youbot_core import InputError, feedback_control, next_state
from youbot_core.model import DEFAULT_JOINT_LIMITS

# The capstone's published FeedbackControl input.
CONFIG = np.array([0, 0, 0, 0, 0, 0.2, -1.6, 0])
XD = np.array([[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.5], [0, 0, 0, 1]], dtype=float)
XD_NEXT = np.array([[0, 0, 1, 0.6], [0, 1, 0, 0], [-1, 0, 0, 0.3], [0, 0, 0, 1]], dtype=float)
DT = 0.01

# --- an independent implementation from the constants and modern_robotics ------------------
# (test-only oracle: nothing below comes from youbot_core)
_L, _W, _R = 0.235, 0.15, 0.0475
_TB0 = np.array([[1, 0, 0, 0.1662], [0, 1, 0, 0], [0, 0, 1, 0.0026], [0, 0, 0, 1]], dtype=float)
_M0E = np.array([[1, 0, 0, 0.033], [0, 1, 0, 0], [0, 0, 1, 0.6546], [0, 0, 0, 1]], dtype=float)
_BLIST = np.array(
    [[0, 0, 1, 0, 0.033, 0], [0, -1, 0, -0.5076, 0, 0], [0, -1, 0, -0.3526, 0, 0], [0, -1, 0, -0.2176, 0, 0],
     [0, 0, 1, 0, 0, 0]],
    dtype=float,
).T
_F6 = np.zeros((6, 4))
_F6[2:5] = (_R / 4) * np.array(
    [[-1 / (_L + _W), 1 / (_L + _W), 1 / (_L + _W), -1 / (_L + _W)], [1, 1, 1, 1], [-1, 1, -1, 1]]
)


def oracle(config, xd, xd_next, kp, ki, dt, integral=np.zeros(6), rcond=1e-3):
    """The capstone's FeedbackControl written with modern_robotics: (u1..u4, θ̇1..θ̇5), V, Xerr, Je."""
    phi, x, y = config[:3]
    thetas = np.asarray(config[3:8], dtype=float)
    tsb = np.array([[np.cos(phi), -np.sin(phi), 0, x], [np.sin(phi), np.cos(phi), 0, y], [0, 0, 1, 0.0963],
                    [0, 0, 0, 1]])
    t0e = mr.FKinBody(_M0E, _BLIST, thetas)
    X = tsb @ _TB0 @ t0e
    xerr = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(X) @ xd))
    vd = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(xd) @ xd_next)) / dt
    integral = integral + xerr * dt
    v = mr.Adjoint(mr.TransInv(X) @ xd) @ vd + kp @ xerr + ki @ integral
    jbase = mr.Adjoint(mr.TransInv(t0e) @ mr.TransInv(_TB0)) @ _F6
    je = np.hstack([jbase, mr.JacobianBody(_BLIST, thetas)])
    return np.linalg.pinv(je, rcond=rcond) @ v, v, xerr, je


# --- the published capstone figures -----------------------------------------------------------------


@pytest.fixture(scope="module")
def open_loop():
    return feedback_control(CONFIG, XD, XD_NEXT, 0.0, 0.0, DT)


@pytest.fixture(scope="module")
def proportional():
    return feedback_control(CONFIG, XD, XD_NEXT, np.eye(6), np.zeros((6, 6)), DT)


def test_feedforward_twist_vd(open_loop) -> None:
    # X_d⁻¹X_d,next is a pure translation Rᵀ(p_next − p) = Rᵀ(0.1, 0, −0.2) = (0.2, 0, 0.1) m in {d}
    # per 0.01 s, so V_d = (0, 0, 0, 20, 0, 10).
    np.testing.assert_allclose(open_loop.vd, [0, 0, 0, 20, 0, 10], atol=1e-12)


def test_open_loop_commanded_twist(open_loop) -> None:
    np.testing.assert_allclose(open_loop.v, [0, 0, 0, 21.409, 0, 6.455], atol=5e-4)


def test_xerr(open_loop) -> None:
    np.testing.assert_allclose(open_loop.xerr, [0, 0.171, 0, 0.080, 0, 0.107], atol=5e-4)


def test_je_rows_to_three_decimals(open_loop) -> None:
    expected = np.array(
        [
            [0.030, -0.030, -0.030, 0.030, -0.985, 0, 0, 0, 0],
            [0, 0, 0, 0, 0, -1, -1, -1, 0],
            [-0.005, 0.005, 0.005, -0.005, 0.170, 0, 0, 0, 1],
            [0.002, 0.002, 0.002, 0.002, 0, -0.240, -0.214, -0.218, 0],
            [-0.024, 0.024, 0, 0, 0.221, 0, 0, 0, 0],
            [0.012, 0.012, 0.012, 0.012, 0, -0.288, -0.135, 0, 0],
        ]
    )
    np.testing.assert_allclose(open_loop.je, expected, atol=5e-4)


def test_open_loop_speeds_in_next_state_order(open_loop) -> None:
    # Published (u, θ̇) = (157.2 ×4, 0, −652.9, 1398.6, −745.7, 0); ours are (θ̇, u).
    np.testing.assert_allclose(open_loop.controls, [0, -652.9, 1398.6, -745.7, 0, 157.2, 157.2, 157.2, 157.2],
                               atol=0.05)


def test_kp_identity_commanded_twist(proportional) -> None:
    # V = open-loop V + I·X_err.
    np.testing.assert_allclose(proportional.v, [0, 0.171, 0, 21.488, 0, 6.562], atol=5e-4)


def test_kp_identity_speeds(proportional) -> None:
    np.testing.assert_allclose(proportional.controls, [0, -654.3, 1400.9, -746.8, 0, 157.5, 157.5, 157.5, 157.5],
                               atol=0.05)


def test_controls_realise_the_twist(open_loop) -> None:
    # Je has full row rank here, so Je·(u, θ̇) = V exactly.
    speeds = np.concatenate([open_loop.controls[5:], open_loop.controls[:5]])
    np.testing.assert_allclose(open_loop.je @ speeds, open_loop.v, atol=1e-9)


def test_extra_config_entries_are_ignored() -> None:
    # A full 12-vector (with wheel angles) gives the same step as the 8-vector.
    full = np.concatenate([CONFIG, [1.0, 2.0, 3.0, 4.0]])
    a, b = feedback_control(full, XD, XD_NEXT, 1.0, 0.0, DT), feedback_control(CONFIG, XD, XD_NEXT, 1.0, 0.0, DT)
    np.testing.assert_array_equal(a.controls, b.controls)


# --- the modern_robotics oracle ---------------------------------------------------------------------------


def test_published_case_matches_the_oracle_to_1e_9() -> None:
    r = feedback_control(CONFIG, XD, XD_NEXT, np.eye(6), 0.0, DT)
    speeds, v, xerr, je = oracle(CONFIG, XD, XD_NEXT, np.eye(6), np.zeros((6, 6)), DT)
    np.testing.assert_allclose(r.xerr, xerr, atol=1e-9)
    np.testing.assert_allclose(r.v, v, atol=1e-9)
    np.testing.assert_allclose(r.je, je, atol=1e-9)
    np.testing.assert_allclose(r.controls, np.concatenate([speeds[4:], speeds[:4]]), atol=1e-9)


def test_random_steps_match_the_oracle_to_1e_9() -> None:
    rng = np.random.default_rng(7)
    for _ in range(25):
        config = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-1.5, -0.3, 5)])
        X = _tse(config)
        xd = X @ mr.MatrixExp6(mr.VecTose3(rng.uniform(-0.3, 0.3, 6)))
        xd_next = xd @ mr.MatrixExp6(mr.VecTose3(rng.uniform(-0.01, 0.01, 6)))
        kp, ki = np.diag(rng.uniform(0, 5, 6)), np.diag(rng.uniform(0, 1, 6))
        integral = rng.uniform(-0.1, 0.1, 6)
        r = feedback_control(config, xd, xd_next, kp, ki, DT, integral)
        speeds, v, _, _ = oracle(config, xd, xd_next, kp, ki, DT, integral)
        np.testing.assert_allclose(r.v, v, atol=1e-9)
        np.testing.assert_allclose(r.controls, np.concatenate([speeds[4:], speeds[:4]]), atol=1e-9)


def _tse(config) -> np.ndarray:
    phi, x, y = config[:3]
    tsb = np.array([[np.cos(phi), -np.sin(phi), 0, x], [np.sin(phi), np.cos(phi), 0, y], [0, 0, 1, 0.0963],
                    [0, 0, 0, 1]])
    return tsb @ _TB0 @ mr.FKinBody(_M0E, _BLIST, np.asarray(config[3:8], dtype=float))


# --- gains and the integral ---------------------------------------------------------------------------------


def test_kp_as_a_6x6_matrix_weights_each_component() -> None:
    # V = V_open + diag(kp)·X_err: only components with a gain move.
    kp = np.diag([0, 2.0, 0, 0, 0, 3.0])
    base = feedback_control(CONFIG, XD, XD_NEXT, 0.0, 0.0, DT)
    r = feedback_control(CONFIG, XD, XD_NEXT, kp, 0.0, DT)
    np.testing.assert_allclose(r.v - base.v, kp @ base.xerr, atol=1e-12)


def test_ki_as_a_6x6_matrix_acts_on_the_integral() -> None:
    ki = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    prior = np.array([0.1, -0.2, 0.3, -0.4, 0.5, -0.6])
    base = feedback_control(CONFIG, XD, XD_NEXT, 0.0, 0.0, DT)
    r = feedback_control(CONFIG, XD, XD_NEXT, 0.0, ki, DT, prior)
    np.testing.assert_allclose(r.v - base.v, ki @ (prior + base.xerr * DT), atol=1e-12)


def test_integral_accumulates_xerr_dt() -> None:
    # Three calls at a fixed X_err: ∫ = 3·X_err·dt.
    integral = None
    for _ in range(3):
        r = feedback_control(CONFIG, XD, XD_NEXT, 0.0, 1.0, DT, integral)
        integral = r.integral
    np.testing.assert_allclose(integral, 3 * r.xerr * DT, atol=1e-15)


# --- joint-limit avoidance ------------------------------------------------------------------------------------


#: Wide enough for the published case's huge speeds (|θ̇3| = 1401 rad/s moves θ3 by 14 rad per step).
WIDE = np.array([[-100.0, 100.0]] * 5)


def test_no_joint_is_held_when_all_stay_inside_their_limits() -> None:
    free = feedback_control(CONFIG, XD, XD_NEXT, 1.0, 0.0, DT)
    r = feedback_control(CONFIG, XD, XD_NEXT, 1.0, 0.0, DT, joint_limits=WIDE)
    assert r.limited_joints == ()
    np.testing.assert_array_equal(r.controls, free.controls)


def test_a_joint_that_would_cross_its_limit_is_held() -> None:
    # Unlimited, θ̇2 = −654.3 rad/s takes θ2 from 0 to −6.5 rad in one step. With θ2 ≥ −1, joint 2
    # (index 1) is held: its Je column (u1..u4 first, so column 5) is zeroed and its speed is 0.
    limits = WIDE.copy()
    limits[1] = [-1.0, 1.0]
    r = feedback_control(CONFIG, XD, XD_NEXT, 1.0, 0.0, DT, joint_limits=limits)
    assert 1 in r.limited_joints
    np.testing.assert_array_equal(r.je[:, 5], np.zeros(6))
    assert r.controls[1] == 0.0
    nxt = CONFIG[3:8] + r.controls[:5] * DT
    assert np.all((limits[:, 0] <= nxt) & (nxt <= limits[:, 1]))


def test_the_other_joints_take_over_the_limited_joints_share() -> None:
    # With one column zeroed the remaining 8 still span the 6 twist directions, so Je·speeds = V.
    limits = WIDE.copy()
    limits[1] = [-1.0, 1.0]
    r = feedback_control(CONFIG, XD, XD_NEXT, 1.0, 0.0, DT, joint_limits=limits)
    speeds = np.concatenate([r.controls[5:], r.controls[:5]])
    np.testing.assert_allclose(r.je @ speeds, r.v, atol=1e-8)


def test_a_joint_at_its_limit_pushed_outward_stays_put() -> None:
    # Default limits keep θ3 ≤ −0.2. Start exactly there and ask for the end-effector to pull back
    # 5 cm along −x_e: unconstrained that straightens the elbow (θ̇3 > 0, past −0.2). θ3 must not move.
    config = np.array([0, 0, 0, 0, -0.5, -0.2, -1.0, 0])
    xd = _tse(config) @ mr.MatrixExp6(mr.VecTose3(np.array([0, 0, 0, -0.05, 0, 0])))
    free = feedback_control(config, xd, xd, 1.0, 0.0, DT)
    assert free.controls[2] > 0
    r = feedback_control(config, xd, xd, 1.0, 0.0, DT, joint_limits=DEFAULT_JOINT_LIMITS)
    assert r.limited_joints == (2,)
    np.testing.assert_array_equal(r.je[:, 4 + 2], np.zeros(6))
    assert r.controls[2] == 0.0
    q = next_state(np.concatenate([config, np.zeros(4)]), r.controls, DT, 1e6)
    assert q[5] == -0.2


# --- bad input -------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"config": [0, 0, 0]}, "config must have at least 8 values, got 3"),
        ({"config": [np.nan] * 8}, "config contains NaN"),
        ({"xd": np.eye(3)}, "xd must be a 4x4 matrix"),
        ({"xd_next": np.diag([1.0, 1.0, 2.0, 1.0])}, "xd_next is not in SE(3)"),
        ({"kp": np.eye(5)}, "kp must be a scalar or a 6x6 matrix, got shape (5, 5)"),
        ({"ki": float("nan")}, "ki contains NaN"),
        ({"dt": 0.0}, "dt must be > 0"),
        ({"integral": [0.0] * 5}, "integral must have 6 values, got 5"),
        ({"joint_limits": [[0.0, -1.0]] * 5}, "joint_limits must be a finite 5x2 array"),
    ],
)
def test_bad_input_raises_input_error(kwargs: dict, fragment: str) -> None:
    args = {"config": CONFIG, "xd": XD, "xd_next": XD_NEXT, "kp": 1.0, "ki": 0.0, "dt": DT, **kwargs}
    extra = {k: args.pop(k) for k in ("integral", "joint_limits") if k in args}
    with pytest.raises(InputError) as info:
        feedback_control(args["config"], args["xd"], args["xd_next"], args["kp"], args["ki"], args["dt"],
                         extra.get("integral"), joint_limits=extra.get("joint_limits"))
    assert fragment in str(info.value)
