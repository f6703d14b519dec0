"""The compiled servo step (numba): the control law (with the integral's anti-windup and the uniform
speed scaling), the joint-limit holds and NextState in machine code.

This is the fast path of :mod:`youbot_core.servo`; :mod:`youbot_core.control`,
:mod:`youbot_core.se3`, :mod:`youbot_core.mecanum` and :mod:`youbot_core.next_state` are its
specification, and ``tests/core/test_kernel.py`` holds it to them to 1e-12 on every branch. Every
formula below names the reference function it mirrors.

Rules this file follows (measured in the design note on the kernel):

- **Everything jitted lives in this one file.** numba's cache key covers this file's bytes only,
  and module globals are frozen into the compiled code, so nothing here reads a constant of
  another module: the robot's geometry, the SE(3) and odometry thresholds and the law's settings
  arrive as arguments (:data:`ROBOT`, :func:`pack_law`, :func:`pack_plant`), built from the
  modules that define them each time this module is imported.
- **Explicit signatures**: the entry points compile (or load from the cache) at import, and a
  wrong dtype or a non-contiguous array raises ``TypeError`` instead of compiling mid-run.
- ``cache=True``: compiled once per machine into ``__pycache__`` beside this file, or into
  ``NUMBA_CACHE_DIR`` when that is set; ``make setup`` warms it.
- No ``fastmath`` (it would reorder sums and fuse multiply-adds); scalar loops over preallocated
  work arrays instead of ``@`` on 4×4 and 6×6 matrices.
- **The solve.** ``pinv(J S)`` needs an SVD (LAPACK, about 14 µs). When J S provably keeps every
  singular value it equals the least-norm solution Q R⁻ᵀ from a Householder QR of (J S)ᵀ, which
  costs about a microsecond: with R's Frobenius condition bound κ_F = ‖R‖_F ‖R⁻¹‖_F ≥ σ_max/σ_min,
  κ_F ≤ CERTIFY / pinv_tol proves that no σ falls below pinv_tol·σ_max. Otherwise (a rank-deficient
  or nearly singular J, a singular value near the cut-off) the kernel takes the SVD, with numpy's
  cut-off rule. Both branches are backward stable (error ≈ cond(J S)·ε), unlike the normal
  equations (cond²·ε).
- The batch runs members in parallel (``prange``), each through the same serial loop one run uses.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import scipy.linalg.cython_lapack  # noqa: F401 - numba's np.linalg needs SciPy's LAPACK; fail here, clearly
from numba import njit, prange
from numpy.typing import NDArray

from youbot_core import mecanum, model, se3
from youbot_core.next_state import SATURATION_RTOL  # a compile-time constant: edit it with this file (its cache)

# --- argument layouts (the only place they are defined) -------------------------------------------

#: ROBOT: the model's constants, as one vector.
R_ARM_X, R_SHOULDER_Z, R_UPPER, R_FORE, R_HAND, R_CHASSIS_H = 0, 1, 2, 3, 4, 5
R_T_B0 = 6  # 16 entries, row-major
R_T_0B = 22  # 16 entries: T_b0⁻¹
R_SMALL_ANGLE, R_NEAR_PI, R_SMALL_ROTATION = 38, 39, 40
ROBOT_LEN = 41

#: law: the settings of a ControlLaw (gains travel separately: a batch varies them per member).
L_DT, L_PINV_TOL, L_WHEEL_WEIGHT, L_POSTURE_GAIN, L_HAS_LIMITS, L_HAS_SPEED_LIMITS = 0, 1, 2, 3, 4, 5
L_LIMITS = 6  # 10 entries: (lower, upper) of θ1..θ5
L_SPEED_LIMITS = 16  # 9 entries, J_e column order
L_F6 = 25  # 24 entries: F6 (6×4) of the law's chassis geometry, row-major
L_ANTI_WINDUP, L_INTEGRAL_WINDOW, L_INTEGRAL_LIMIT = 49, 50, 51  # method code (ANTI_WINDUP_CODES), its settings
L_SPEED_SCALING = 52  # 1: control.speed_limiting "scale" (needs the speed limits), 0: "clip"
LAW_LEN = 53

#: control.ANTI_WINDUP's methods as the law layout's codes.
ANTI_WINDUP_CODES = {"none": 0.0, "conditional": 1.0, "clamp": 2.0}

#: plant: NextState's settings.
P_DT = 0
P_MAX_SPEED = 1  # 9 entries, NextState order (θ̇1..θ̇5, u1..u4)
P_F = 10  # 12 entries: F (3×4), row-major
PLANT_LEN = 22

#: Certify the QR solve when κ_F ≤ CERTIFY / pinv_tol: half the bound, ample slack for the rounding
#: in R and R⁻¹ (a certificate only decides which of two equal answers is computed).
CERTIFY = 0.5

N_ARM, N_WHEELS, N_Q = 5, 4, 9


def robot_vector() -> NDArray[np.float64]:
    """The model's constants in the ROBOT layout, read from model, se3 and mecanum."""
    out = np.zeros(ROBOT_LEN)
    out[R_ARM_X], out[R_SHOULDER_Z], out[R_UPPER] = model.ARM_X_OFFSET, model.SHOULDER_Z_0, model.UPPER_ARM
    out[R_FORE], out[R_HAND], out[R_CHASSIS_H] = model.FOREARM, model.HAND, model.CHASSIS_HEIGHT
    out[R_T_B0 : R_T_B0 + 16] = model.T_B0.reshape(16)
    out[R_T_0B : R_T_0B + 16] = se3.trans_inv(model.T_B0).reshape(16)
    out[R_SMALL_ANGLE], out[R_NEAR_PI], out[R_SMALL_ROTATION] = se3.SMALL_ANGLE, se3.NEAR_PI, mecanum.SMALL_ROTATION
    return out


