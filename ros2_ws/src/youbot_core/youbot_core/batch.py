"""Batch gain sweeps: the full closed-loop task for many (Kp, Ki) pairs at once, vectorised over the batch.

Every batch member runs exactly :func:`youbot_core.simulate.simulate`'s loop — FeedbackControl
with joint-limit avoidance, NextState with speed clipping, the gripper and the cube — but
each tick is one set of numpy operations on stacked arrays (B, ...) instead of B Python
loops. The arm kinematics are the same closed form (:func:`youbot_core.model.arm_kinematics`)
evaluated on arrays; the pseudoinverse follows :func:`youbot_core.fast.pinv_solve`'s rule per
member. The rare singular branches (a rotation near π in the error) are handed to the scalar
:func:`youbot_core.se3.log6` member by member, and the cube model runs per member only on the
ticks where the gripper command changes, through :func:`youbot_core.cube.cube_step` itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.sim_config import SimConfig
from youbot_core.control import column_scale, posture_rates, range_excess, redundancy_solve, to_column_order
from youbot_core.cube import cube_step
from youbot_core.errors import InputError
from youbot_core.fast import pinv_solve_stacked
from youbot_core.mecanum import SMALL_ROTATION, f6_matrix, f_matrix
from youbot_core.model import (
    CHASSIS_HEIGHT,
    N_ARM,
    N_WHEELS,
    T_B0,
    arm_kinematics,
    end_effector_pose,
)
from youbot_core.robot_plant import PlantState, initial_plant_state
from youbot_core.se3 import NEAR_PI, SMALL_ANGLE, log6, row_to_se3, trans_inv
from youbot_core.metrics import overshoot_fraction, settling_time
from youbot_core.simulate import summarize
from youbot_core.trajectory import TrajectoryPlan

Stack = NDArray[np.float64]


# --- stacked SE(3) helpers: (B, 4, 4) transforms, (B, 6) twists ------------------------------------------


def _cross(a: Stack, b: Stack) -> Stack:
    return np.cross(a, b)


def trans_inv_stacked(T: Stack) -> Stack:
    """T⁻¹ = (Rᵀ, −Rᵀp) for each transform of a (B, 4, 4) stack."""
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[:, :3, :3], 1, 2)
    out[:, :3, :3] = Rt
    out[:, :3, 3] = -np.einsum("bij,bj->bi", Rt, T[:, :3, 3])
    out[:, 3, 3] = 1.0
    return out


def adjoint_stacked(T: Stack) -> Stack:
    """[Ad_T] (B, 6, 6) = [[R, 0], [[p]R, R]] for a (B, 4, 4) stack."""
    R, p = T[:, :3, :3], T[:, :3, 3]
    out = np.zeros((len(T), 6, 6))
    out[:, :3, :3] = R
    out[:, 3:, 3:] = R
    # [p]R, column by column: p × R[:, j].
    out[:, 3:, :3] = np.swapaxes(_cross(p[:, None, :], np.swapaxes(R, 1, 2)), 1, 2)
    return out


def log6_stacked(T: Stack) -> Stack:
    """:func:`youbot_core.se3.log6` of each transform of a (B, 4, 4) stack -> (B, 6).

    Generic and θ ≈ 0 branches are vectorised with the same thresholds as log6; members near
    θ = π go through log6 itself.

    >>> from youbot_core.se3 import exp6
    >>> S = np.array([[0, 0, 1.0, 1, 0, 0], [1e-8, 0, 0, 0, 0.2, 0], [0, 0, 0, 1, 2, 3]])
    >>> T = np.array([exp6(s) for s in S])
    >>> bool(np.allclose(log6_stacked(T), [log6(t) for t in T], atol=1e-15))
    True
    """
    R, p = T[:, :3, :3], T[:, :3, 3]
    vee = 0.5 * np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
    sin_theta = np.sqrt(np.einsum("bi,bi->b", vee, vee))
    cos_theta = 0.5 * (R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2] - 1.0)
    theta = np.arctan2(sin_theta, cos_theta)
    out = np.empty((len(T), 6))
    small = theta < SMALL_ANGLE
    near_pi = (math.pi - theta) < NEAR_PI
    generic = ~(small | near_pi)
    if np.any(small):
        w = vee[small]
        out[small, :3] = w
        out[small, 3:] = p[small] - 0.5 * _cross(w, p[small])
    if np.any(generic):
        th = theta[generic]
        axis = vee[generic] / sin_theta[generic][:, None]
        pg = p[generic]
        wxp = _cross(axis, pg)
        # θ·G⁻¹(θ)p = p − (θ/2)[ω̂]p + (1 − (θ/2)cot(θ/2))[ω̂]²p.
        half = 0.5 * th
        coeff = 1.0 - half * np.cos(half) / np.sin(half)
        out[generic, :3] = axis * th[:, None]
        out[generic, 3:] = pg - half[:, None] * wxp + coeff[:, None] * _cross(axis, wxp)
    for b in np.flatnonzero(near_pi):
        out[b] = log6(T[b])
    return out


def adjoint_apply_stacked(T: Stack, V: NDArray[np.float64]) -> Stack:
    """[Ad_T] V for each transform of a (B, 4, 4) stack and one twist V (6): (Rω, p×Rω + Rv)."""
    R, p = T[:, :3, :3], T[:, :3, 3]
    Rw = R @ V[:3]
    return np.concatenate([Rw, _cross(p, Rw) + R @ V[3:]], axis=1)


def odometry_stacked(q: Stack, delta_wheels: Stack, F: NDArray[np.float64]) -> Stack:
    """:func:`youbot_core.mecanum.odometry_step` for (B, 3) chassis and (B, 4) wheel increments."""
    twist = delta_wheels @ F.T
    w, vx, vy = twist[:, 0], twist[:, 1], twist[:, 2]
    straight = np.abs(w) < SMALL_ROTATION
    w_safe = np.where(straight, 1.0, w)
    s, c = np.sin(w_safe), np.cos(w_safe)
    dphi = np.where(straight, 0.0, w)
    dx = np.where(straight, vx, (vx * s + vy * (c - 1.0)) / w_safe)
    dy = np.where(straight, vy, (vy * s + vx * (1.0 - c)) / w_safe)
    cp, sp = np.cos(q[:, 0]), np.sin(q[:, 0])
    return np.stack([q[:, 0] + dphi, q[:, 1] + cp * dx - sp * dy, q[:, 2] + sp * dx + cp * dy], axis=1)


# --- the batch run ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BatchResult:
    """B closed-loop runs of one task. Arrays lead with the batch axis: ``xerr`` (B, N−1, 6), ..."""

    config: SimConfig
    plan: TrajectoryPlan
    kp: NDArray[np.float64]
    ki: NDArray[np.float64]
    configs: NDArray[np.float64] | None  #: (B, N, 12), or None when not kept
    xerr: NDArray[np.float64]
    limited: NDArray[np.bool_]  #: (B, N−1, 5)
    saturated: NDArray[np.bool_]  #: (B, N−1)
    finals: tuple[PlantState, ...]

    def summary(self, b: int) -> dict:
        """Member b's summary, exactly :meth:`SimResult.summary` of the single run, plus overshoot."""
        cfg = self.config.override("control", kp=float(self.kp[b]), ki=float(self.ki[b]))
        plan = self.plan
        out = summarize(cfg, plan, self.xerr[b], self.limited[b], self.saturated[b], self.finals[b])
        out["overshoot"] = overshoot_fraction(self.xerr[b], round(plan.segment_durations_s[0] / plan.dt)).tolist()
        return out


