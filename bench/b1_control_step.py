"""B1: one default-task control step (feedback_control + next_state) against modern_robotics.

Both steps get the same inputs: the configuration, reference pair and integral at ticks
sampled along the default run. The modern_robotics step is the one its users write:
FKinBody, JacobianBody, MatrixLog6 (twice), Adjoint, pinv(·, 1e-3) with the same joint-limit
column zeroing, then a NextState built from MatrixExp6 of the chassis twist.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import time

import modern_robotics as mr
import numpy as np

from youbot_core import SimConfig, feedback_control, next_state, shipped_config, simulate
from youbot_core.control import feedback_step
from youbot_core.mecanum import f6_matrix
from youbot_core.model import B_LIST, CHASSIS_HEIGHT, M_0E, N_ARM, N_WHEELS, T_B0
from youbot_core.se3 import row_to_se3

F6 = f6_matrix()


def mr_step(q, xd, xd_next, kp, ki, dt, integral, limits, max_speed, rcond=1e-3):
    """(next configuration, controls θ̇ then u) of the same step written with modern_robotics."""
    phi, x, y = q[0], q[1], q[2]
    thetas = q[3:8]
    tsb = np.array([[np.cos(phi), -np.sin(phi), 0, x], [np.sin(phi), np.cos(phi), 0, y],
                    [0, 0, 1, CHASSIS_HEIGHT], [0, 0, 0, 1]])
    t0e = mr.FKinBody(M_0E, B_LIST, thetas)
    X = tsb @ T_B0 @ t0e
    x_inv_xd = mr.TransInv(X) @ xd
    xerr = mr.se3ToVec(mr.MatrixLog6(x_inv_xd))
    vd = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(xd) @ xd_next)) / dt
    integral = integral + xerr * dt
    v = mr.Adjoint(x_inv_xd) @ vd + kp * xerr + ki * integral
    je = np.hstack([mr.Adjoint(mr.TransInv(t0e) @ mr.TransInv(T_B0)) @ F6, mr.JacobianBody(B_LIST, thetas)])
    speeds = np.linalg.pinv(je, rcond) @ v
    held: list[int] = []
    for _ in range(N_ARM):
        nxt = thetas + speeds[N_WHEELS:] * dt
        out = [j for j in range(N_ARM) if j not in held and not limits[j, 0] <= nxt[j] <= limits[j, 1]]
        if not out:
            break
        held.extend(out)
        je[:, [N_WHEELS + j for j in out]] = 0.0
        speeds = np.linalg.pinv(je, rcond) @ v
    controls = np.concatenate([speeds[N_WHEELS:], speeds[:N_WHEELS]])
    # NextState: clip, Euler on joints and wheels, the chassis by exp of its body twist.
    u = np.clip(controls, -max_speed, max_speed)
    dw = u[N_ARM:] * dt
    vb6 = F6 @ dw
    tsb_next = tsb @ mr.MatrixExp6(mr.VecTose3(vb6))
    out_q = np.concatenate([[phi + vb6[2], tsb_next[0, 3], tsb_next[1, 3]], thetas + u[:N_ARM] * dt, q[8:12] + dw])
    return out_q, controls


#: modern_robotics' NearZero threshold: below it MatrixExp6 drops the rotation (e^[B]θ ≈ (I, vθ))
#: and MatrixLog3's arccos has lost the angle; our exp/log keep it with Taylor branches.
MR_NEAR_ZERO = 1e-6


def mr_drops_a_rotation(q, xd, xd_next) -> bool:
    """Whether modern_robotics' step loses a rotation below MR_NEAR_ZERO (so it is off by ~1e-7).

    A joint angle 0 < |θ| < 1e-6 (FKinBody and JacobianBody), or an X_err or V_d rotation of
    0 < θ < 1e-6 (MatrixLog6), where MR's result is inexact and ours is not.
    """
    from youbot_core.model import end_effector_pose
    from youbot_core.se3 import rotation_angle, trans_inv

    small = [abs(float(t)) for t in q[3:8]]
    small += [rotation_angle((trans_inv(end_effector_pose(q)) @ xd)[:3, :3]),
              rotation_angle((trans_inv(xd) @ xd_next)[:3, :3])]
    return any(0.0 < a < MR_NEAR_ZERO for a in small)


def default_inputs(every: int = 10, max_ticks: int | None = None):
    """(config, kp, ki, list of (q, X_d, X_d,next, ∫X_err)) at every ``every``-th tick of the default run."""
    cfg = SimConfig.from_file(shipped_config("default"))
    run = simulate(cfg)
    rows, dt = run.plan.rows, run.plan.dt
    n = len(run.xerr) if max_ticks is None else min(max_ticks, len(run.xerr))
    integral = np.zeros(6)
    samples = []
    for i in range(n):
        if i % every == 0:
            samples.append((run.configs[i], row_to_se3(rows[i]), row_to_se3(rows[i + 1]), integral.copy()))
        integral = integral + run.xerr[i] * dt
    return cfg, samples


def _timed(fn, samples, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for s in samples:
            fn(*s)
        times.append((time.perf_counter() - t0) / len(samples))
    return times


def run(quick: bool = False) -> dict:
    """Time both steps on the same inputs; assert they agree to 1e-9."""
    cfg, samples = default_inputs(every=50 if quick else 10, max_ticks=200 if quick else None)
    ctl, dt = cfg.control, cfg.dt
    limits, max_speed = ctl.joint_limits, cfg.plant.max_speed
    Kp, Ki = ctl.kp * np.eye(6), ctl.ki * np.eye(6)

    def ours(q, xd, xn, acc):
        fb = feedback_control(q, xd, xn, ctl.kp, ctl.ki, dt, acc, joint_limits=limits, pinv_tol=ctl.pinv_tol)
        return next_state(q, fb.controls, dt, max_speed), fb.controls

    def ours_kernel(q, xd, xn, acc):
        # The same step without the public API's input checks (what a servo loop on a validated plan runs).
        fb = feedback_step(q, xd, xn, Kp, Ki, dt, acc, limits, ctl.pinv_tol)
        return next_state(q, fb.controls, dt, max_speed), fb.controls

    def theirs(q, xd, xn, acc):
        return mr_step(q, xd, xn, ctl.kp, ctl.ki, dt, acc, limits, max_speed, ctl.pinv_tol)

    worst, worst_near_zero, near_zero = 0.0, 0.0, 0
    for s in samples:
        (qa, ca), (qk, ck), (qb, cb) = ours(*s), ours_kernel(*s), theirs(*s)
        diff = max(float(np.max(np.abs(qa - qb))), float(np.max(np.abs(ca - cb))),
                   float(np.max(np.abs(qk - qb))), float(np.max(np.abs(ck - cb))))
        if mr_drops_a_rotation(s[0], s[1], s[2]):
            near_zero += 1
            worst_near_zero = max(worst_near_zero, diff)
        else:
            worst = max(worst, diff)
    assert worst <= 1e-9, f"B1: our step and the modern_robotics step differ by {worst:.3g} > 1e-9"

    repeats = 3 if quick else 7
    t_ours, t_kernel, t_mr = (_timed(f, samples, repeats) for f in (ours, ours_kernel, theirs))
    ratio = float(np.median(t_mr) / np.median(t_ours))
    ratio_kernel = float(np.median(t_mr) / np.median(t_kernel))

    prof = cProfile.Profile()
    prof.enable()
    for s in samples:
        ours(*s)
    prof.disable()
    buf = io.StringIO()
    stats = pstats.Stats(prof, stream=buf)
    top = _top_functions(stats, 12)
    total = sum(v[2] for v in stats.stats.values()) or 1.0
    cum = {}
    for (_path, _line, name), (_cc, _n, _tt, ct, _callers) in stats.stats.items():
        if name in ("as_se3", "gain_matrix", "finite_vector", "log6", "pinv_solve", "arm_fk_and_jacobian",
                    "adjoint", "trans_inv", "next_state"):
            cum[name] = cum.get(name, 0.0) + ct
    notes = "cumulative share of the profiled step: " + ", ".join(
        f"{k} {v / total * 100:.0f}%" for k, v in sorted(cum.items(), key=lambda kv: -kv[1]))
    return {
        "id": "B1",
        "what": "control step (feedback_control + next_state) vs modern_robotics, same inputs",
        "samples": len(samples),
        "repeats": repeats,
        "max_abs_difference": worst,
        "samples_where_mr_drops_a_rotation": near_zero,
        "max_abs_difference_there": worst_near_zero,
        "ours_us": _stats_us(t_ours),
        "ours_unchecked_us": _stats_us(t_kernel),
        "modern_robotics_us": _stats_us(t_mr),
        "speedup": ratio,
        "speedup_unchecked": ratio_kernel,
        "measured": f"{ratio:.1f}x ({np.median(t_ours) * 1e6:.0f} us vs {np.median(t_mr) * 1e6:.0f} us); "
                    f"without input checks {ratio_kernel:.1f}x ({np.median(t_kernel) * 1e6:.0f} us); "
                    f"agree to {worst:.1e}"
                    + (f" ({near_zero} of {len(samples)} samples excluded: MR's NearZero branch, up to "
                       f"{worst_near_zero:.1e})" if near_zero else ""),
        "target": ">= 30x, agree to 1e-9",
        "met": ratio >= 30.0,
        "profile_top": top,
        "notes": notes,
    }


def _stats_us(times) -> dict:
    t = np.asarray(times) * 1e6
    return {"median": float(np.median(t)), "min": float(t.min()), "max": float(t.max())}


def _top_functions(stats: pstats.Stats, n: int) -> list[dict]:
    """The n functions with the most own time, as share of the profiled total."""
    total = sum(v[2] for v in stats.stats.values()) or 1.0
    rows = sorted(stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)[:n]
    out = []
    for (path, line, name), (_cc, ncalls, tottime, cumtime, _callers) in rows:
        where = path.split("site-packages/")[-1].split("youbot_core/")[-1]
        out.append({"function": f"{where}:{line}({name})", "calls": ncalls,
                    "own_share": round(tottime / total, 3), "cum_s": round(cumtime, 4)})
    return out