#: Built at import from the defining modules, so an edit there reaches the compiled code.
ROBOT = robot_vector()


def pack_law(law) -> NDArray[np.float64]:
    """A :class:`youbot_core.control.ControlLaw`'s settings in the law layout."""
    out = np.zeros(LAW_LEN)
    out[L_DT], out[L_PINV_TOL] = law.dt, law.pinv_tol
    out[L_WHEEL_WEIGHT], out[L_POSTURE_GAIN] = law.wheel_weight, law.posture_gain
    if law.joint_limits is not None:
        out[L_HAS_LIMITS] = 1.0
        out[L_LIMITS : L_LIMITS + 10] = law.joint_limits.reshape(10)
    if law.speed_limits is not None:
        out[L_HAS_SPEED_LIMITS] = 1.0
        out[L_SPEED_LIMITS : L_SPEED_LIMITS + 9] = law.speed_limits
    out[L_F6 : L_F6 + 24] = mecanum.f6_matrix(law.geom).reshape(24)
    out[L_ANTI_WINDUP] = ANTI_WINDUP_CODES[law.anti_windup]
    out[L_INTEGRAL_WINDOW], out[L_INTEGRAL_LIMIT] = law.integral_window, law.integral_limit
    out[L_SPEED_SCALING] = 1.0 if law.speed_limiting == "scale" else 0.0
    return out


def pack_plant(dt: float, max_speed: NDArray[np.float64], geom=model.ChassisGeometry()) -> NDArray[np.float64]:
    """NextState's settings in the plant layout: period (s), the 9 speed limits (rad/s), the chassis."""
    out = np.zeros(PLANT_LEN)
    out[P_DT] = dt
    out[P_MAX_SPEED : P_MAX_SPEED + 9] = max_speed
    out[P_F : P_F + 12] = mecanum.f_matrix(geom).reshape(12)
    return out


# --- SE(3) (se3.py) ---------------------------------------------------------------------------------


@njit(cache=True)
def _matmul4(a, b, out):
    for i in range(4):
        for j in range(4):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j] + a[i, 3] * b[3, j]


