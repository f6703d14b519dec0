"""FeedbackControl: feedforward + PI task-space control of the mobile manipulator.

    V = [Ad_{X⁻¹X_d}] V_d + K_p X_err + K_i ∫X_err dt
    (u, θ̇) = J_e⁺ V,   J_e = [J_base  J_arm],   J_base = [Ad_{T_0e⁻¹ T_b0⁻¹}] F6

with [V_d] = log(X_d⁻¹ X_d,next)/Δt and [X_err] = log(X⁻¹ X_d). Joint-limit avoidance
(as in the design thesis): when the step would carry an arm joint past a limit, that
joint's column of J_e is zeroed and the step is recomputed, so the joint stays put
and the rest of the robot takes over its share of the twist.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from youbot_core.errors import InputError
from youbot_core.mecanum import f6_matrix
from youbot_core.model import (
    DEFAULT_JOINT_LIMITS,
    N_ARM,
    N_WHEELS,
    T_B0,
    ChassisGeometry,
    arm_fk_and_jacobian,
    chassis_pose,
)
from youbot_core.declared_params import param
from youbot_core.fast import pinv_solve
from youbot_core.se3 import SE3, adjoint, as_se3, log6, trans_inv
from youbot_core.validate import finite_vector, gain_matrix, positive


#: T_b0⁻¹, constant.
_T_0B = trans_inv(T_B0)
#: F6 per chassis geometry (a frozen, hashable dataclass); callers never write to it.
_f6 = lru_cache(maxsize=8)(f6_matrix)


@dataclass(frozen=True)
class ControlConfig:
    """Gains, servo rate and limits of the task-space controller."""

    kp: float = param(2.0, "proportional gain on X_err, 1/s", ge=0.0)
    ki: float = param(0.0, "integral gain on ∫X_err, 1/s²", ge=0.0)
    k: int = param(1, "servo ticks (and reference rows) per 0.01 s: the loop runs at 100·k Hz", ge=1, le=100)
    # 5e-3, not the capstone's 1e-3: with the wheel columns weighted, a held elbow near its
    # stretched limit leaves a singular value of ~0.003·σ_max, which 1e-3 keeps and turns into
    # ±10 rad/s chatter; 5e-3 drops it (newtask and 36 of 36 random tasks succeed, against 34).
    pinv_tol: float = param(5e-3, "singular values of J_e below this times the largest are dropped", gt=0.0, lt=1.0)
    wheel_weight: float = param(
        30.0, "weighted pseudoinverse: wheel columns of J_e scaled by this (1 = the capstone's plain pinv)", gt=0.0)
    posture_gain: float = param(
        3.0, "null-space pull of the arm joints toward the middle of their limits, 1/s (0 = off)", ge=0.0)
    joint_limit_avoidance: bool = param(True, "zero a joint's J_e column when its next step would pass a limit")
    joint_lower: tuple = param(DEFAULT_JOINT_LIMITS[:, 0].tolist(), "arm joint lower limits θ1..θ5, rad", length=N_ARM)
    joint_upper: tuple = param(DEFAULT_JOINT_LIMITS[:, 1].tolist(), "arm joint upper limits θ1..θ5, rad", length=N_ARM)

    def __post_init__(self) -> None:
        for i, (lo, hi) in enumerate(zip(self.joint_lower, self.joint_upper)):
            if not lo < hi:
                raise InputError(
                    f"parameter 'control.joint_lower[{i}]' = {lo} must be below 'control.joint_upper[{i}]' = {hi}"
                )

    @property
    def joint_limits(self) -> NDArray[np.float64]:
        """(5, 2) array of (lower, upper) per arm joint, rad."""
        return np.column_stack([self.joint_lower, self.joint_upper])


@dataclass(frozen=True)
class FeedbackResult:
    """One FeedbackControl step.

    ``controls`` (9): θ̇1..θ̇5, u1..u4 (rad/s), NextState's order. ``xerr``, ``vd``, ``v``
    (6): twists (ω, v) in {e}. ``je`` (6×9): columns u1..u4 then θ1..θ5, as in the
    capstone (zeroed columns included). ``integral`` (6): ∫X_err dt after this step.
    ``limited_joints``: indices of arm joints held at their limits this step.
    """

    controls: NDArray[np.float64]
    xerr: NDArray[np.float64]
    vd: NDArray[np.float64]
    v: NDArray[np.float64]
    je: NDArray[np.float64]
    integral: NDArray[np.float64]
    limited_joints: tuple[int, ...] = ()


def _limits_array(joint_limits: ArrayLike | None) -> NDArray[np.float64] | None:
    if joint_limits is None:
        return None
    lim = np.asarray(joint_limits, dtype=float)
    if lim.shape != (N_ARM, 2) or not np.all(np.isfinite(lim)) or np.any(lim[:, 0] >= lim[:, 1]):
        raise InputError(f"joint_limits must be a finite 5x2 array of (lower, upper) with lower < upper, got {lim.tolist()}")
    return lim


def feedback_control(
    config: ArrayLike,
    xd: ArrayLike,
    xd_next: ArrayLike,
    kp: ArrayLike,
    ki: ArrayLike,
    dt: float,
    integral: ArrayLike | None = None,
    *,
    joint_limits: ArrayLike | None = None,
    pinv_tol: float = 1e-3,
    wheel_weight: float = 1.0,
    posture_gain: float = 0.0,
    max_speed: ArrayLike | None = None,
    geom: ChassisGeometry = ChassisGeometry(),
) -> FeedbackResult:
    """The capstone's FeedbackControl. ``config`` starts (φ, x, y, θ1..θ5); extra entries are ignored.

    ``kp``/``ki``: scalar or 6×6. ``dt``: servo period (s). ``integral``: ∫X_err so far
    (zeros if None). ``joint_limits``: (5, 2) lower/upper (rad) to avoid, or None.
    ``wheel_weight`` w: (u, θ̇) = S·pinv(J_e S)·V with S = diag(w, w, w, w, 1, …, 1), a weighted
    pseudoinverse that makes wheel motion 1/w² as costly. w = 1 (the default here) is the
    capstone's plain pinv(J_e)·V; the product runs with ControlConfig.wheel_weight = 30, which
    lets the base carry the arm to the work instead of stretching or folding the arm into its
    limits (on random tasks: 9 of 18 succeed at w = 1, 18 of 18 at w = 30).
    ``posture_gain`` k (needs ``joint_limits``): a secondary task in the null space of J_e,
    θ̇_0 = k (θ_mid − θ) toward the middle of each joint's range, so the redundant degrees of
    freedom unfold the arm instead of letting it drift into a folded or stretched trap; it
    does not change the end-effector twist. 0 (the default here) is the capstone's law; the
    product runs with ControlConfig.posture_gain = 3 (36 of 36 random tasks with random
    starts succeed, against 28 of 36 without; the price: a reference much faster than the
    default, 1 m/s, leaves too little time to converge before the grasp). ``max_speed`` (NextState's 9 limits, rad/s):
    the posture motion is scaled down so it never pushes a speed past its limit, where
    clipping would break the null-space property.

    The capstone's published test (Kp = Ki = 0):

    >>> Xd = [[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.5], [0, 0, 0, 1]]
    >>> Xn = [[0, 0, 1, 0.6], [0, 1, 0, 0], [-1, 0, 0, 0.3], [0, 0, 0, 1]]
    >>> r = feedback_control([0, 0, 0, 0, 0, 0.2, -1.6, 0], Xd, Xn, 0, 0, 0.01)
    >>> np.round(r.v, 3)
    array([ 0.   ,  0.   ,  0.   , 21.409,  0.   ,  6.455])
    """
    q = finite_vector(config, 3 + N_ARM, "config", at_least=True)
    Xd = as_se3(xd, "xd")
    Xd_next = as_se3(xd_next, "xd_next")
    Kp = gain_matrix(kp, "kp")
    Ki = gain_matrix(ki, "ki")
    dt = positive(dt, "dt")
    acc = np.zeros(6) if integral is None else finite_vector(integral, 6, "integral")
    limits = _limits_array(joint_limits)
    tol = positive(pinv_tol, "pinv_tol")
    weight = positive(wheel_weight, "wheel_weight")
    if not (posture_gain >= 0.0 and np.isfinite(posture_gain)):
        raise InputError(f"posture_gain must be a finite number >= 0, got {posture_gain!r}")
    speed_limits = None if max_speed is None else to_column_order(np.broadcast_to(
        np.asarray(max_speed, dtype=float), (N_ARM + N_WHEELS,)))
    return feedback_step(q, Xd, Xd_next, Kp, Ki, dt, acc, limits, tol, geom, weight, float(posture_gain), speed_limits)


def column_scale(wheel_weight: float) -> NDArray[np.float64]:
    """S = diag(w, w, w, w, 1, 1, 1, 1, 1) as a vector: the weighted pseudoinverse's column scale."""
    scale = np.ones(N_WHEELS + N_ARM)
    scale[:N_WHEELS] = wheel_weight
    return scale


def posture_rates(thetas: NDArray[np.float64], limits: NDArray[np.float64] | None,
                  gain: float) -> NDArray[np.float64]:
    """The preferred speeds (…, 9) for the null space: 0 for the wheels, k (θ_mid − θ) for the arm.

    >>> posture_rates(np.array([0.0, 0.0, -0.2, -0.2, 0.0]), DEFAULT_JOINT_LIMITS, 1.0)[4:].round(3)
    array([ 0.  , -0.2 , -1.2 , -0.79,  0.  ])
    """
    out = np.zeros(thetas.shape[:-1] + (N_WHEELS + N_ARM,))
    if limits is not None and gain > 0.0:
        out[..., N_WHEELS:] = gain * (limits.mean(axis=-1) - thetas)
    return out


def redundancy_solve(je: NDArray[np.float64], v: NDArray[np.float64], scale: NDArray[np.float64],
                     preferred: NDArray[np.float64], tol: float, solve,
                     limits: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """(u, θ̇) in J_e's column order: S·pinv(J S)·V, plus as much of the preferred speeds θ̇_0
    projected on the null space (in the weighted metric S) as ``limits`` leave room for. Works on stacks.

    The null-space part S (z0 − pinv(J S) J S z0), z0 = S⁻¹ θ̇_0, adds no end-effector twist, so
    it may be scaled by any α ∈ [0, 1]: α is the largest that keeps every speed within ``limits``
    (J_e column order, rad/s) where the plain solution is within them; None means α = 1. With
    θ̇_0 = 0 and S = I this is the capstone's pinv(J_e)·V.
    """
    js = je * scale
    speeds = scale * solve(js, v, tol)
    if not np.any(preferred):
        return speeds
    z0 = preferred / scale
    delta = scale * (z0 - solve(js, (js @ z0[..., None])[..., 0], tol))
    if limits is None:
        return speeds + delta
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(delta > 0, limits - speeds, -limits - speeds) / delta
    binding = (np.abs(speeds + delta) > limits) & (delta != 0)
    alpha = np.clip(np.min(np.where(binding, room, 1.0), axis=-1), 0.0, 1.0)
    return speeds + alpha[..., None] * delta


def to_column_order(max_speed: NDArray[np.float64]) -> NDArray[np.float64]:
    """NextState's (θ̇1..θ̇5, u1..u4) limits in J_e's column order (u1..u4, θ̇1..θ̇5)."""
    return np.concatenate([max_speed[N_ARM:], max_speed[:N_ARM]])


def range_excess(thetas: NDArray[np.float64], limits: NDArray[np.float64]) -> NDArray[np.float64]:
    """How far (rad) each joint is outside its [lower, upper] range; 0 inside. Works on stacks.

    A step is refused for a joint when it would increase this: inside the range that means
    crossing a limit, and a joint that starts outside (say θ3 = 0 > −0.2) may still move back.

    >>> range_excess(np.array([0.0, -0.5, 0.3]), np.array([[-1.0, 1.0], [-0.2, 0.2], [-0.2, 0.2]]))
    array([0. , 0.3, 0.1])
    """
    return np.maximum(np.maximum(limits[..., 0] - thetas, thetas - limits[..., 1]), 0.0)


def feedback_step(
    q: NDArray[np.float64],
    Xd: SE3,
    Xd_next: SE3,
    Kp: NDArray[np.float64],
    Ki: NDArray[np.float64],
    dt: float,
    integral: NDArray[np.float64],
    limits: NDArray[np.float64] | None,
    pinv_tol: float,
    geom: ChassisGeometry = ChassisGeometry(),
    wheel_weight: float = 1.0,
    posture_gain: float = 0.0,
    speed_limits: NDArray[np.float64] | None = None,
) -> FeedbackResult:
    """:func:`feedback_control` on inputs already validated (6×6 gains, (5, 2) limits or None).

    The servo loop's inner step: callers that build their inputs from a validated plan skip
    the checks, which cost about as much as the step itself.
    """
    thetas = q[3 : 3 + N_ARM]
    T0e, j_arm = arm_fk_and_jacobian(thetas)
    X = chassis_pose(q[0], q[1], q[2]) @ T_B0 @ T0e
    X_inv_Xd = trans_inv(X) @ Xd
    xerr = log6(X_inv_Xd)
    vd = log6(trans_inv(Xd) @ Xd_next) / dt
    acc = integral + xerr * dt
    v = adjoint(X_inv_Xd) @ vd + Kp @ xerr + Ki @ acc

    je = np.empty((6, N_WHEELS + N_ARM))
    je[:, :N_WHEELS] = adjoint(trans_inv(T0e) @ _T_0B) @ _f6(geom)
    je[:, N_WHEELS:] = j_arm
    scale = column_scale(wheel_weight)
    preferred = posture_rates(thetas, limits, posture_gain)
    speeds = redundancy_solve(je, v, scale, preferred, pinv_tol, pinv_solve, speed_limits)

    held: list[int] = []
    if limits is not None:
        # A zeroed column can only free others, but a changed solution may push another
        # joint out: repeat until the step respects every limit (at most N_ARM rounds).
        excess_now = range_excess(thetas, limits)
        for _ in range(N_ARM):
            leaving = range_excess(thetas + speeds[N_WHEELS:] * dt, limits) > excess_now
            out = [j for j in np.flatnonzero(leaving).tolist() if j not in held]
            if not out:
                break
            held.extend(out)
            je[:, [N_WHEELS + j for j in out]] = 0.0
            preferred[[N_WHEELS + j for j in out]] = 0.0  # a held joint stays put
            speeds = redundancy_solve(je, v, scale, preferred, pinv_tol, pinv_solve, speed_limits)
    controls = np.concatenate([speeds[N_WHEELS:], speeds[:N_WHEELS]])
    return FeedbackResult(controls, xerr, vd, v, je, acc, tuple(sorted(held)))
