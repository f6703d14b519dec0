"""FeedbackControl: feedforward + PI task-space control of the mobile manipulator (the readable reference).

    V = [Ad_{X⁻¹X_d}] V_d + K_p X_err + K_i ∫X_err dt
    (u, θ̇) = S·pinv(J_e S)·V + (null-space posture motion),   J_e = [J_base  J_arm]

with ∫X_err dt updated by the law's anti-windup (:meth:`ControlLaw.integrate`: none, the textbook
integral; a clamped integral, the product's default; or conditional integration),
[V_d] = log(X_d⁻¹ X_d,next)/Δt, [X_err] = log(X⁻¹ X_d), J_base = [Ad_{T_0e⁻¹ T_b0⁻¹}] F6 and
S = diag(w, w, w, w, 1, …, 1). Joint-limit avoidance (as in the design thesis): when the step would
carry an arm joint further outside its range, that joint's column of J_e is zeroed and the step is
recomputed, so the joint stays put and the rest of the robot takes over its share of the twist.

This module is the specification: plain numpy, one formula per function. Every entry point of
the product (``youbot-sim``, the batch sweep, the controller and plant nodes) steps through
:mod:`youbot_core.servo`, which runs the compiled kernel (:mod:`youbot_core.kernel`) and falls
back to :func:`feedback_step` here; the tests hold the kernel to this code.

**Two sets of defaults, each defined once.** :func:`feedback_control`'s keyword defaults are the
capstone's textbook law (``TEXTBOOK_*``: plain pinv with rcond 1e-3, no weighting, no posture task),
so the published capstone test values hold; :class:`ControlConfig`'s defaults, which the params
files, ``youbot-sim`` and the nodes use, are the product's (``PRODUCT_*``: 5e-3, 30, 3, a clamped
integral; the README sections "The controller" and "The integral, and anti-windup" say why, with the
benchmarks B7 and B8 that measure it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from youbot_core.declared_params import param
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
from youbot_core.se3 import SE3, adjoint, as_se3, log6, trans_inv
from youbot_core.trajectory import servo_period
from youbot_core.validate import finite_vector, gain_matrix, positive

if TYPE_CHECKING:  # only for the annotation: robot_plant does not import this module either
    from youbot_core.robot_plant import PlantConfig

#: The capstone's textbook law: pinv(J_e)·V with rcond 1e-3, no wheel weighting, no posture task.
TEXTBOOK_PINV_TOL = 1e-3
TEXTBOOK_WHEEL_WEIGHT = 1.0
TEXTBOOK_POSTURE_GAIN = 0.0
#: The product's law (ControlConfig's defaults). pinv_tol 5e-3, not 1e-3: with the wheel columns
#: weighted, a limited elbow near its stretched limit leaves a singular value of ~0.003·σ_max, which
#: 1e-3 keeps and turns into ±10 rad/s chatter; 5e-3 drops it.
PRODUCT_PINV_TOL = 5e-3
PRODUCT_WHEEL_WEIGHT = 30.0
PRODUCT_POSTURE_GAIN = 3.0

#: Anti-windup methods of the integral term (``control.anti_windup``): ``none`` is the textbook
#: ∫X_err dt; ``conditional`` integrates only on ticks where ‖X_err‖ ≤ ``integral_window``;
#: ``clamp`` integrates and then clips each component of ∫X_err to ±``integral_limit``.
ANTI_WINDUP = ("none", "conditional", "clamp")
TEXTBOOK_ANTI_WINDUP = "none"
PRODUCT_ANTI_WINDUP = "clamp"
#: ‖X_err‖ (mixed rad and m, like metrics.SETTLE_THRESHOLD) above which ``conditional`` holds the integral.
PRODUCT_INTEGRAL_WINDOW = 0.02
#: |∫X_err dt| per component (rad·s, m·s) that ``clamp`` allows.
PRODUCT_INTEGRAL_LIMIT = 0.01

#: How a command above NextState's speed limits is limited (``control.speed_limiting``): ``clip``
#: leaves it to the plant, which clips each speed to its limit (the capstone's NextState; it bends
#: the end-effector twist); ``scale`` scales the whole speed vector down by one factor first
#: (:func:`uniform_speed_scale`), which keeps the twist's direction and the null-space property.
SPEED_LIMITING = ("clip", "scale")
TEXTBOOK_SPEED_LIMITING = "clip"
PRODUCT_SPEED_LIMITING = "clip"


def textbook_overrides() -> dict:
    """``control.*`` values that turn the product's controller into the capstone's textbook law
    (plain pinv, rcond 1e-3, no posture task, the textbook integral): ``cfg.override("control", **...)``."""
    return {
        "pinv_tol": TEXTBOOK_PINV_TOL,
        "wheel_weight": TEXTBOOK_WHEEL_WEIGHT,
        "posture_gain": TEXTBOOK_POSTURE_GAIN,
        "anti_windup": TEXTBOOK_ANTI_WINDUP,
        "speed_limiting": TEXTBOOK_SPEED_LIMITING,
    }


#: T_b0⁻¹, constant.
T_0B = trans_inv(T_B0)


@dataclass(frozen=True)
class ControlConfig:
    """Gains, servo rate and limits of the task-space controller (the product's defaults).

    ``anti_windup`` defaults to ``clamp``: of the methods, benchmark B8 measures which gain pairs each
    places on the shipped and random tasks; ``none`` is the textbook integral (the overshoot config's).
    """

    # The upper bounds keep the twist finite (a gain of 1e307 overflows it); any gain past 1/dt is unstable anyway.
    kp: float = param(2.0, "proportional gain on X_err, 1/s", ge=0.0, le=1e9)
    ki: float = param(0.0, "integral gain on ∫X_err, 1/s²", ge=0.0, le=1e12)
    k: int = param(1, "servo ticks (and reference rows) per 0.01 s: the loop runs at 100·k Hz", ge=1, le=100)
    pinv_tol: float = param(
        PRODUCT_PINV_TOL, "singular values of J_e below this times the largest are dropped", gt=0.0, lt=1.0
    )
    wheel_weight: float = param(
        PRODUCT_WHEEL_WEIGHT,
        "weighted pseudoinverse: wheel columns of J_e scaled by this (1 = the capstone's plain pinv)",
        gt=0.0,
    )
    posture_gain: float = param(
        PRODUCT_POSTURE_GAIN,
        "null-space pull of the arm joints toward the middle of their limits, 1/s (0 = off)",
        ge=0.0,
    )
    anti_windup: str = param(
        PRODUCT_ANTI_WINDUP,
        "integral anti-windup: none (the textbook law), conditional (integrate only while "
        "‖X_err‖ <= integral_window) or clamp (|∫X_err| <= integral_limit per component)",
        choices=ANTI_WINDUP,
    )
    integral_window: float = param(
        PRODUCT_INTEGRAL_WINDOW, "conditional: ‖X_err‖ (rad and m mixed) at or below which ∫X_err integrates", gt=0.0
    )
    integral_limit: float = param(
        PRODUCT_INTEGRAL_LIMIT, "clamp: bound on each component of ∫X_err dt, rad·s or m·s", gt=0.0
    )
    speed_limiting: str = param(
        PRODUCT_SPEED_LIMITING,
        "a command above the plant's speed limits: clip (each speed, in the plant, as "
        "NextState does) or scale (every speed by one factor, keeping the end-effector twist's direction)",
        choices=SPEED_LIMITING,
    )
    joint_limit_avoidance: bool = param(True, "zero a joint's J_e column when its next step would pass a limit")
    joint_lower: tuple = param(DEFAULT_JOINT_LIMITS[:, 0].tolist(), "arm joint lower limits θ1..θ5, rad", length=N_ARM)
    joint_upper: tuple = param(DEFAULT_JOINT_LIMITS[:, 1].tolist(), "arm joint upper limits θ1..θ5, rad", length=N_ARM)

    def __post_init__(self) -> None:
        for i, (lo, hi) in enumerate(zip(self.joint_lower, self.joint_upper, strict=True)):
            if not lo < hi:
                raise InputError(
                    f"parameter 'control.joint_lower[{i}]' = {lo} must be below 'control.joint_upper[{i}]' = {hi}"
                )

    @property
    def joint_limits(self) -> NDArray[np.float64]:
        """(5, 2) array of (lower, upper) per arm joint, rad."""
        return np.column_stack([self.joint_lower, self.joint_upper])


@dataclass(frozen=True, eq=False)
class ControlLaw:
    """Everything one control step needs besides the state, built once and never changed.

    ``kp``, ``ki``: 6×6 gains (1/s, 1/s²). ``dt``: servo period (s). ``joint_limits``: (5, 2)
    lower/upper (rad) to avoid, or None. ``pinv_tol``: singular values of J_e S below this times
    the largest are dropped. ``wheel_weight``: w of S. ``posture_gain``: k of the null-space task
    θ̇_0 = k (θ_mid − θ) (needs ``joint_limits``). ``speed_limits``: (9,) rad/s in J_e's column
    order (u1..u4, θ̇1..θ̇5), which the posture motion never pushes a speed past; None = no
    scaling. ``speed_limiting``: ``clip`` (the plant clips) or ``scale`` (the law scales the whole
    command within ``speed_limits``, :func:`uniform_speed_scale`). ``geom``: the chassis.

    Build it with :meth:`from_config` (the product) or :meth:`textbook`. A new setting of the law is
    one more field here and one ``LAW_LAYOUT.field(...)`` line in :mod:`youbot_core.kernel`, which
    reads it in the compiled step: until that line exists, importing the kernel fails with a message
    naming the field (or name it in the layout's ``separate``, as the gains are).
    """

    kp: NDArray[np.float64]
    ki: NDArray[np.float64]
    dt: float
    joint_limits: NDArray[np.float64] | None = None
    pinv_tol: float = TEXTBOOK_PINV_TOL
    wheel_weight: float = TEXTBOOK_WHEEL_WEIGHT
    posture_gain: float = TEXTBOOK_POSTURE_GAIN
    speed_limits: NDArray[np.float64] | None = None
    geom: ChassisGeometry = field(default_factory=ChassisGeometry)
    anti_windup: str = TEXTBOOK_ANTI_WINDUP
    integral_window: float = PRODUCT_INTEGRAL_WINDOW
    integral_limit: float = PRODUCT_INTEGRAL_LIMIT
    speed_limiting: str = TEXTBOOK_SPEED_LIMITING

    def __post_init__(self) -> None:
        # Validated once here, so the servo loop's steps skip the checks.
        object.__setattr__(self, "kp", gain_matrix(self.kp, "kp"))
        object.__setattr__(self, "ki", gain_matrix(self.ki, "ki"))
        object.__setattr__(self, "dt", positive(self.dt, "dt"))
        object.__setattr__(self, "joint_limits", _limits_array(self.joint_limits))
        object.__setattr__(self, "pinv_tol", positive(self.pinv_tol, "pinv_tol"))
        object.__setattr__(self, "wheel_weight", positive(self.wheel_weight, "wheel_weight"))
        gain = self.posture_gain
        if not (isinstance(gain, (int, float)) and np.isfinite(gain) and gain >= 0.0):
            raise InputError(f"posture_gain must be a finite number >= 0, got {gain!r}")
        object.__setattr__(self, "posture_gain", float(gain))
        if self.speed_limits is not None:
            limits = finite_vector(self.speed_limits, N_WHEELS + N_ARM, "speed_limits")
            if np.any(limits <= 0.0):
                raise InputError(f"speed_limits must be > 0 rad/s, got {limits.tolist()}")
            object.__setattr__(self, "speed_limits", limits)
        if self.anti_windup not in ANTI_WINDUP:
            raise InputError(f"anti_windup must be one of {', '.join(ANTI_WINDUP)}, got {self.anti_windup!r}")
        object.__setattr__(self, "integral_window", positive(self.integral_window, "integral_window"))
        object.__setattr__(self, "integral_limit", positive(self.integral_limit, "integral_limit"))
        if self.speed_limiting not in SPEED_LIMITING:
            raise InputError(f"speed_limiting must be one of {', '.join(SPEED_LIMITING)}, got {self.speed_limiting!r}")

    @classmethod
    def from_config(cls, control: ControlConfig, plant: PlantConfig) -> ControlLaw:
        """The product's law: gains, limits and settings from ``control.*``, speed limits from ``plant.*``.

        The one way every entry point (``youbot-sim``, the batch, the controller node) builds it.
        """
        return cls(
            kp=gain_matrix(control.kp, "kp"),
            ki=gain_matrix(control.ki, "ki"),
            dt=servo_period(control.k),
            joint_limits=control.joint_limits if control.joint_limit_avoidance else None,
            pinv_tol=control.pinv_tol,
            wheel_weight=control.wheel_weight,
            posture_gain=control.posture_gain,
            speed_limits=to_column_order(plant.max_speed),
            anti_windup=control.anti_windup,
            integral_window=control.integral_window,
            integral_limit=control.integral_limit,
            speed_limiting=control.speed_limiting,
        )

    def with_gains(self, kp: ArrayLike, ki: ArrayLike) -> ControlLaw:
        """The same law with other gains (a member of a gain sweep)."""
        return replace(self, kp=gain_matrix(kp, "kp"), ki=gain_matrix(ki, "ki"))

    @property
    def column_scale(self) -> NDArray[np.float64]:
        """S as a vector, J_e's column order."""
        return column_scale(self.wheel_weight)

    def integrate(self, integral: NDArray[np.float64], xerr: NDArray[np.float64]) -> NDArray[np.float64]:
        """∫X_err dt after this step: the one place the integral is updated, with the law's anti-windup.

        ``none``: ∫ + X_err·dt. ``conditional``: unchanged while ‖X_err‖ > ``integral_window``, so the
        large error of the start (or of a grasp) never charges the integral. ``clamp``: ∫ + X_err·dt,
        each component clipped to ±``integral_limit``. ``integral`` and ``xerr`` are (6,), or (B, 6) for B
        loops at once (:mod:`youbot_core.gain_check`'s model of the loop).

        >>> law = ControlLaw(kp=1.0, ki=1.0, dt=0.01, anti_windup="conditional", integral_window=0.02)
        >>> law.integrate(np.zeros(6), np.full(6, 0.1)).tolist()  # ‖X_err‖ = 0.245 > 0.02: held
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        >>> law.integrate(np.zeros(6), np.full(6, 0.005)).round(6).tolist()  # 0.012 <= 0.02: integrates
        [5e-05, 5e-05, 5e-05, 5e-05, 5e-05, 5e-05]
        """
        if self.anti_windup == "conditional" and xerr.ndim == 2:
            keep = np.sqrt(np.sum(xerr * xerr, axis=1)) <= self.integral_window
            return np.where(keep[:, None], integral + xerr * self.dt, integral)
        if self.anti_windup == "conditional":
            sq = 0.0
            for e in xerr.tolist():  # the kernel's summation order, so both take the same branch
                sq += e * e
            if math.sqrt(sq) > self.integral_window:
                return integral.copy()
        acc = integral + xerr * self.dt
        if self.anti_windup == "clamp":
            acc = np.clip(acc, -self.integral_limit, self.integral_limit)
        return acc


@dataclass(frozen=True)
class FeedbackResult:
    """One FeedbackControl step.

    ``controls`` (9): θ̇1..θ̇5, u1..u4 (rad/s), NextState's order. ``xerr``, ``vd``, ``v``
    (6): twists (ω, v) in {e}. ``je`` (6×9): columns u1..u4 then θ1..θ5, as in the
    capstone (zeroed columns included). ``integral`` (6): ∫X_err dt after this step.
    ``limited_joints``: indices of the limited joints this step (arm joints at their limits, out of the
    solve). ``dropped``: singular values of J_e S the last solve dropped (below ``pinv_tol`` times the largest).
    ``posture_scale``:
    the factor α ∈ [0, 1] the null-space motion was scaled by to respect the speed limits (1 when
    it fits, or when there is none). ``speed_scale``: the factor ∈ (0, 1] the whole command was
    scaled by (``speed_limiting`` ``scale``; 1 when it fits, or with ``clip``).
    """

    controls: NDArray[np.float64]
    xerr: NDArray[np.float64]
    vd: NDArray[np.float64]
    v: NDArray[np.float64]
    je: NDArray[np.float64]
    integral: NDArray[np.float64]
    limited_joints: tuple[int, ...] = ()
    dropped: int = 0
    posture_scale: float = 1.0
    speed_scale: float = 1.0


def _limits_array(joint_limits: ArrayLike | None) -> NDArray[np.float64] | None:
    if joint_limits is None:
        return None
    lim = np.asarray(joint_limits, dtype=float)
    if lim.shape != (N_ARM, 2) or not np.all(np.isfinite(lim)) or np.any(lim[:, 0] >= lim[:, 1]):
        raise InputError(
            f"joint_limits must be a finite 5x2 array of (lower, upper) with lower < upper, got {lim.tolist()}"
        )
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
    pinv_tol: float = TEXTBOOK_PINV_TOL,
    wheel_weight: float = TEXTBOOK_WHEEL_WEIGHT,
    posture_gain: float = TEXTBOOK_POSTURE_GAIN,
    max_speed: ArrayLike | None = None,
    geom: ChassisGeometry = ChassisGeometry(),
    anti_windup: str = TEXTBOOK_ANTI_WINDUP,
    integral_window: float = PRODUCT_INTEGRAL_WINDOW,
    integral_limit: float = PRODUCT_INTEGRAL_LIMIT,
    speed_limiting: str = TEXTBOOK_SPEED_LIMITING,
) -> FeedbackResult:
    """The capstone's FeedbackControl, validated. ``config`` starts (φ, x, y, θ1..θ5); extra entries are ignored.

    ``kp``/``ki``: scalar or 6×6. ``dt``: servo period (s). ``integral``: ∫X_err so far
    (zeros if None). ``joint_limits``: (5, 2) lower/upper (rad) to avoid, or None.
    ``wheel_weight`` w: (u, θ̇) = S·pinv(J_e S)·V with S = diag(w, w, w, w, 1, …, 1), a weighted
    pseudoinverse that makes wheel motion 1/w² as costly; w = 1 is the capstone's plain pinv(J_e)·V.
    ``posture_gain`` k (needs ``joint_limits``): a secondary task in the null space of J_e S,
    θ̇_0 = k (θ_mid − θ) toward the middle of each joint's range, so the redundant degrees of
    freedom unfold the arm instead of letting it drift into a folded or stretched trap.
    ``max_speed`` (NextState's 9 limits, rad/s): the posture motion is scaled down so it never
    pushes a speed past its limit. ``anti_windup`` (with ``integral_window``, ``integral_limit``):
    how the integral is updated, :meth:`ControlLaw.integrate`. ``speed_limiting`` ``scale`` (needs
    ``max_speed``): a command above the limits is scaled down as a whole, :func:`uniform_speed_scale`.
    The keyword defaults are the textbook law (see the module
    docstring); the product's settings and why: the README, section "The controller".

    The null-space motion adds no end-effector twist as long as J_e S keeps full row rank (no
    singular value dropped) and the plant clips no speed: a dropped direction is not tracked, and a
    clipped speed changes the twist (``scale`` only shortens it).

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
    acc = np.zeros(6) if integral is None else finite_vector(integral, 6, "integral")
    speed_limits = (
        None
        if max_speed is None
        else to_column_order(np.broadcast_to(np.asarray(max_speed, dtype=float), (N_ARM + N_WHEELS,)))
    )
    law = ControlLaw(
        kp=gain_matrix(kp, "kp"),
        ki=gain_matrix(ki, "ki"),
        dt=dt,
        joint_limits=_limits_array(joint_limits),
        pinv_tol=pinv_tol,
        wheel_weight=wheel_weight,
        posture_gain=posture_gain,
        speed_limits=speed_limits,
        geom=geom,
        anti_windup=anti_windup,
        integral_window=integral_window,
        integral_limit=integral_limit,
        speed_limiting=speed_limiting,
    )
    return feedback_step(law, q, Xd, Xd_next, acc)


def column_scale(wheel_weight: float) -> NDArray[np.float64]:
    """S = diag(w, w, w, w, 1, 1, 1, 1, 1) as a vector: the weighted pseudoinverse's column scale."""
    scale = np.ones(N_WHEELS + N_ARM)
    scale[:N_WHEELS] = wheel_weight
    return scale


def posture_rates(thetas: NDArray[np.float64], limits: NDArray[np.float64] | None, gain: float) -> NDArray[np.float64]:
    """The preferred speeds (9) for the null space: 0 for the wheels, k (θ_mid − θ) for the arm.

    >>> posture_rates(np.array([0.0, 0.0, -0.2, -0.2, 0.0]), DEFAULT_JOINT_LIMITS, 1.0)[4:].round(3)
    array([ 0.  , -0.2 , -1.2 , -0.79,  0.  ])
    """
    out = np.zeros(N_WHEELS + N_ARM)
    if limits is not None and gain > 0.0:
        out[N_WHEELS:] = gain * (0.5 * (limits[:, 0] + limits[:, 1]) - thetas)
    return out


def pseudoinverse(js: NDArray[np.float64], tol: float) -> tuple[NDArray[np.float64], int]:
    """(pinv(J), how many singular values were dropped): σ ≤ tol·σ_max counts as zero.

    Exactly ``np.linalg.pinv(js, rcond=tol)``'s arithmetic (J = U Σ Vᵀ, pinv = V Σ⁺ Uᵀ), with
    the count of dropped singular values, which numpy does not report.

    >>> P, dropped = pseudoinverse(np.array([[1.0, 0.0, 0.0], [0.0, 1e-4, 0.0]]), 1e-3)
    >>> P.round(3).tolist(), dropped
    ([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]], 1)
    """
    u, s, vt = np.linalg.svd(js, full_matrices=False)
    keep = s > tol * s[0]
    s_inv = np.divide(1.0, s, out=np.zeros_like(s), where=keep)
    return vt.T @ (s_inv[:, None] * u.T), int(len(s) - np.count_nonzero(keep))


def posture_scale(speeds: NDArray[np.float64], delta: NDArray[np.float64], limits: NDArray[np.float64] | None) -> float:
    """The largest α ∈ [0, 1] that keeps |speeds + α·delta| ≤ limits for every speed within its limit.

    A speed inside its limit that the full motion would carry past it binds at the α where it
    reaches the limit. A speed the plain solution already has past its limit does not bind: the
    plant clips it whatever α is, and letting it bind would make α hang on the sign of a
    rounding-level delta (a joint with no null-space motion has |delta| ≈ 1e-15).

    >>> posture_scale(np.array([3.0, 0.0]), np.array([2.0, 1.0]), np.array([4.0, 4.0]))
    0.5
    >>> posture_scale(np.array([5.0, 0.0]), np.array([1e-15, 1.0]), np.array([4.0, 4.0]))  # 5 > 4 already
    1.0
    """
    if limits is None:
        return 1.0
    alpha = 1.0
    for s, d, lim in zip(speeds, delta, limits, strict=True):
        if abs(s) <= lim < abs(s + d):
            alpha = min(alpha, ((lim if d > 0.0 else -lim) - s) / d)
    return float(alpha)


def redundancy_solve(
    je: NDArray[np.float64], v: NDArray[np.float64], law: ControlLaw, preferred: NDArray[np.float64]
) -> tuple[NDArray[np.float64], int, float]:
    """(speeds in J_e's column order, singular values dropped, posture scale α).

    speeds = S·pinv(J S)·V plus α times the preferred speeds θ̇_0 projected on the null space in the
    weighted metric, S (z0 − pinv(J S) J S z0) with z0 = S⁻¹ θ̇_0: it adds no end-effector twist while
    J S keeps full row rank, so it may be scaled by any α ∈ [0, 1] (:func:`posture_scale`). With
    θ̇_0 = 0 and S = I this is the capstone's pinv(J_e)·V.
    """
    scale = law.column_scale
    js = je * scale
    pinv, dropped = pseudoinverse(js, law.pinv_tol)
    speeds = scale * (pinv @ v)
    if not np.any(preferred):
        return speeds, dropped, 1.0
    z0 = preferred / scale
    delta = scale * (z0 - pinv @ (js @ z0))
    alpha = posture_scale(speeds, delta, law.speed_limits)
    return speeds + alpha * delta, dropped, alpha


def uniform_speed_scale(speeds: NDArray[np.float64], limits: NDArray[np.float64]) -> float:
    """The one factor ∈ (0, 1] that brings every |speed| within its limit: 1 / max |sᵢ|/limᵢ when that
    exceeds 1, else 1. Scaling all speeds by it keeps J_e·speeds' direction (only its length shrinks)
    and keeps a null-space motion in the null space, which clipping each speed does not.

    >>> uniform_speed_scale(np.array([3.0, -8.0, 1.0]), np.array([4.0, 4.0, 4.0]))
    0.5
    >>> uniform_speed_scale(np.array([3.0, -4.0]), np.array([4.0, 4.0]))  # at the limit: untouched
    1.0
    """
    worst = float(np.max(np.abs(speeds) / limits))
    return 1.0 / worst if worst > 1.0 else 1.0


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


def end_effector_twists(q: NDArray[np.float64], Xd: SE3, Xd_next: SE3, dt: float):
    """(X_err, V_d, X⁻¹X_d, T_0e, J_arm) at configuration q for the reference pair (X_d, X_d,next)."""
    thetas = q[3 : 3 + N_ARM]
    T0e, j_arm = arm_fk_and_jacobian(thetas)
    X = chassis_pose(q[0], q[1], q[2]) @ T_B0 @ T0e
    X_inv_Xd = trans_inv(X) @ Xd
    return log6(X_inv_Xd), log6(trans_inv(Xd) @ Xd_next) / dt, X_inv_Xd, T0e, j_arm


def body_jacobian(T0e: SE3, j_arm: NDArray[np.float64], geom: ChassisGeometry) -> NDArray[np.float64]:
    """J_e (6×9) in {e}: the base's columns [Ad_{T_0e⁻¹ T_b0⁻¹}] F6 (u1..u4), then the arm's J_arm (θ1..θ5)."""
    je = np.empty((6, N_WHEELS + N_ARM))
    je[:, :N_WHEELS] = adjoint(trans_inv(T0e) @ T_0B) @ f6_matrix(geom)
    je[:, N_WHEELS:] = j_arm
    return je


def feedback_step(
    law: ControlLaw, q: NDArray[np.float64], Xd: SE3, Xd_next: SE3, integral: NDArray[np.float64]
) -> FeedbackResult:
    """One control step of ``law`` on inputs already validated: the reference the kernel is tested against.

    ``q`` starts (φ, x, y, θ1..θ5); ``integral`` is ∫X_err dt before this step.
    """
    thetas = q[3 : 3 + N_ARM]
    xerr, vd, X_inv_Xd, T0e, j_arm = end_effector_twists(q, Xd, Xd_next, law.dt)
    acc = law.integrate(integral, xerr)
    v = adjoint(X_inv_Xd) @ vd + law.kp @ xerr + law.ki @ acc

    je = body_jacobian(T0e, j_arm, law.geom)
    preferred = posture_rates(thetas, law.joint_limits, law.posture_gain)
    speeds, dropped, alpha = redundancy_solve(je, v, law, preferred)

    limited: list[int] = []
    limits = law.joint_limits
    if limits is not None:
        # A zeroed column can only free others, but a changed solution may push another
        # joint out: repeat until the step respects every limit (at most N_ARM rounds).
        excess_now = range_excess(thetas, limits)
        for _ in range(N_ARM):
            leaving = range_excess(thetas + speeds[N_WHEELS:] * law.dt, limits) > excess_now
            out = [j for j in np.flatnonzero(leaving).tolist() if j not in limited]
            if not out:
                break
            limited.extend(out)
            columns = [N_WHEELS + j for j in out]
            je[:, columns] = 0.0
            preferred[columns] = 0.0  # a limited joint stays put
            speeds, dropped, alpha = redundancy_solve(je, v, law, preferred)
        # A zero column gets a zero speed from pinv up to rounding; make "stays put" exact.
        speeds[[N_WHEELS + j for j in limited]] = 0.0
    speed_scale = 1.0
    if law.speed_limiting == "scale" and law.speed_limits is not None:
        speed_scale = uniform_speed_scale(speeds, law.speed_limits)
        if speed_scale < 1.0:  # the clip only absorbs the last bit of rounding at the worst speed
            speeds = np.clip(speeds * speed_scale, -law.speed_limits, law.speed_limits)
    controls = np.concatenate([speeds[N_WHEELS:], speeds[:N_WHEELS]])
    return FeedbackResult(controls, xerr, vd, v, je, acc, tuple(sorted(limited)), dropped, alpha, speed_scale)
