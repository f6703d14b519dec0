"""How well a run converged: settling time and overshoot of the end-effector error X_err, defined once.

X_err (N, 6) is a twist (ω, v) per tick, mixed rad and m. Every report, sweep, benchmark and
test that speaks of settling or overshoot uses these functions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: ‖X_err‖ (mixed rad and m: 0.01 is about 1 cm or 0.6°) below which the loop counts as settled.
SETTLE_THRESHOLD = 0.01
#: A component whose initial error is below this (rad or m) has no meaningful relative overshoot:
#: its ratio would divide noise by noise, so :func:`overshoot_fraction` reports 0 for it.
OVERSHOOT_FLOOR = 1e-3


def settling_time(xerr: NDArray[np.float64], dt: float, threshold: float = SETTLE_THRESHOLD) -> float | None:
    """The time (s) after which ‖X_err‖ stays below ``threshold``; None if it never settles.

    A NaN row (a step whose X_err was not recorded: a hole in a realtime run) is no evidence either way:
    the error must stay below from the step after the last one above, up to the last known step.

    >>> settling_time(np.array([[1.0] * 6, [0.001] * 6, [0.0] * 6]), 0.01)
    0.01
    >>> hole = [np.nan] * 6
    >>> settling_time(np.array([[1.0] * 6, hole, [0.0] * 6]), 0.01), settling_time(np.array([[1.0] * 6, hole]), 0.01)
    (0.01, None)
    """
    norms = np.linalg.norm(xerr, axis=1)
    above = np.nonzero(norms >= threshold)[0]
    known = np.nonzero(~np.isnan(norms))[0]
    if len(above) == 0:
        return 0.0
    if above[-1] == known[-1]:
        return None
    return round(float(above[-1] + 1) * dt, 12)


def settling_phrase(settle_s: float | None) -> str:
    """How a CLI line states a settling time (:func:`settling_time`), never as "None".

    >>> settling_phrase(2.18), settling_phrase(None)
    ('settling time 2.18 s', 'never settled')
    """
    return "never settled" if settle_s is None else f"settling time {settle_s} s"


def overshoot(xerr: NDArray[np.float64], window: int | None = None) -> NDArray[np.float64]:
    """Per component: the largest excursion past zero on the side opposite to the initial error, within
    the first ``window`` ticks (all if None); 0 if it never crosses. Same units as X_err (rad, m).

    >>> overshoot(np.array([[1.0, -2.0], [-0.3, 0.5], [0.1, 0.0]]))
    array([0.3, 0.5])
    >>> float(overshoot(np.array([1.0, 0.5, 0.1])))  # one component, never crosses
    0.0
    """
    e = np.asarray(xerr, dtype=float)
    e = e[:window] if window is not None else e
    sign = np.sign(e[0])
    return np.maximum(np.nanmax(-sign * e, axis=0), 0.0)  # NaN: a step not recorded (no excursion known)


def overshoot_fraction(
    xerr: NDArray[np.float64], window: int | None = None, floor: float = OVERSHOOT_FLOOR
) -> NDArray[np.float64]:
    """:func:`overshoot` relative to |initial error| per component; 0 where |initial error| < ``floor``.

    >>> overshoot_fraction(np.array([[1.0, -2.0, 1e-6], [-0.3, 0.5, -1e-6]]))
    array([0.3 , 0.25, 0.  ])
    """
    e = np.asarray(xerr, dtype=float)
    e0 = np.abs(e[0])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(e0 >= floor, overshoot(e, window) / np.where(e0 > 0.0, e0, 1.0), 0.0)
