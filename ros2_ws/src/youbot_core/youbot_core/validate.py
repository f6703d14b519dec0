"""Input checks shared by the core's public functions; each raises InputError naming the value."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from youbot_core.errors import InputError


def finite_vector(value: ArrayLike, length: int, name: str, *, at_least: bool = False) -> NDArray[np.float64]:
    """``value`` as a float vector of ``length`` (or more, with ``at_least``), all finite."""
    try:
        v = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a vector of {length} numbers, got {value!r}") from None
    ok = len(v) >= length if at_least else len(v) == length
    if not ok:
        need = f"at least {length}" if at_least else f"{length}"
        raise InputError(f"{name} must have {need} values, got {len(v)}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name} contains NaN or inf: {v.tolist()}")
    return v


def positive(value: float, name: str) -> float:
    """``value`` as a finite float > 0."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number > 0, got {value!r}") from None
    if not math.isfinite(x) or x <= 0.0:
        raise InputError(f"{name} must be > 0, got {value!r}")
    return x


def gain_matrix(gain: ArrayLike, name: str) -> NDArray[np.float64]:
    """A 6×6 gain from a scalar (times I) or a 6×6 matrix, finite."""
    g = np.asarray(gain, dtype=float)
    if g.ndim == 0:
        g = float(g) * np.eye(6)
    if g.shape != (6, 6):
        raise InputError(f"{name} must be a scalar or a 6x6 matrix, got shape {g.shape}")
    if not np.all(np.isfinite(g)):
        raise InputError(f"{name} contains NaN or inf")
    return g