def simulate_batch(cfg: SimConfig, kp, ki, *, keep_configs: bool = False, max_ticks: int | None = None,
                   progress: Callable[[int], None] | None = None) -> BatchResult:
    """Run ``cfg``'s task for every (kp[b], ki[b]) (scalars, 1/s and 1/s²) at once.

    Everything but the gains comes from ``cfg``; member b equals
    ``simulate(cfg.override("control", kp=kp[b], ki=ki[b]))`` to about 1e-12. ``max_ticks``
    stops after that many servo ticks (smoke runs); the summaries then describe the cut run.
    ``progress(n)`` is called every 100 ticks, as by ``simulate``.
    """
    kp = np.atleast_1d(np.asarray(kp, dtype=float))
    ki = np.atleast_1d(np.asarray(ki, dtype=float))
    if kp.ndim != 1 or kp.shape != ki.shape or len(kp) == 0:
        raise InputError(f"kp and ki must be equal-length non-empty 1-D gain lists, got shapes {kp.shape} and {ki.shape}")
    if not (np.all(np.isfinite(kp)) and np.all(np.isfinite(ki)) and np.all(kp >= 0) and np.all(ki >= 0)):
        raise InputError("kp and ki must be finite and >= 0")
    task, ctl, plant = cfg.task, cfg.control, cfg.plant
    plan = cfg.plan()
    rows, dt = plan.rows, plan.dt
    if max_ticks is not None:
        if max_ticks < 1:
            raise InputError(f"max_ticks must be >= 1, got {max_ticks}")
        rows = rows[: max_ticks + 1]
    n, B = len(rows), len(kp)
    tce_grasp, tol = task.tce_grasp(), plant.grasp_tolerance
    limits = ctl.joint_limits if ctl.joint_limit_avoidance else None
    scale = column_scale(ctl.wheel_weight)  # the weighted pseudoinverse, as feedback_step
    max_speed = plant.max_speed
    column_limits = to_column_order(max_speed)
    F6, F = f6_matrix(), f_matrix()
    T_0B = trans_inv(T_B0)

    start = initial_plant_state(task.initial_robot_config(), rows[0, 12], task.tsc_initial())
    cubes = [start.cube] * B
    q = np.tile(start.config, (B, 1))
    integral = np.zeros((B, 6))
    configs = np.empty((B, n, 12)) if keep_configs else None
    if configs is not None:
        configs[:, 0] = q
    xerr = np.empty((B, n - 1, 6))
    limited = np.zeros((B, n - 1, N_ARM), dtype=bool)
    saturated = np.zeros((B, n - 1), dtype=bool)
    kp_col, ki_col = kp[:, None], ki[:, None]
    Xd_next = row_to_se3(rows[0])
    for i in range(n - 1):
        if progress is not None and i % 100 == 99:
            progress(100)
        Xd, Xd_next = Xd_next, row_to_se3(rows[i + 1])
        vd = log6(trans_inv(Xd) @ Xd_next) / dt
        thetas = q[:, 3 : 3 + N_ARM]
        fk_rows, cols = arm_kinematics(np.cos(thetas.T), np.sin(thetas.T))
        T0e = np.zeros((B, 4, 4))
        T0e[:, :3, :] = np.moveaxis(np.array(fk_rows), 2, 0)
        T0e[:, 3, 3] = 1.0
        cphi, sphi = np.cos(q[:, 0]), np.sin(q[:, 0])
        Tsb = np.zeros((B, 4, 4))
        Tsb[:, 0, 0], Tsb[:, 0, 1], Tsb[:, 1, 0], Tsb[:, 1, 1] = cphi, -sphi, sphi, cphi
        Tsb[:, 0, 3], Tsb[:, 1, 3], Tsb[:, 2, 3] = q[:, 1], q[:, 2], CHASSIS_HEIGHT
        Tsb[:, 2, 2] = Tsb[:, 3, 3] = 1.0
        X = Tsb @ T_B0 @ T0e
        X_inv_Xd = trans_inv_stacked(X) @ Xd
        e = log6_stacked(X_inv_Xd)
        integral = integral + e * dt
        v = adjoint_apply_stacked(X_inv_Xd, vd) + kp_col * e + ki_col * integral

        je = np.empty((B, 6, N_WHEELS + N_ARM))
        je[:, :, :N_WHEELS] = adjoint_stacked(trans_inv_stacked(T0e) @ T_0B) @ F6
        je[:, :, N_WHEELS:] = np.moveaxis(np.array(cols), 2, 0).transpose(0, 2, 1)
        preferred = posture_rates(thetas, limits, ctl.posture_gain)
        speeds = redundancy_solve(je, v, scale, preferred, ctl.pinv_tol, pinv_solve_stacked, column_limits)
        held = np.zeros((B, N_ARM), dtype=bool)
        if limits is not None:
            # The single loop's rule, member by member: hold the joints a step would carry past a
            # limit, zero their columns, re-solve; repeat while some member has a new joint out.
            active = np.arange(B)
            excess_now = range_excess(thetas, limits)
            for _ in range(N_ARM):
                nxt = thetas[active] + speeds[active, N_WHEELS:] * dt
                out = ~held[active] & (range_excess(nxt, limits) > excess_now[active])
                moved = np.any(out, axis=1)
                if not np.any(moved):
                    break
                active, out = active[moved], out[moved]
                held[active] |= out
                sub = je[active]
                sub[:, :, N_WHEELS:][np.repeat(out[:, None, :], 6, axis=1)] = 0.0
                je[active] = sub
                pref = preferred[active]
                pref[:, N_WHEELS:][out] = 0.0  # a held joint stays put
                preferred[active] = pref
                speeds[active] = redundancy_solve(sub, v[active], scale, pref, ctl.pinv_tol, pinv_solve_stacked,
                                                  column_limits)
        controls = np.concatenate([speeds[:, N_WHEELS:], speeds[:, :N_WHEELS]], axis=1)

        # NextState, then the cube (only where the gripper command changes, as plant_step).
        saturated[:, i] = np.any(np.abs(controls) > max_speed, axis=1)
        u = np.clip(controls, -max_speed, max_speed)
        dw = u[:, N_ARM:] * dt
        nq = np.empty_like(q)
        nq[:, :3] = odometry_stacked(q[:, :3], dw, F)
        nq[:, 3 : 3 + N_ARM] = thetas + u[:, :N_ARM] * dt
        nq[:, 3 + N_ARM :] = q[:, 3 + N_ARM :] + dw
        q = nq
        g_was, g_now = float(rows[i, 12]), float(rows[i + 1, 12])
        if g_was != g_now or i == n - 2:
            cubes = [cube_step(c, end_effector_pose(q[b]), g_was, g_now, tce_grasp, tol) for b, c in enumerate(cubes)]
        if configs is not None:
            configs[:, i + 1] = q
        xerr[:, i] = e
        limited[:, i] = held
    g_last = float(rows[n - 1, 12])
    finals = tuple(PlantState(q[b].copy(), g_last, cubes[b], bool(saturated[b, -1])) for b in range(B))
    return BatchResult(cfg, plan, kp, ki, configs, xerr, limited, saturated, finals)


def sweep_rows(result: BatchResult) -> list[dict]:
    """One CSV row per pair: gains, settling time, overshoot per component, final error, success."""
    plan_dt = result.config.dt
    out = []
    for b in range(len(result.kp)):
        s = result.summary(b)
        row = {"kp": float(result.kp[b]), "ki": float(result.ki[b]),
               "settling_time_s": settling_time(result.xerr[b], plan_dt)}
        row.update({f"overshoot_{c}": o for c, o in zip(("wx", "wy", "wz", "vx", "vy", "vz"), s["overshoot"])})
        row.update({"overshoot_max": max(s["overshoot"]), "xerr_final_norm": s["xerr_final_norm"],
                    "cube_goal_position_error_m": s["cube_goal_position_error_m"],
                    "joint_limit_hits": s["joint_limit_hits"], "speed_saturations": s["speed_saturations"],
                    "success": s["success"]})
        out.append(row)
    return out