@njit(cache=True)
def _trans_inv(T, out):
    """se3.trans_inv: (Rᵀ, −Rᵀp)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = T[j, i]
        out[i, 3] = -(T[0, i] * T[0, 3] + T[1, i] * T[1, 3] + T[2, i] * T[2, 3])
        out[3, i] = 0.0
    out[3, 3] = 1.0


@njit(cache=True)
def _adjoint(T, out):
    """se3.adjoint: [[R, 0], [[p]R, R]]."""
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    for i in range(3):
        for j in range(3):
            out[i, j] = T[i, j]
            out[i + 3, j + 3] = T[i, j]
            out[i, j + 3] = 0.0
    for j in range(3):  # [p] R, column by column: p × R[:, j]
        r0, r1, r2 = T[0, j], T[1, j], T[2, j]
        out[3, j] = py * r2 - pz * r1
        out[4, j] = pz * r0 - px * r2
        out[5, j] = px * r1 - py * r0


@njit(cache=True)
def _log6(T, robot, out):
    """se3.log6 (with se3.log3): the exponential coordinates (ω̂θ, vθ) of T. Returns the branch taken:
    0 generic, 1 θ ≈ 0 (θ < SMALL_ANGLE), 2 θ ≈ π (π − θ < NEAR_PI)."""
    small, near_pi = robot[R_SMALL_ANGLE], robot[R_NEAR_PI]
    vx = (T[2, 1] - T[1, 2]) / 2.0
    vy = (T[0, 2] - T[2, 0]) / 2.0
    vz = (T[1, 0] - T[0, 1]) / 2.0
    sin_theta = math.sqrt(vx * vx + vy * vy + vz * vz)
    cos_theta = (T[0, 0] + T[1, 1] + T[2, 2] - 1.0) / 2.0
    theta = math.atan2(sin_theta, cos_theta)
    branch = 0
    if theta < small:
        wx, wy, wz = vx, vy, vz
        branch = 1
    elif math.pi - theta < near_pi:
        # log3's θ ≈ π branch: the axis from the best column of B = ω̂ω̂ᵀ, signed by vee(R − Rᵀ).
        denom = 1.0 - cos_theta
        b00 = (T[0, 0] - cos_theta) / denom
        b11 = (T[1, 1] - cos_theta) / denom
        b22 = (T[2, 2] - cos_theta) / denom
        col = 0
        if b11 > b00:
            col = 1
        if b22 > (b11 if col == 1 else b00):
            col = 2
        bcc = b00 if col == 0 else (b11 if col == 1 else b22)
        # Column `col` of B: (R + Rᵀ)/2 − cos θ I, over 1 − cos θ.
        a0 = ((T[0, col] + T[col, 0]) / 2.0 - (cos_theta if col == 0 else 0.0)) / denom
        a1 = ((T[1, col] + T[col, 1]) / 2.0 - (cos_theta if col == 1 else 0.0)) / denom
        a2 = ((T[2, col] + T[col, 2]) / 2.0 - (cos_theta if col == 2 else 0.0)) / denom
        root = math.sqrt(max(bcc, 1e-300))
        a0, a1, a2 = a0 / root, a1 / root, a2 / root
        norm = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        a0, a1, a2 = a0 / norm, a1 / norm, a2 / norm
        if a0 * vx + a1 * vy + a2 * vz < 0.0:
            a0, a1, a2 = -a0, -a1, -a2
        wx, wy, wz = a0 * theta, a1 * theta, a2 * theta
        branch = 2
    else:
        f = theta / sin_theta
        wx, wy, wz = vx * f, vy * f, vz * f
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    out[0], out[1], out[2] = wx, wy, wz
    th = math.sqrt(wx * wx + wy * wy + wz * wz)
    if th < small:  # pure translation: v = p − ω × p / 2
        out[3] = px - 0.5 * (wy * pz - wz * py)
        out[4] = py - 0.5 * (wz * px - wx * pz)
        out[5] = pz - 0.5 * (wx * py - wy * px)
        return branch
    # θ·G⁻¹(θ)p = p − (θ/2)[ω̂]p + (1 − (θ/2)cot(θ/2))[ω̂]²p, ω̂ = ω/θ.
    ux, uy, uz = wx / th, wy / th, wz / th
    cx, cy, cz = uy * pz - uz * py, uz * px - ux * pz, ux * py - uy * px
    ccx, ccy, ccz = uy * cz - uz * cy, uz * cx - ux * cz, ux * cy - uy * cx
    half = th / 2.0
    coeff = 1.0 - half * (math.cos(half) / math.sin(half))
    out[3] = px - half * cx + coeff * ccx
    out[4] = py - half * cy + coeff * ccy
    out[5] = pz - half * cz + coeff * ccz
    return branch


@njit(cache=True)
def _row_to_se3(row, out):
    """se3.row_to_se3: r11..r33, px, py, pz."""
    for i in range(3):
        for j in range(3):
            out[i, j] = row[3 * i + j]
        out[i, 3] = row[9 + i]
        out[3, i] = 0.0
    out[3, 3] = 1.0


# --- the robot (model.py) ------------------------------------------------------------------------


@njit(cache=True)
def _arm_kinematics(q, robot, T0e, jarm):
    """model.arm_kinematics on θ = q[3:8]: T_0e and the body Jacobian J_arm (6×5), same closed form."""
    AX, SZ, UA, FA, HA = robot[R_ARM_X], robot[R_SHOULDER_Z], robot[R_UPPER], robot[R_FORE], robot[R_HAND]
    c1, c2, c3, c4, c5 = math.cos(q[3]), math.cos(q[4]), math.cos(q[5]), math.cos(q[6]), math.cos(q[7])
    s1, s2, s3, s4, s5 = math.sin(q[3]), math.sin(q[4]), math.sin(q[5]), math.sin(q[6]), math.sin(q[7])
    c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
    c34, s34 = c3 * c4 - s3 * s4, s3 * c4 + c3 * s4
    c234, s234 = c23 * c4 - s23 * s4, s23 * c4 + c23 * s4
    x_e = AX - UA * s2 - FA * s23 - HA * s234
    z_e = SZ + UA * c2 + FA * c23 + HA * c234
    r00, r01, r02 = c234 * c5, -c234 * s5, -s234
    r10, r11, r12 = s5, c5, 0.0 * c5
    r20, r21, r22 = s234 * c5, -s234 * s5, c234
    T0e[0, 0], T0e[0, 1], T0e[0, 2], T0e[0, 3] = c1 * r00 - s1 * r10, c1 * r01 - s1 * r11, c1 * r02 - s1 * r12, c1 * x_e
    T0e[1, 0], T0e[1, 1], T0e[1, 2], T0e[1, 3] = s1 * r00 + c1 * r10, s1 * r01 + c1 * r11, s1 * r02 + c1 * r12, s1 * x_e
    T0e[2, 0], T0e[2, 1], T0e[2, 2], T0e[2, 3] = r20, r21, r22, z_e
    T0e[3, 0], T0e[3, 1], T0e[3, 2], T0e[3, 3] = 0.0, 0.0, 0.0, 1.0
    x4, z4 = 0.0 * c5, -HA + 0.0 * c5
    x3, z3 = -FA * s4, -HA - FA * c4
    x2, z2 = x3 - UA * s34, z3 - UA * c34
    jarm[0, 0], jarm[1, 0], jarm[2, 0] = c5 * s234, -s5 * s234, c234
    jarm[3, 0], jarm[4, 0], jarm[5, 0] = x_e * s5, x_e * c5, 0.0
    jarm[0, 1], jarm[1, 1], jarm[2, 1], jarm[3, 1], jarm[4, 1], jarm[5, 1] = -s5, -c5, 0.0, z2 * c5, -z2 * s5, -x2
    jarm[0, 2], jarm[1, 2], jarm[2, 2], jarm[3, 2], jarm[4, 2], jarm[5, 2] = -s5, -c5, 0.0, z3 * c5, -z3 * s5, -x3
    jarm[0, 3], jarm[1, 3], jarm[2, 3], jarm[3, 3], jarm[4, 3], jarm[5, 3] = -s5, -c5, 0.0, z4 * c5, -z4 * s5, -x4
    for i in range(6):
        jarm[i, 4] = 0.0
    jarm[2, 4] = 1.0


@njit(cache=True)
def _chassis_pose(phi, x, y, height, out):
    """model.chassis_pose: T_sb for (φ, x, y)."""
    c, s = math.cos(phi), math.sin(phi)
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = c, -s, 0.0, x
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = s, c, 0.0, y
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = 0.0, 0.0, 1.0, height
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


# --- the solve (control.pseudoinverse / redundancy_solve) -----------------------------------------------


@njit(cache=True)
def _new_solve_work():
    return np.empty((6, N_Q)), np.empty(6), np.empty(6), np.empty((6, 6)), np.empty((6, N_Q)), np.empty(N_Q), np.empty(6)


@njit(cache=True)
def _apply_reflector(W, w0, tau, k, x):
    """x ← (I − τ w wᵀ) x for reflector k: w = (w0 at k, W[k, k+1:] after it), zeros before k."""
    s = w0 * x[k]
    for i in range(k + 1, N_Q):
        s += W[k, i] * x[i]
    s *= tau
    x[k] -= s * w0
    for i in range(k + 1, N_Q):
        x[i] -= s * W[k, i]


@njit(cache=True)
def _least_norm(js, tol, v, z0, want_proj, x, proj, work):
    """x = pinv(js)·v and, if ``want_proj``, proj = pinv(js)·js·z0 (control.pseudoinverse's cut-off).

    Returns (singular values dropped, whether the certified QR branch ran). The QR branch drops
    none; the SVD branch applies numpy's rule σ > tol·σ_max.
    """
    W, w0s, taus, Rinv, P, t9, t6 = work
    m = 6
    # Householder QR of A = jsᵀ (9×6), kept row-wise: row k of W is column k of A. After the loop
    # R[i, j] = W[j, i] (i ≤ j) and reflector k is w = (w0s[k], W[k, k+1:]), H_k = I − τ_k w wᵀ.
    for k in range(m):
        for i in range(N_Q):
            W[k, i] = js[k, i]
    singular = False
    for k in range(m):
        sub = 0.0
        for i in range(k + 1, N_Q):
            sub += W[k, i] * W[k, i]
        akk = W[k, k]
        alpha = math.sqrt(akk * akk + sub)
        if alpha == 0.0:  # a zero column of A: R is singular, the SVD decides
            singular = True
            w0s[k] = 0.0
            taus[k] = 0.0
            continue
        if akk > 0.0:
            alpha = -alpha
        w0 = akk - alpha  # |w0| = |akk| + |alpha|: no cancellation
        tau = 2.0 / (w0 * w0 + sub)
        w0s[k], taus[k] = w0, tau
        for j in range(k + 1, m):
            s = w0 * W[j, k]
            for i in range(k + 1, N_Q):
                s += W[k, i] * W[j, i]
            s *= tau
            W[j, k] -= s * w0
            for i in range(k + 1, N_Q):
                W[j, i] -= s * W[k, i]
        W[k, k] = alpha
    certified = False
    if not singular:
        # R⁻¹ by back substitution, then κ_F = ‖R‖_F ‖R⁻¹‖_F ≥ σ_max/σ_min.
        r2, ri2 = 0.0, 0.0
        for j in range(m):
            for i in range(j, -1, -1):
                s = 1.0 if i == j else 0.0
                for k in range(i + 1, j + 1):
                    s -= W[k, i] * Rinv[k, j]
                Rinv[i, j] = s / W[i, i]
                ri2 += Rinv[i, j] * Rinv[i, j]
                r2 += W[j, i] * W[j, i]
        certified = math.sqrt(r2) * math.sqrt(ri2) <= CERTIFY / tol  # False for NaN and inf
    if certified:
        # x = Q R⁻ᵀ v, Q = H_0 ··· H_5 [I; 0]: y = R⁻ᵀ v, then the reflectors right to left.
        for i in range(m):
            s = 0.0
            for k in range(i + 1):
                s += Rinv[k, i] * v[k]
            x[i] = s
        for i in range(m, N_Q):
            x[i] = 0.0
        for k in range(m - 1, -1, -1):
            _apply_reflector(W, w0s[k], taus[k], k, x)
        if want_proj:  # pinv(js)·js = Q Qᵀ when js has full row rank
            for i in range(N_Q):
                proj[i] = z0[i]
            for k in range(m):
                _apply_reflector(W, w0s[k], taus[k], k, proj)
            for i in range(m, N_Q):
                proj[i] = 0.0
            for k in range(m - 1, -1, -1):
                _apply_reflector(W, w0s[k], taus[k], k, proj)
        return 0, True
    # The SVD branch: P = V Σ⁺ Uᵀ with numpy's arithmetic (Σ⁺ scales Uᵀ's rows, then V·(Σ⁺Uᵀ)).
    u, s, vt = np.linalg.svd(js, full_matrices=False)
    dropped = 0
    for k in range(m):
        if s[k] > tol * s[0]:
            t6[k] = 1.0 / s[k]
        else:
            t6[k] = 0.0
            dropped += 1
    for i in range(N_Q):
        for j in range(m):
            acc = 0.0
            for k in range(m):
                acc += vt[k, i] * (t6[k] * u[j, k])
            P[j, i] = acc  # P stored transposed (6×9): P[j, i] = pinv[i, j]
    for i in range(N_Q):
        acc = 0.0
        for j in range(m):
            acc += P[j, i] * v[j]
        x[i] = acc
    if want_proj:
        for j in range(m):
            acc = 0.0
            for i in range(N_Q):
                acc += js[j, i] * z0[i]
            t6[j] = acc
        for i in range(N_Q):
            acc = 0.0
            for j in range(m):
                acc += P[j, i] * t6[j]
            proj[i] = acc
    return dropped, False


@njit(cache=True)
def _redundancy_solve(je, v, law, preferred, speeds, js, z0, x, proj, work):
    """control.redundancy_solve: speeds = S·pinv(J S)·V + α·S (z0 − pinv(J S) J S z0). Returns (dropped, α)."""
    w = law[L_WHEEL_WEIGHT]
    for i in range(6):
        for j in range(N_Q):
            js[i, j] = je[i, j] * (w if j < N_WHEELS else 1.0)
    any_preferred = False
    for j in range(N_Q):
        if preferred[j] != 0.0:
            any_preferred = True
        z0[j] = preferred[j] / (w if j < N_WHEELS else 1.0)
    dropped, _ = _least_norm(js, law[L_PINV_TOL], v, z0, any_preferred, x, proj, work)
    for j in range(N_Q):
        speeds[j] = (w if j < N_WHEELS else 1.0) * x[j]
    if not any_preferred:
        return dropped, 1.0
    # delta = S (z0 − proj), kept in proj; α from control.posture_scale.
    alpha = 1.0
    for j in range(N_Q):
        proj[j] = (w if j < N_WHEELS else 1.0) * (z0[j] - proj[j])
    if law[L_HAS_SPEED_LIMITS] != 0.0:
        for j in range(N_Q):
            d, lim, s = proj[j], law[L_SPEED_LIMITS + j], speeds[j]
            if abs(s) <= lim < abs(s + d):
                alpha = min(alpha, ((lim if d > 0.0 else -lim) - s) / d)
    for j in range(N_Q):
        speeds[j] = speeds[j] + alpha * proj[j]
    return dropped, alpha


# --- one control step (control.feedback_step) ---------------------------------------------------------


@njit(cache=True)
def _new_control_work():
    return ((np.empty((4, 4)), np.empty((6, 5)), np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4)),
             np.empty((4, 4)), np.empty((6, 6)), np.empty(6)),
            (np.empty((6, N_Q)), np.empty(N_Q), np.empty(N_Q), np.empty(N_Q), np.empty(N_Q), np.empty(N_Q),
             np.empty(N_ARM), np.empty(N_ARM, dtype=np.bool_)),
            _new_solve_work())


@njit(cache=True)
def _integrate(integral, xerr, law):
    """control.ControlLaw.integrate: the one place ∫X_err dt is updated, with the law's anti-windup.

    Returns the branch taken: 0 integrated, 1 held (conditional, ‖X_err‖ above the window),
    2 integrated and clamped (some component reached ±integral_limit)."""
    method, dt = law[L_ANTI_WINDUP], law[L_DT]
    if method == 1.0:
        sq = 0.0
        for i in range(6):
            sq += xerr[i] * xerr[i]
        if math.sqrt(sq) > law[L_INTEGRAL_WINDOW]:
            return 1
    for i in range(6):
        integral[i] = integral[i] + xerr[i] * dt
    if method != 2.0:
        return 0
    lim = law[L_INTEGRAL_LIMIT]
    clamped = 0
    for i in range(6):
        if integral[i] > lim:
            integral[i], clamped = lim, 2
        elif integral[i] < -lim:
            integral[i], clamped = -lim, 2
    return clamped


@njit(cache=True)
def _control(q, xd, vd, integral, kp, ki, law, robot, controls, xerr, v, je, held, work):
    """control.feedback_step with V_d given: writes controls, X_err, V, J_e (holds zeroed), the held
    joints, and updates ``integral`` in place. Returns (dropped, α, log branch of X_err, speed scale)."""
    (T0e, jarm, T1, T2, X, XiXd, Ad, t6), (js, speeds, preferred, z0, x, proj, excess_now, leaving), solve = work
    dt = law[L_DT]
    _arm_kinematics(q, robot, T0e, jarm)
    _chassis_pose(q[0], q[1], q[2], robot[R_CHASSIS_H], T1)
    for i in range(4):
        for j in range(4):
            T2[i, j] = robot[R_T_B0 + 4 * i + j]
    _matmul4(T1, T2, X)  # T_sb T_b0
    _matmul4(X, T0e, T1)  # X = T_sb T_b0 T_0e
    _trans_inv(T1, X)
    _matmul4(X, xd, XiXd)  # X⁻¹ X_d
    branch = _log6(XiXd, robot, xerr)
    _integrate(integral, xerr, law)
    _adjoint(XiXd, Ad)
    for i in range(6):
        a = 0.0
        for k in range(6):
            a += Ad[i, k] * vd[k]
        b = 0.0
        for k in range(6):
            b += kp[i, k] * xerr[k]
        c = 0.0
        for k in range(6):
            c += ki[i, k] * integral[k]
        v[i] = a + b + c
    # J_base = [Ad_{T_0e⁻¹ T_b0⁻¹}] F6.
    _trans_inv(T0e, T1)
    for i in range(4):
        for j in range(4):
            T2[i, j] = robot[R_T_0B + 4 * i + j]
    _matmul4(T1, T2, X)
    _adjoint(X, Ad)
    for i in range(6):
        for j in range(N_WHEELS):
            a = 0.0
            for k in range(6):
                a += Ad[i, k] * law[L_F6 + 4 * k + j]
            je[i, j] = a
        for j in range(N_ARM):
            je[i, N_WHEELS + j] = jarm[i, j]
    # control.posture_rates.
    has_limits = law[L_HAS_LIMITS] != 0.0
    gain = law[L_POSTURE_GAIN]
    for j in range(N_WHEELS):
        preferred[j] = 0.0
    for j in range(N_ARM):
        lo, hi = law[L_LIMITS + 2 * j], law[L_LIMITS + 2 * j + 1]
        preferred[N_WHEELS + j] = gain * (0.5 * (lo + hi) - q[3 + j]) if (has_limits and gain > 0.0) else 0.0
        held[j] = False
    dropped, alpha = _redundancy_solve(je, v, law, preferred, speeds, js, z0, x, proj, solve)
    if has_limits:
        # The joint-limit holds (control.range_excess), at most N_ARM rounds.
        for j in range(N_ARM):
            lo, hi = law[L_LIMITS + 2 * j], law[L_LIMITS + 2 * j + 1]
            th = q[3 + j]
            excess_now[j] = max(max(lo - th, th - hi), 0.0)
        for _ in range(N_ARM):
            new = False
            for j in range(N_ARM):
                leaving[j] = False
                if held[j]:
                    continue
                lo, hi = law[L_LIMITS + 2 * j], law[L_LIMITS + 2 * j + 1]
                nxt = q[3 + j] + speeds[N_WHEELS + j] * dt
                leaving[j] = max(max(lo - nxt, nxt - hi), 0.0) > excess_now[j]
                new = new or leaving[j]
            if not new:
                break
            for j in range(N_ARM):
                if leaving[j] and not held[j]:
                    held[j] = True
                    for i in range(6):
                        je[i, N_WHEELS + j] = 0.0
                    preferred[N_WHEELS + j] = 0.0
            dropped, alpha = _redundancy_solve(je, v, law, preferred, speeds, js, z0, x, proj, solve)
        for j in range(N_ARM):
            if held[j]:
                speeds[N_WHEELS + j] = 0.0
    # control.uniform_speed_scale, then the clip that absorbs the rounding at the worst speed.
    speed_scale = 1.0
    if law[L_SPEED_SCALING] != 0.0 and law[L_HAS_SPEED_LIMITS] != 0.0:
        worst = 0.0
        for j in range(N_Q):
            worst = max(worst, abs(speeds[j]) / law[L_SPEED_LIMITS + j])
        if worst > 1.0:
            speed_scale = 1.0 / worst
            for j in range(N_Q):
                lim = law[L_SPEED_LIMITS + j]
                speeds[j] = min(max(speeds[j] * speed_scale, -lim), lim)
    for j in range(N_ARM):
        controls[j] = speeds[N_WHEELS + j]
    for j in range(N_WHEELS):
        controls[N_ARM + j] = speeds[j]
    return dropped, alpha, branch, speed_scale


# --- NextState (next_state.py, mecanum.odometry_step) ---------------------------------------------------


@njit(cache=True)
def _next_state(q, controls, plant, robot, out):
    """next_state.next_state with its clipping; returns whether any speed was clipped."""
    dt = plant[P_DT]
    saturated = False
    d0 = d1 = d2 = d3 = 0.0
    for j in range(N_Q):
        lim = plant[P_MAX_SPEED + j]
        c = controls[j]
        if abs(c) > lim * (1.0 + SATURATION_RTOL):
            saturated = True
        u = min(max(c, -lim), lim)
        if j < N_ARM:
            out[3 + j] = q[3 + j] + u * dt
        else:
            dw = u * dt
            out[3 + j] = q[3 + j] + dw
            if j == N_ARM:
                d0 = dw
            elif j == N_ARM + 1:
                d1 = dw
            elif j == N_ARM + 2:
                d2 = dw
            else:
                d3 = dw
    f = plant[P_F:]
    w = f[0] * d0 + f[1] * d1 + f[2] * d2 + f[3] * d3
    vx = f[4] * d0 + f[5] * d1 + f[6] * d2 + f[7] * d3
    vy = f[8] * d0 + f[9] * d1 + f[10] * d2 + f[11] * d3
    if abs(w) < robot[R_SMALL_ROTATION]:  # mecanum.body_displacement's first-order branch
        dphi, dx, dy = w, vx - 0.5 * vy * w, vy + 0.5 * vx * w
    else:
        s, h = math.sin(w), math.sin(0.5 * w)
        versine = 2.0 * h * h  # 1 − cos ω
        dphi, dx, dy = w, (vx * s - vy * versine) / w, (vy * s + vx * versine) / w
    cp, sp = math.cos(q[0]), math.sin(q[0])
    out[0] = q[0] + dphi
    out[1] = q[1] + cp * dx - sp * dy
    out[2] = q[2] + sp * dx + cp * dy
    return saturated


# --- entry points ---------------------------------------------------------------------------------------

_F1, _F2, _F3 = "f8[::1]", "f8[:, ::1]", "f8[:, :, ::1]"


@njit(f"UniTuple(f8, 4)({_F1}, {_F2}, {_F2}, {_F1}, {_F2}, {_F2}, {_F1}, {_F1}, "
      f"{_F1}, {_F1}, {_F1}, {_F1}, {_F2}, b1[::1])", cache=True)
def control_step(q, xd, xd_next, integral, kp, ki, law, robot, controls, xerr, vd, v, je, held):
    """One control step (control.feedback_step). ``integral`` is updated in place; the rest are outputs.
    Returns (singular values dropped, posture scale α, X_err's log6 branch, speed scale) as floats."""
    work = _new_control_work()
    T1, T2 = work[0][2], work[0][3]
    _trans_inv(xd, T1)
    _matmul4(T1, xd_next, T2)
    _log6(T2, robot, vd)
    dt = law[L_DT]
    for i in range(6):
        vd[i] = vd[i] / dt
    dropped, alpha, branch, speed_scale = _control(q, xd, vd, integral, kp, ki, law, robot, controls, xerr, v, je,
                                                   held, work)
    return float(dropped), alpha, float(branch), speed_scale


@njit(f"b1({_F1}, {_F1}, {_F1}, {_F1}, {_F1})", cache=True)
def next_state_step(q, controls, plant, robot, out):
    """NextState with clipping into ``out``; returns whether a speed was clipped."""
    return _next_state(q, controls, plant, robot, out)


@njit(f"i8({_F2}, {_F1}, {_F1})", cache=True)
def log6_into(T, robot, out):
    """se3.log6 of T into ``out`` (tests of the branches). Returns the branch: 0 generic, 1 θ ≈ 0, 2 θ ≈ π."""
    return _log6(T, robot, out)


@njit(f"i8({_F1}, {_F1}, {_F1})", cache=True)
def integrate_into(integral, xerr, law):
    """∫X_err dt updated in place with the law's anti-windup (tests of its branches). Returns the
    branch: 0 integrated, 1 held (outside the conditional window), 2 clamped."""
    return _integrate(integral, xerr, law)


@njit(f"Tuple((i8, b1))({_F2}, f8, {_F1}, {_F1}, {_F1}, {_F1})", cache=True)
def least_norm_into(js, tol, v, z0, x, proj):
    """x = pinv(js)·v and proj = pinv(js)·js·z0 (tests of both branches).

    Returns (singular values dropped, whether the certified QR branch ran).
    """
    return _least_norm(js, tol, v, z0, True, x, proj, _new_solve_work())


@njit(f"void({_F2}, {_F1}, f8, {_F2})", cache=True)
def feedforward_twists(rows, robot, dt, out):
    """V_d,i = log6(X_d,i⁻¹ X_d,i+1)/dt (control.end_effector_twists) for every pair of plan rows."""
    A, B, C, D = np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4))
    _row_to_se3(rows[0], B)
    for i in range(rows.shape[0] - 1):
        for r in range(4):
            for c in range(4):
                A[r, c] = B[r, c]
        _row_to_se3(rows[i + 1], B)
        _trans_inv(A, C)
        _matmul4(C, B, D)
        _log6(D, robot, out[i])
        for k in range(6):
            out[i, k] = out[i, k] / dt


