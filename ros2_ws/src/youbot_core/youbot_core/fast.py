"""Lean numerics for the servo loop: the pseudoinverse solve, single and stacked over a batch.

``np.linalg.pinv(J, rcond) @ v`` needs an SVD. When J (6×n, n ≥ 6) has full row rank and is
well conditioned, the same minimum-norm solution is x = Jᵀ (J Jᵀ)⁻¹ v, which costs one 6×6
inverse. This module uses that form only when it can *prove* the two agree:

- every singular value σ of J is kept by pinv (σ > rcond·σ_max) exactly when
  λ_min(A) > rcond²·λ_max(A) for A = J Jᵀ; and
- the normal equations lose accuracy as cond(A)·ε, so A must also be well conditioned.

Both follow from the bound cond₂(A) ≤ ‖A‖_F ‖A⁻¹‖_F =: κ_F, which costs two sums once A⁻¹ is
known. If κ_F ≤ min(KAPPA_MAX, 1/rcond²)/2 the fast form is used; otherwise (rank
deficient, nearly singular, or a singular value near the cut-off) the SVD pseudoinverse is.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

#: Largest certified cond₂(J Jᵀ) for the normal equations. Their relative error is about
#: cond·ε = 1e5 · 2.2e-16 ≈ 2e-11, two orders inside the 1e-9 agreement we promise. Along the
#: default run cond(J_e) is 70..135, so cond(J Jᵀ) ≈ 5e3..2e4 and the fast form applies.
KAPPA_MAX = 1e5


def _kappa_limit(rcond: float) -> float:
    # The factor 2 is slack for the rounding in A and A⁻¹ themselves.
    return 0.5 * min(KAPPA_MAX, 1.0 / (rcond * rcond))


def pinv_solve(J: NDArray[np.float64], v: NDArray[np.float64], rcond: float) -> NDArray[np.float64]:
    """``np.linalg.pinv(J, rcond=rcond) @ v`` for a wide J (m×n, m ≤ n), via J Jᵀ when certified.

    >>> J = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    >>> pinv_solve(J, np.array([1.0, 1.0]), 1e-3)
    array([1. , 0.5, 0. ])
    >>> pinv_solve(np.array([[1.0, 0.0], [1.0, 0.0]]), np.array([1.0, 1.0]), 1e-3)  # rank 1: SVD
    array([1., 0.])
    """
    A = J @ J.T
    try:
        A_inv = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(J, rcond=rcond) @ v
    kappa = math.sqrt(float(np.vdot(A, A)) * float(np.vdot(A_inv, A_inv)))
    if not kappa <= _kappa_limit(rcond):  # also catches NaN / inf
        return np.linalg.pinv(J, rcond=rcond) @ v
    return J.T @ (A_inv @ v)


def pinv_solve_stacked(J: NDArray[np.float64], v: NDArray[np.float64], rcond: float) -> NDArray[np.float64]:
    """:func:`pinv_solve` over a stack: J (B, m, n), v (B, m) -> (B, n), member by member the same rule."""
    A = J @ np.swapaxes(J, 1, 2)
    out = np.empty(J.shape[:1] + J.shape[2:])
    # A singular member would make the stacked inverse raise for all: screen with det first.
    ok = np.abs(np.linalg.det(A)) > 0.0
    if np.any(ok):
        A_inv = np.linalg.inv(A[ok])
        kappa = np.sqrt(np.einsum("bij,bij->b", A[ok], A[ok]) * np.einsum("bij,bij->b", A_inv, A_inv))
        good = kappa <= _kappa_limit(rcond)
        idx = np.flatnonzero(ok)
        fast = idx[good]
        out[fast] = np.einsum("bji,bj->bi", J[fast], np.einsum("bij,bj->bi", A_inv[good], v[fast]))
        ok[idx[~good]] = False
    slow = np.flatnonzero(~ok)
    if len(slow):
        out[slow] = np.einsum("bij,bj->bi", np.linalg.pinv(J[slow], rcond=rcond), v[slow])
    return out
