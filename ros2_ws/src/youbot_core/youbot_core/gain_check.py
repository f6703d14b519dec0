"""The gain check at start-up: will the PI loop, as the servo runs it, bring the start error down in segment 1?

**The sampled loop.** The servo runs every dt = 0.01/k s. On a tick the law integrates first
(:meth:`youbot_core.control.ControlLaw.integrate`, with the configured anti-windup) and then commands the
twist V = K_p X_err + K_i ∫X_err on top of the feedforward, which carries the reference's own motion; the
robot moves by V·dt, so per component of X_err::

    I_{n+1} = I_n + e_n·dt                       (before any anti-windup)
    e_{n+1} = e_n − dt·(K_p e_n + K_i I_{n+1})

With a = K_p dt and b = K_i dt² that is the closed form z² − (2 − a − b)·z + (1 − a) = 0 for the poles,
stable (Jury's test) exactly when 0 < a < 2 and 0 < b < 4 − 2a; with K_i = 0 the integral has no gain
and the error is first order, e_{n+1} = (1 − a) e_n, stable when 0 < a < 2. Outside those bounds the
error grows every tick until the speed limits hold it: it never settles, whatever the anti-windup
(``--kp 250`` at k = 1: a = 2.5; ``--ki 1e6``: b = 100). That is :func:`sampled_poles` and the first
branch of :func:`gain_warning`; the continuous s² + K_p s + K_i = 0 is its limit dt → 0.

**The clamp and the speed limits.** Inside the stable region the anti-windup decides what the integral
does with the start error: the textbook integral (``none``) charges with the whole of it, and its slow
pole (K_p = 2, K_i = 0.3: 6.1 s) drags the error for seconds; the product's clamp caps ∫X_err at ±L per
component, so the integral only adds a bounded push K_i·L that *speeds up* the start (K_i = 0.3 settles
in 2.06 s, K_i = 0 in 2.18 s on the default task) and leaves a residue of about K_i·L/K_p; a K_i·L
larger than the twist the robot can deliver saturates its speeds and the loop rings (K_p = 2, K_i = 700
never settles). No closed form covers the clamp and the speed limits together, so the check runs the
sampled loop itself (:class:`LoopModel`): the six components from the task's start error X_err(0), the
law's own ``integrate``, the speeds S·pinv(J_e S)·V of J_e at the start pose clipped to the plant's
limits, for two segment-1 lengths. Where its ‖X_err‖ is not below
:data:`youbot_core.metrics.SETTLE_THRESHOLD` by the end of segment 1 (the capstone's criterion: the start
error is gone before the grasp), ``youbot-sim``, ``youbot-launch``, ``youbot-tune`` and ``youbot-analyze``
print one line. It is a warning, never a refusal. Left out of the model: the Jacobian's change along the
way, joint-limit holds and the posture motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from youbot_core.metrics import SETTLE_THRESHOLD

if TYPE_CHECKING:  # for the annotations only: sim_config imports this module
    from youbot_core.control import ControlLaw
    from youbot_core.sim_config import SimConfig

#: How many segment-1 lengths the model runs, at most :data:`HORIZON_MAX_S`: enough to say when a slow start
#: settles; a loop settled by then stays settled. The model stops early once every error and integral is
#: :data:`QUIET` times below the settling threshold: a stable loop never leaves that again.
HORIZON_SEGMENTS = 2
HORIZON_MAX_S = 60.0
QUIET = 1e-3


def sampled_poles(kp: float, ki: float, dt: float) -> tuple[complex, complex]:
    """The roots of z² − (2 − K_p dt − K_i dt²)·z + (1 − K_p dt) = 0 (K_p 1/s, K_i 1/s², dt s).

    >>> [round(abs(z), 4) for z in sampled_poles(2.0, 0.0, 0.01)]  # 1 − K_p dt, and the gainless integral's 1
    [1.0, 0.98]
    >>> max(abs(z) for z in sampled_poles(250.0, 0.0, 0.01)) > 1  # K_p dt = 2.5
    True
    """
    a, b = kp * dt, ki * dt * dt
    roots = np.roots([1.0, -(2.0 - a - b), 1.0 - a])
    return tuple(sorted((complex(z) for z in roots), key=abs, reverse=True))  # type: ignore[return-value]


def stability_bounds(kp: float, dt: float) -> tuple[float, float]:
    """(the largest K_p, the largest K_i at this K_p) of a stable sampled loop: K_p < 2/dt, K_i < (4 − 2 K_p dt)/dt².

    >>> stability_bounds(2.0, 0.01)
    (200.0, 39600.0)
    """
    return 2.0 / dt, (4.0 - 2.0 * kp * dt) / (dt * dt)


def sampled_stable(kp: float, ki: float, dt: float) -> bool:
    """Jury's test of the sampled loop: 0 < K_p dt < 2 and, with an integral, 0 < K_i dt² < 4 − 2 K_p dt.

    K_i = 0 is its own branch: the pole z = 1 then belongs to an integral with no gain, not to the error.

    >>> sampled_stable(2.0, 0.0, 0.01), sampled_stable(199.0, 0.0, 0.01), sampled_stable(201.0, 0.0, 0.01)
    (True, True, False)
    >>> sampled_stable(2.0, 39_000.0, 0.01), sampled_stable(2.0, 40_000.0, 0.01), sampled_stable(0.0, 1.0, 0.01)
    (True, False, False)
    """
    a, b = kp * dt, ki * dt * dt
    if not 0.0 < a < 2.0:
        return False
    return ki == 0.0 or 0.0 < b < 4.0 - 2.0 * a


def p_gain_for(settle_s: float, start_error: float, dt: float, threshold: float = SETTLE_THRESHOLD) -> float:
    """The least K_p (1/s) whose P loop alone brings ‖X_err‖ from ``start_error`` below ``threshold`` within
    ``settle_s``: ‖e_n‖ = (1 − K_p dt)^n ‖e_0‖ ≤ threshold at n = settle_s/dt, so K_p = (1 − (thr/‖e_0‖)^(1/n))/dt.

    >>> round(p_gain_for(6.85, 0.8126, 0.01), 3)  # the default task's start error and segment 1
    0.64
    """
    n = max(1, math.floor(settle_s / dt + 1e-9))
    if start_error <= threshold:
        return 0.0
    return (1.0 - (threshold / start_error) ** (1.0 / n)) / dt


@dataclass(frozen=True)
class LoopModel:
    """The sampled loop of the module docstring at the task's start pose: the start error ``xerr0`` (6), the
    end-effector Jacobian ``je`` (6×9, J_e's column order), its solve ``solve`` (9×6: S·pinv(J_e S)), the speed
    limits ``limits`` (9, rad/s) and the law (its dt, anti-windup and integrate)."""

    law: ControlLaw  #: its dt, anti-windup and integrate
    xerr0: NDArray[np.float64]
    je: NDArray[np.float64]
    solve: NDArray[np.float64]
    limits: NDArray[np.float64]

    @classmethod
    def of(cls, cfg: SimConfig) -> LoopModel:
        """The model of ``cfg`` (a :class:`youbot_core.sim_config.SimConfig`): its law, task start and plant."""
        from youbot_core.control import ControlLaw, body_jacobian, end_effector_twists, pseudoinverse

        law = ControlLaw.from_config(cfg.control, cfg.plant)
        q = np.asarray(cfg.task.initial_config, dtype=float)
        xd = cfg.task.tse_initial()
        xerr0, _, _, t0e, j_arm = end_effector_twists(q, xd, xd, law.dt)
        je = body_jacobian(t0e, j_arm, law.geom)
        scale = law.column_scale
        pinv, _ = pseudoinverse(je * scale, law.pinv_tol)
        limits = law.speed_limits if law.speed_limits is not None else np.full(je.shape[1], np.inf)  # no limits
        return cls(law, xerr0, je, scale[:, None] * pinv, limits)

    def settling_ticks(self, kp, ki, ticks: int) -> NDArray[np.int64]:
        """For each pair (kp[b], ki[b]): the tick after which ‖X_err‖ stays below the settling threshold, or -1
        when it is still above at the last of ``ticks`` ticks (as :func:`youbot_core.metrics.settling_time`)."""
        kp = np.atleast_1d(np.asarray(kp, dtype=float))[:, None]
        ki = np.atleast_1d(np.asarray(ki, dtype=float))[:, None]
        e = np.tile(self.xerr0, (len(kp), 1))
        integral = np.zeros_like(e)
        last_above = np.zeros(len(kp), dtype=np.int64)
        dt = self.law.dt
        with np.errstate(over="ignore", invalid="ignore"):
            for n in range(ticks):
                norms = np.linalg.norm(e, axis=1)
                last_above[~(norms < SETTLE_THRESHOLD)] = n + 1  # a NaN counts as above
                if n % 100 == 0 and np.all(norms + np.linalg.norm(integral, axis=1) < QUIET * SETTLE_THRESHOLD):
                    break
                integral = self.law.integrate(integral, e)
                speeds = (kp * e + ki * integral) @ self.solve.T
                e = e - dt * (np.clip(speeds, -self.limits, self.limits) @ self.je.T)
        return np.where(last_above >= ticks, -1, last_above)


def horizon_ticks(segment_1_s: float, dt: float) -> int:
    """How many ticks the model runs: :data:`HORIZON_SEGMENTS` segment 1s, at most :data:`HORIZON_MAX_S`.

    >>> horizon_ticks(6.85, 0.01), horizon_ticks(900.0, 0.01)
    (1370, 6000)
    """
    return max(1, round(min(HORIZON_SEGMENTS * segment_1_s, HORIZON_MAX_S) / dt))


def settles_in_segment_1(ticks: NDArray[np.int64], dt: float, segment_1_s: float) -> NDArray[np.bool_]:
    """Whether :meth:`LoopModel.settling_ticks` says the error is settled by the end of segment 1."""
    return (ticks >= 0) & (ticks * dt <= min(segment_1_s, HORIZON_MAX_S) + 1e-9)


def warned_pairs(kp, ki, segment_1_s: float, model: LoopModel) -> NDArray[np.bool_]:
    """For each pair (kp[b], ki[b]), whether :func:`gain_warning` warns: the whole grid of a sweep at once."""
    kp, ki = np.atleast_1d(np.asarray(kp, dtype=float)), np.atleast_1d(np.asarray(ki, dtype=float))
    dt = model.law.dt
    stable = np.array([sampled_stable(p, i, dt) for p, i in zip(kp.tolist(), ki.tolist(), strict=True)], dtype=bool)
    out = ~stable
    if np.any(stable):
        ticks = model.settling_ticks(kp[stable], ki[stable], horizon_ticks(segment_1_s, dt))
        out[stable] = ~settles_in_segment_1(ticks, dt, segment_1_s)
    return out


def gain_warning(kp: float, ki: float, segment_1_s: float, model: LoopModel) -> str | None:
    """One line when the gains will not bring the start error below the settling threshold in segment 1
    (``segment_1_s`` s), or None when they will (module docstring).

    >>> from youbot_core.sim_config import SimConfig
    >>> cfg = SimConfig()  # the default task, Kp = 2, Ki = 0, the clamp
    >>> m = LoopModel.of(cfg)
    >>> gain_warning(2.0, 0.0, cfg.segment_1_s, m) is None, gain_warning(2.0, 0.3, cfg.segment_1_s, m) is None
    (True, True)
    >>> print(gain_warning(250.0, 0.0, cfg.segment_1_s, m))  # doctest: +ELLIPSIS
    warning: Kp = 250, Ki = 0 make the sampled servo loop unstable at dt = 0.01 s (Kp·dt = 2.5 ≥ 2: ...
    >>> print(gain_warning(0.3, 0.0, cfg.segment_1_s, m))  # doctest: +ELLIPSIS
    warning: Kp = 0.3, Ki = 0 (anti_windup clamp) leave the start error |X_err| = 0.813 above 0.01 at the end ...
    >>> gain_warning(0.3, 0.0, cfg.segment_1_s, m).split("end of segment 1 ")[1]  # doctest: +ELLIPSIS
    '(6.85 s; it does not settle within 13.7 s): ... Raise Kp (Kp = 0.64 alone settles within segment 1)'
    """
    law = model.law
    dt = law.dt
    start = float(np.linalg.norm(model.xerr0))
    kp_min = p_gain_for(segment_1_s, start, dt)
    head = f"warning: Kp = {kp:g}, Ki = {ki:g}"
    if kp <= 0.0:  # a = 0: the pole 1 − a sits on the unit circle, nothing decays
        return (
            f"{head}: no proportional gain, so nothing damps the error (without Ki nothing corrects it at all): "
            f"the start error |X_err| = {start:.3g} never settles. Raise Kp (Kp = {kp_min:.3g} alone settles "
            "within segment 1)"
        )
    if not sampled_stable(kp, ki, dt):
        kp_max, ki_max = stability_bounds(kp, dt)
        bound = (
            f"Kp·dt = {kp * dt:.3g} ≥ 2: stable only for Kp < {kp_max:g} 1/s at this servo rate"
            if kp * dt >= 2.0
            else f"Ki·dt² = {ki * dt * dt:.3g} ≥ 4 − 2·Kp·dt = {4.0 - 2.0 * kp * dt:.3g}: stable only for "
            f"Ki < {ki_max:.4g} 1/s² at Kp = {kp:g}"
        )
        return (
            f"{head} make the sampled servo loop unstable at dt = {dt:g} s ({bound}): the error grows until the "
            "speed limits hold it, and never settles"
        )
    ticks = int(model.settling_ticks([kp], [ki], horizon_ticks(segment_1_s, dt))[0])
    if settles_in_segment_1(np.array([ticks]), dt, segment_1_s)[0]:
        return None
    when = (
        f"it settles at {ticks * dt:.3g} s"
        if ticks >= 0
        else f"it does not settle within {horizon_ticks(segment_1_s, dt) * dt:.3g} s"
    )
    hint = (
        f"Raise Kp (Kp = {kp_min:.3g} alone settles within segment 1)"
        if kp < kp_min
        else f"Lower Ki (at Kp = {kp:g}, Ki = 0 settles within segment 1)"
        if 0 <= int(model.settling_ticks([kp], [0.0], round(segment_1_s / dt))[0])
        else "Raise Kp or lower Ki"
    )
    return (
        f"warning: Kp = {kp:g}, Ki = {ki:g} (anti_windup {law.anti_windup}) leave the start error |X_err| = "
        f"{start:.3g} above {SETTLE_THRESHOLD:g} at the end of segment 1 ({segment_1_s:g} s; {when}): it can "
        f"linger into the grasp. {hint}"
    )