@njit(cache=True)
def _run_member(rows, vd, s0, s1, q, integral, kp, ki, law, robot, plant, hold, keep, configs, xerr, held,
                saturated, dropped, scaled):
    """Steps s0..s1−1 of one closed-loop run: control, then NextState (zero speeds while ``hold``)."""
    work = _new_control_work()
    xd = np.empty((4, 4))
    controls, nq = np.empty(N_Q), np.empty(12)
    v, je = np.empty(6), np.empty((6, N_Q))
    for i in range(s0, s1):
        _row_to_se3(rows[i], xd)
        d, alpha, _, _ = _control(q, xd, vd[i], integral, kp, ki, law, robot, controls, xerr[i], v, je, held[i], work)
        dropped[i] = d
        scaled[i] = alpha < 1.0
        if hold:
            for j in range(N_Q):
                controls[j] = 0.0
        saturated[i] = _next_state(q, controls, plant, robot, nq)
        for j in range(12):
            q[j] = nq[j]
        if keep:
            for j in range(12):
                configs[i + 1, j] = q[j]


_RUN_SIG = (f"void({_F2}, {_F2}, i8, i8, {_F2}, {_F2}, {_F3}, {_F3}, {_F1}, {_F1}, {_F1}, b1[::1], b1, "
            f"{_F3}, {_F3}, b1[:, :, ::1], b1[:, ::1], i1[:, ::1], b1[:, ::1])")


