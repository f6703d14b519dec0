"""The gain check at start-up: is the PI loop fast enough for the task's first segment?

Per component, the feedback law V = K_p X_err + K_i ∫X_err (the feedforward cancelling the
reference's motion) gives the error dynamics ë + K_p ė + K_i e = 0, with the poles of
s² + K_p s + K_i = 0. The slowest pole sets how long an initial error lingers. Where its time
constant is longer than :data:`SLOW_FRACTION` of segment 1 (the approach to the standoff, where
the start error has to die out before the grasp), ``youbot-sim``, ``youbot-launch``, ``youbot-tune``
and ``youbot-analyze`` print one line saying so, with the critical-damping pair K_i = K_p²/4 (the
fastest non-oscillating integral for that K_p) as the suggestion. It is a warning, never a refusal.
"""

from __future__ import annotations

import math
from fractions import Fraction

#: Warn when the slow pole's time constant exceeds this fraction of segment 1's duration. A third:
#: an error then decays to e⁻³ ≈ 5 % of its start within the segment.
SLOW_FRACTION = 1.0 / 3.0


def slow_time_constant(kp: float, ki: float) -> float:
    """The time constant (s) of the slowest pole of s² + K_p s + K_i = 0 (K_p 1/s, K_i 1/s²).

    K_i = 0 is its own branch: the pole at s = 0 belongs to an integral that has no gain, so the
    error obeys ė = −K_p e and τ = 1/K_p. Complex poles decay at the rate K_p/2; real ones at the
    slow root 2K_i/(K_p + √(K_p² − 4K_i)) (the cancellation-free form of (K_p − √(K_p² − 4K_i))/2).
    No decay (K_p = 0) is τ = ∞.

    >>> round(slow_time_constant(2.0, 0.3), 2)  # poles −0.163 and −1.837
    6.12
    >>> slow_time_constant(2.0, 1.0), slow_time_constant(2.0, 0.0), slow_time_constant(2.0, 6.0)
    (1.0, 0.5, 1.0)
    >>> slow_time_constant(0.0, 1.0)  # undamped: s = ±i
    inf
    """
    if kp <= 0.0:
        return math.inf
    if ki == 0.0:
        return 1.0 / kp
    disc = kp * kp - 4.0 * ki
    if disc < 0.0:
        return 2.0 / kp
    return (kp + math.sqrt(disc)) / (2.0 * ki)


def gain_warning(kp: float, ki: float, segment_1_s: float) -> str | None:
    """One line saying the gains are slow for a segment 1 of ``segment_1_s`` seconds, or None if they are not.

    >>> print(gain_warning(2.0, 0.3, 4.0))
    warning: Kp = 2, Ki = 0.3 give a slow closed-loop pole (s² + Kp·s + Ki = 0: time constant 6.12 s, more than 1/3 of segment 1's 4 s): an error decays slowly and can linger into the grasp. Critical damping for Kp = 2 is Ki = Kp²/4 = 1
    >>> gain_warning(2.0, 1.0, 4.0) is None
    True
    """
    tau = slow_time_constant(kp, ki)
    if tau <= SLOW_FRACTION * segment_1_s:
        return None
    tau_text = "infinite (no damping)" if math.isinf(tau) else f"{tau:.3g} s"
    suggestion = (f"Critical damping for Kp = {kp:g} is Ki = Kp²/4 = {kp * kp / 4.0:g}" if kp > 0.0
                  else "Raise Kp; critical damping is Ki = Kp²/4")
    return (f"warning: Kp = {kp:g}, Ki = {ki:g} give a slow closed-loop pole (s² + Kp·s + Ki = 0: time constant "
            f"{tau_text}, more than {Fraction(SLOW_FRACTION).limit_denominator(10)} of segment 1's {segment_1_s:g} s): an error decays slowly and can linger into the grasp. "
            f"{suggestion}")
