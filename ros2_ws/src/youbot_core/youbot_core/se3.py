"""SE(3) and so(3)/se(3) math on plain numpy arrays.

Conventions follow Modern Robotics (Lynch & Park): a twist is ``(ω, v)``, ω first;
``[V]`` is its 4×4 matrix form. Every exponential and logarithm has an explicit
branch for its singular cases (θ ≈ 0, and θ ≈ π for the logarithm of a rotation),
and those branches are tested.

>>> import numpy as np
>>> T = exp6(np.array([0, 0, np.pi / 2, 1.0, 0, 0]))
>>> np.round(T, 6)
array([[ 0.     , -1.     ,  0.     ,  0.63662],
       [ 1.     ,  0.     ,  0.     ,  0.63662],
       [ 0.     ,  0.     ,  1.     ,  0.     ],
       [ 0.     ,  0.     ,  0.     ,  1.     ]])
>>> np.allclose(log6(T), [0, 0, np.pi / 2, 1.0, 0, 0])
True
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from youbot_core.errors import InputError

Vec3 = NDArray[np.float64]  #: shape (3,)
Vec6 = NDArray[np.float64]  #: shape (6,), a twist (ω, v)
SO3 = NDArray[np.float64]  #: shape (3, 3), a rotation matrix
SE3 = NDArray[np.float64]  #: shape (4, 4), a homogeneous transform
Mat6 = NDArray[np.float64]  #: shape (6, 6)

#: Below this rotation angle (rad) the exponential and logarithm use their Taylor branches.
#: At 1e-6 the dropped θ² terms are ~1e-13, below double-precision noise of the exact form.
SMALL_ANGLE = 1e-6
#: Within this distance of π (rad) the rotation logarithm reads the axis off R + I.
NEAR_PI = 1e-3
#: Tolerance of the SE(3) membership test (orthonormality residual, det and bottom row).
SE3_TOL = 1e-6


def skew(w: Vec3) -> SO3:
    """[ω]: the 3×3 skew-symmetric matrix with ``skew(a) @ b == cross(a, b)``.

    >>> skew([1, 2, 3])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    x, y, z = np.asarray(w, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def unskew(m: SO3) -> Vec3:
    """The vector ω of a skew-symmetric matrix [ω]."""
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def twist_matrix(twist: Vec6) -> SE3:
    """[V]: the 4×4 se(3) matrix of a twist (ω, v)."""
    out = np.zeros((4, 4))
    out[:3, :3] = skew(twist[:3])
    out[:3, 3] = twist[3:]
    return out


def exp3(omega_theta: Vec3) -> SO3:
    """Rodrigues: exp([ω̂θ]) for an exponential-coordinate 3-vector ω̂θ.

    The θ ≈ 0 branch uses the second-order Taylor form I + [ω] + [ω]²/2.

    >>> np.round(exp3([0, 0, np.pi / 2]), 12)
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    w = np.asarray(omega_theta, dtype=float)
    theta = float(np.linalg.norm(w))
    W = skew(w)
    if theta < SMALL_ANGLE:
        return np.eye(3) + W + 0.5 * (W @ W)
    return np.eye(3) + (math.sin(theta) / theta) * W + ((1.0 - math.cos(theta)) / theta**2) * (W @ W)


def log3(R: SO3) -> Vec3:
    """The exponential coordinates ω̂θ (θ in [0, π]) of a rotation matrix.

    Three branches: θ ≈ 0 (first-order, ω ≈ vee(R − Rᵀ)/2), θ ≈ π (axis from the
    largest column of the symmetric part's ω̂ω̂ᵀ, where the generic formula divides 0 by 0), and the
    generic arccos form. The angle comes from atan2(‖vee(R−Rᵀ)‖/2, (tr R − 1)/2),
    which keeps full precision near both 0 and π, unlike arccos alone.

    >>> float(np.linalg.norm(log3(exp3([0, 0, np.pi - 1e-7]))))  # doctest: +ELLIPSIS
    3.14159255...
    """
    R = np.asarray(R, dtype=float)
    vee = unskew(R - R.T) / 2.0  # = sin(θ)·ω̂
    sin_theta = float(np.linalg.norm(vee))
    cos_theta = (float(np.trace(R)) - 1.0) / 2.0
    theta = math.atan2(sin_theta, cos_theta)
    if theta < SMALL_ANGLE:
        return vee  # sin θ ≈ θ
    if math.pi - theta < NEAR_PI:
        # The symmetric part is exact: (R + Rᵀ)/2 = cos θ I + (1 − cos θ) ω̂ω̂ᵀ, so B = ω̂ω̂ᵀ
        # (R + I alone keeps sin θ [ω̂], an O(π−θ) error in the axis). Pick the
        # best-conditioned column for the axis, then fix its sign from the (small but
        # exact) antisymmetric part.
        B = ((R + R.T) / 2.0 - cos_theta * np.eye(3)) / (1.0 - cos_theta)
        col = int(np.argmax(np.diag(B)))
        axis = B[:, col] / math.sqrt(max(B[col, col], 1e-300))
        axis /= np.linalg.norm(axis)
        if float(axis @ vee) < 0.0:
            axis = -axis
        return axis * theta
    return vee * (theta / sin_theta)


def _g_inverse(W: SO3, theta: float) -> NDArray[np.float64]:
    """G(θ)⁻¹ for a unit [ω̂] (W), used by log6: v = G⁻¹ p."""
    half = theta / 2.0
    cot_half = math.cos(half) / math.sin(half)
    return np.eye(3) / theta - W / 2.0 + (1.0 / theta - cot_half / 2.0) * (W @ W)


#: Below this angle (rad) x − sin x comes from its Taylor series: the difference itself loses
#: about log10(6/x²) digits to cancellation, the four-term series drops < 2e-15 of it at 0.1.
SERIES_ANGLE = 0.1


def one_minus_cos(x: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
    """1 − cos x as 2 sin²(x/2), which keeps full relative precision as x → 0.

    >>> 1 - math.cos(1e-8), round(one_minus_cos(1e-8) / 5e-17, 12)  # the exact value is 5e-17
    (0.0, 1.0)
    """
    return 2.0 * np.sin(0.5 * np.asarray(x, dtype=float)) ** 2 if np.ndim(x) else 2.0 * math.sin(0.5 * x) ** 2


def x_minus_sin(x: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
    """x − sin x, from the series x³/6 − x⁵/120 + x⁷/5040 − x⁹/362880 below :data:`SERIES_ANGLE`.

    >>> round(x_minus_sin(1e-3) / (1e-3 ** 3 / 6), 12)  # the leading term, less x²/20
    0.99999995
    """
    a = np.asarray(x, dtype=float)
    a2 = a * a
    series = a * a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0 - a2 * (1.0 / 5040.0 - a2 / 362880.0)))
    out = np.where(np.abs(a) < SERIES_ANGLE, series, a - np.sin(a))
    return out if np.ndim(x) else float(out)


def exp6(twist_theta: Vec6) -> SE3:
    """exp([S]θ) of an exponential-coordinate 6-vector (ω̂θ, vθ).

    Pure translation (‖ω‖ ≈ 0) has its own branch: exp = (I, v), to second order in ω:
    R = I + [ω] + [ω]²/2, p = v + [ω]v/2 + [ω]²v/6 (what is dropped is O(‖ω‖³)).
    """
    s = np.asarray(twist_theta, dtype=float)
    w, v = s[:3], s[3:]
    theta = float(np.linalg.norm(w))
    T = np.eye(4)
    if theta < SMALL_ANGLE:
        W = skew(w)
        T[:3, :3] = np.eye(3) + W + 0.5 * (W @ W)
        T[:3, 3] = v + 0.5 * (W @ v) + (W @ W @ v) / 6.0
        return T
    W = skew(w / theta)
    T[:3, :3] = exp3(w)
    G = np.eye(3) * theta + one_minus_cos(theta) * W + x_minus_sin(theta) * (W @ W)
    T[:3, 3] = G @ (v / theta)
    return T


def _path_parameters(s: NDArray[np.float64]) -> NDArray[np.float64]:
    s = np.asarray(s, dtype=float)
    if s.ndim != 1 or not np.all((s >= 0.0) & (s <= 1.0)):
        raise InputError("path parameters must be a 1-D array of values in [0, 1]")
    return s


def exp3_along(omega_theta: Vec3, s: NDArray[np.float64]) -> NDArray[np.float64]:
    """exp([ω̂θ] s_i) for every path parameter s_i in [0, 1] at once -> (n, 3, 3).

    The same Rodrigues formula as :func:`exp3`, on the unit axis ω̂ with the angles θ s_i, so the
    whole path costs a few array operations instead of n calls. θ ≈ 0 keeps exp3's Taylor branch.

    >>> R = exp3_along([0, 0, np.pi], np.array([0.0, 0.5, 1.0]))
    >>> np.round(R[1], 12)
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    w = np.asarray(omega_theta, dtype=float)
    s = _path_parameters(s)
    theta = float(np.linalg.norm(w))
    if theta < SMALL_ANGLE:
        W = skew(w)
        return np.eye(3) + s[:, None, None] * W + (0.5 * s**2)[:, None, None] * (W @ W)
    W = skew(w / theta)
    angle = theta * s
    return np.eye(3) + np.sin(angle)[:, None, None] * W + np.asarray(one_minus_cos(angle))[:, None, None] * (W @ W)


def exp6_along(twist_theta: Vec6, s: NDArray[np.float64]) -> NDArray[np.float64]:
    """exp([S]θ s_i) for every path parameter s_i in [0, 1] at once -> (n, 4, 4).

    :func:`exp6` on the unit screw axis with the angles θ s_i: R_i = exp3(ω̂θ s_i),
    p_i = (θ s_i I + (1 − cos θ s_i)[ω̂] + (θ s_i − sin θ s_i)[ω̂]²) v/θ. Pure translation
    (‖ω‖ ≈ 0) keeps exp6's branch: p_i = s_i v + s_i² [ω]v / 2 + s_i³ [ω]²v / 6.

    >>> T = exp6_along(np.array([0, 0, np.pi / 2, 1.0, 0, 0]), np.array([0.0, 1.0]))
    >>> bool(np.allclose(T[0], np.eye(4))), bool(np.allclose(T[1], exp6([0, 0, np.pi / 2, 1.0, 0, 0])))
    (True, True)
    """
    twist = np.asarray(twist_theta, dtype=float)
    s = _path_parameters(s)
    w, v = twist[:3], twist[3:]
    theta = float(np.linalg.norm(w))
    out = np.zeros((len(s), 4, 4))
    out[:, 3, 3] = 1.0
    out[:, :3, :3] = exp3_along(w, s)
    if theta < SMALL_ANGLE:
        W = skew(w)
        out[:, :3, 3] = s[:, None] * v + (0.5 * s**2)[:, None] * (W @ v) + (s**3 / 6.0)[:, None] * (W @ W @ v)
        return out
    W = skew(w / theta)
    u = v / theta
    angle = theta * s
    out[:, :3, 3] = (
        angle[:, None] * u
        + np.asarray(one_minus_cos(angle))[:, None] * (W @ u)
        + np.asarray(x_minus_sin(angle))[:, None] * (W @ W @ u)
    )
    return out


def log6(T: SE3) -> Vec6:
    """The exponential coordinates (ω̂θ, vθ) of a transform: the inverse of :func:`exp6`.

    ‖ω‖ ≈ 0 (pure translation) is its own branch; near θ = π it inherits log3's branch.

    >>> log6(np.array([[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1.0]]))
    array([0., 0., 0., 1., 2., 3.])
    """
    T = np.asarray(T, dtype=float)
    R, p = T[:3, :3], T[:3, 3]
    w = log3(R)
    theta = float(np.linalg.norm(w))
    if theta < SMALL_ANGLE:
        W = skew(w)
        return np.concatenate([w, p - 0.5 * (W @ p)])
    W = skew(w / theta)
    v = _g_inverse(W, theta) @ p
    return np.concatenate([w, v * theta])


def trans_inv(T: SE3) -> SE3:
    """T⁻¹ = (Rᵀ, −Rᵀp), without a general matrix inverse."""
    R, p = T[:3, :3], T[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ p
    return out


def adjoint(T: SE3) -> Mat6:
    """[Ad_T] = [[R, 0], [[p]R, R]]: maps twists in frame b to frame a for T = T_ab."""
    R, p = T[:3, :3], T[:3, 3]
    out = np.zeros((6, 6))
    out[:3, :3] = R
    out[3:, 3:] = R
    out[3:, :3] = skew(p) @ R
    return out


def rp_to_trans(R: SO3, p: Vec3) -> SE3:
    """The transform with rotation R and position p."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def rot_z(angle: float) -> SO3:
    """Rotation by ``angle`` (rad) about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle: float) -> SO3:
    """Rotation by ``angle`` (rad) about y."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def planar_pose(x: float, y: float, yaw: float, z: float = 0.0) -> SE3:
    """The transform of a frame at (x, y, z) rotated by ``yaw`` about z (m, rad)."""
    return rp_to_trans(rot_z(yaw), np.array([x, y, z]))


def yaw_of(T: SE3) -> float:
    """The heading (rad) of a frame's x axis projected on the floor plane."""
    return math.atan2(T[1, 0], T[0, 0])


def rotation_angle(R: SO3) -> float:
    """The angle (rad, in [0, π]) of a rotation matrix."""
    return float(np.linalg.norm(log3(R)))


_BOTTOM_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_I3 = np.eye(3)


def as_se3(T: object, name: str = "transform") -> SE3:
    """Validate that T is a 4×4 finite homogeneous transform with an orthonormal, right-handed R.

    Raises :class:`InputError` naming ``name`` and what is wrong with it.
    """
    try:
        M = np.asarray(T, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a 4x4 numeric matrix, got {T!r}") from None
    if M.shape != (4, 4):
        raise InputError(f"{name} must be a 4x4 matrix, got shape {M.shape}")
    if not np.isfinite(M).all():
        raise InputError(f"{name} contains NaN or inf")
    # Plain comparisons, not np.allclose/np.linalg.det: this check runs on every servo tick.
    if float(np.abs(M[3] - _BOTTOM_ROW).max()) > SE3_TOL:
        raise InputError(f"{name} is not in SE(3): its bottom row is {M[3].tolist()}, must be [0, 0, 0, 1]")
    R = M[:3, :3]
    residual = float(np.abs(R.T @ R - _I3).max())
    (a, b, c), (d, e, f), (g, h, i) = R.tolist()
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if residual > SE3_TOL or det <= 0.0:
        raise InputError(
            f"{name} is not in SE(3): its rotation is not orthonormal and right-handed "
            f"(max |RᵀR − I| = {residual:.3g}, det = {det:.3g}; tolerance {SE3_TOL})"
        )
    return M


def row_to_se3(row: NDArray[np.float64]) -> SE3:
    """The transform of a trajectory row r11..r33, px, py, pz (the capstone's 12 numbers)."""
    return rp_to_trans(np.asarray(row[:9], dtype=float).reshape(3, 3), np.asarray(row[9:12], dtype=float))


def se3_to_row(T: SE3) -> NDArray[np.float64]:
    """The 12 numbers r11..r33, px, py, pz of a transform."""
    return np.concatenate([T[:3, :3].reshape(9), T[:3, 3]])


def rotation_to_quaternion(R: SO3) -> NDArray[np.float64]:
    """The unit quaternion (x, y, z, w), w ≥ 0, of a rotation matrix (ROS order).

    Shepperd's method: build from the largest of w², x², y², z² so no branch divides by
    a small number (the naive w-first form fails near θ = π).

    >>> np.round(rotation_to_quaternion(rot_z(np.pi / 2)), 6)
    array([0.      , 0.      , 0.707107, 0.707107])
    """
    m = np.asarray(R, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    candidates = (tr, m[0, 0], m[1, 1], m[2, 2])
    i = int(np.argmax(candidates))
    if i == 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    elif i == 1:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array([0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s])
    elif i == 2:
        s = 2.0 * math.sqrt(1.0 - m[0, 0] + m[1, 1] - m[2, 2])
        q = np.array([(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s])
    else:
        s = 2.0 * math.sqrt(1.0 - m[0, 0] - m[1, 1] + m[2, 2])
        q = np.array([(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s])
    q /= np.linalg.norm(q)
    return -q if q[3] < 0.0 else q


def quaternion_to_rotation(q: NDArray[np.float64]) -> SO3:
    """The rotation matrix of a quaternion (x, y, z, w); the quaternion is normalised first."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