@njit(_RUN_SIG, cache=True)
def run_serial(rows, vd, s0, s1, Q, INTEGRAL, KP, KI, law, robot, plant, hold, keep, configs, xerr, held,
               saturated, dropped, scaled):
    """Steps s0..s1−1 of every member's run, one after the other (B = 1: ``simulate``)."""
    for b in range(Q.shape[0]):
        _run_member(rows, vd, s0, s1, Q[b], INTEGRAL[b], KP[b], KI[b], law, robot, plant, hold[b], keep,
                    configs[b], xerr[b], held[b], saturated[b], dropped[b], scaled[b])


@njit(_RUN_SIG, cache=True, parallel=True)
def run_parallel(rows, vd, s0, s1, Q, INTEGRAL, KP, KI, law, robot, plant, hold, keep, configs, xerr, held,
                 saturated, dropped, scaled):
    """:func:`run_serial` with the members spread over the cores (``prange``)."""
    for b in prange(Q.shape[0]):
        _run_member(rows, vd, s0, s1, Q[b], INTEGRAL[b], KP[b], KI[b], law, robot, plant, hold[b], keep,
                    configs[b], xerr[b], held[b], saturated[b], dropped[b], scaled[b])


def cache_report() -> dict:
    """Where the compiled code is cached, and whether each entry point was loaded from it."""
    entries = {"control_step": control_step, "next_state_step": next_state_step, "run_serial": run_serial,
               "run_parallel": run_parallel, "feedforward_twists": feedforward_twists}
    cache_dir = control_step._cache._cache_path  # numba's locator: NUMBA_CACHE_DIR, __pycache__ or the user cache
    return {"numba": numba.__version__, "cache_dir": str(cache_dir),
            "cache_hits": {name: sum(fn.stats.cache_hits.values()) for name, fn in entries.items()},
            "cache_misses": {name: sum(fn.stats.cache_misses.values()) for name, fn in entries.items()}}
