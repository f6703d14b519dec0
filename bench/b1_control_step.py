"""B1: one servo step (control law + NextState) as it ships, against modern_robotics on the same inputs.

Timed per step, on the same samples:

- **shipped**: ``servo.control_step`` with ``ControlLaw.from_config`` of the default config (weighted
  pseudoinverse, posture task, its re-solve and the joint-limit holds) then ``servo.next_state``: what
  the controller and plant nodes run each tick (the compiled kernel);
- **textbook**: the same path with the capstone's law (plain pinv, rcond 1e-3, joint-limit holds);
- **modern_robotics**: the capstone's step as its users write it: FKinBody, JacobianBody, MatrixLog6
  (twice), Adjoint, pinv(·, 1e-3) with the same joint-limit column zeroing, and a NextState built
  from MatrixExp6 of the chassis twist;
- the shipped law's **numpy reference** (control.feedback_step, the fallback), for scale.

Agreement uses every sample: the textbook step against modern_robotics, and the shipped step
against its numpy reference. The samples are the default run's states at every 10th tick, each with
a seeded tracking error on the reference (up to 0.3 rad and 0.3 m per component) and joint angles
below 1e-6 rad set to 0: modern_robotics' NearZero shortcut (1e-6) drops smaller rotations, so on
the converged run itself it is off by up to ~1e-7 and could not be held to 1e-9.

Also measured: ``simulate()`` per tick on the default task, and the kernel's start-up, cold
(compiled into an empty cache) and warm (loaded from it), each in a fresh process.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import modern_robotics as mr
import numpy as np

from youbot_core import SimConfig, servo, shipped_config, simulate
from youbot_core.control import ControlLaw, feedback_step
from youbot_core.mecanum import f6_matrix
from youbot_core.model import B_LIST, CHASSIS_HEIGHT, M_0E, N_ARM, N_WHEELS, T_B0, end_effector_pose
from youbot_core.se3 import exp6

F6 = f6_matrix()
#: modern_robotics' NearZero threshold: below it MatrixExp6 drops the rotation (e^[B]θ ≈ (I, vθ)).
MR_NEAR_ZERO = 1e-6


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
    for j in held:
        speeds[N_WHEELS + j] = 0.0
    controls = np.concatenate([speeds[N_WHEELS:], speeds[:N_WHEELS]])
    # NextState: clip, Euler on joints and wheels, the chassis by exp of its body twist.
    u = np.clip(controls, -max_speed, max_speed)
    dw = u[N_ARM:] * dt
    vb6 = F6 @ dw
    tsb_next = tsb @ mr.MatrixExp6(mr.VecTose3(vb6))
    out_q = np.concatenate([[phi + vb6[2], tsb_next[0, 3], tsb_next[1, 3]], thetas + u[:N_ARM] * dt, q[8:12] + dw])
    return out_q, controls


def samples(every: int = 10, max_ticks: int | None = None, seed: int = 1):
    """(config, list of (q, X_d, X_d,next, ∫X_err)): the default run's states, references as the module says."""
    cfg = SimConfig.from_file(shipped_config("default"))
    run = simulate(cfg)
    n = len(run.xerr) if max_ticks is None else min(max_ticks, len(run.xerr))
    rng = np.random.default_rng(seed)
    out = []
    for i in range(0, n, every):
        q = run.configs[i].copy()
        arm = q[3:8]
        arm[np.abs(arm) < MR_NEAR_ZERO] = 0.0
        xd = end_effector_pose(q) @ exp6(rng.uniform(-0.3, 0.3, 6))
        xn = xd @ exp6(rng.uniform(-0.003, 0.003, 6))
        out.append((q, xd, xn, rng.uniform(-0.05, 0.05, 6)))
    return cfg, out


def _timed(fns, inputs, repeats: int) -> list[list[float]]:
    """Per function, the CPU time (s) per step of each repeat. The functions take turns within each
    repeat, and the clock is this thread's CPU time: on a machine shared with other work, the ratios
    then compare the steps' own cost rather than whatever else ran meanwhile."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeats):
        for k, fn in enumerate(fns):
            t0 = time.thread_time()
            for s in inputs:
                fn(*s)
            times[k].append((time.thread_time() - t0) / len(inputs))
    return times


def _stats_us(times) -> dict:
    t = np.asarray(times) * 1e6
    return {"median": float(np.median(t)), "min": float(t.min()), "max": float(t.max())}


def kernel_start_up(cold: bool) -> dict:
    """Wall time of a fresh process that loads the kernel: into an empty cache (cold), then from it (warm)."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        runs = ("cold", "warm") if cold else ("warm",)
        if not cold:
            env.pop("NUMBA_CACHE_DIR")  # the cache make setup warmed
        for name in runs:
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-m", "youbot_core.warm"], env=env, capture_output=True, text=True,
                                  timeout=1200)
            out[f"{name}_s"] = round(time.perf_counter() - t0, 2)
            out[f"{name}_says"] = (proc.stdout + proc.stderr).strip()
    return out


def run(quick: bool = False) -> dict:
    """Time the steps on the same inputs; assert the agreements to 1e-9."""
    cfg, inputs = samples(every=50 if quick else 10, max_ticks=200 if quick else None)
    ctl, dt, max_speed = cfg.control, cfg.dt, cfg.plant.max_speed
    limits = ctl.joint_limits
    shipped = ControlLaw.from_config(ctl, cfg.plant)
    textbook = ControlLaw(kp=ctl.kp, ki=ctl.ki, dt=dt, joint_limits=limits)  # the TEXTBOOK_* settings
    plant = servo.PlantStep(dt, max_speed)
    backend = servo.backend()

    def step(law):
        def fn(q, xd, xn, acc):
            fb = servo.control_step(law, q, xd, xn, acc)
            return servo.next_state(q, fb.controls, plant)[0], fb.controls
        return fn

    ours_shipped, ours_textbook = step(shipped), step(textbook)

    def reference_shipped(q, xd, xn, acc):
        fb = feedback_step(shipped, q, xd, xn, acc)
        return servo.NumpyBackend().next_state(q, fb.controls, plant)[0], fb.controls

    def theirs(q, xd, xn, acc):
        return mr_step(q, xd, xn, ctl.kp, ctl.ki, dt, acc, limits, max_speed, textbook.pinv_tol)

    worst_textbook, worst_shipped = 0.0, 0.0
    for s in inputs:  # every sample
        (qa, ca), (qb, cb) = ours_textbook(*s), theirs(*s)
        worst_textbook = max(worst_textbook, float(np.max(np.abs(qa - qb))), float(np.max(np.abs(ca - cb))))
        (qa, ca), (qb, cb) = ours_shipped(*s), reference_shipped(*s)
        worst_shipped = max(worst_shipped, float(np.max(np.abs(qa - qb))), float(np.max(np.abs(ca - cb))))
    assert worst_textbook <= 1e-9, f"B1: textbook step and modern_robotics differ by {worst_textbook:.3g} > 1e-9"
    assert worst_shipped <= 1e-9, f"B1: shipped step and its numpy reference differ by {worst_shipped:.3g} > 1e-9"

    repeats = 3 if quick else 7
    load = os.getloadavg()[0]
    t_shipped, t_textbook, t_mr = _timed((ours_shipped, ours_textbook, theirs), inputs, repeats)
    (t_reference,) = _timed((reference_shipped,), inputs[: max(1, len(inputs) // 4)], max(1, repeats // 2))
    ratios = np.array(t_mr) / np.array(t_shipped)
    ratios_textbook = np.array(t_mr) / np.array(t_textbook)
    speedup, speedup_textbook = float(np.median(ratios)), float(np.median(ratios_textbook))

    # simulate() on the default task, and the share of it that is the reference plan (computed once per run).
    sim_repeats = 1 if quick else 5
    t_sim, t_plan = [], []
    for _ in range(sim_repeats):
        t0 = time.perf_counter()
        result = simulate(cfg)
        t_sim.append((time.perf_counter() - t0) / len(result.xerr))
        t0 = time.perf_counter()
        cfg.plan()
        t_plan.append((time.perf_counter() - t0) / len(result.xerr))
    start = kernel_start_up(cold=not quick)

    med = lambda t: float(np.median(t)) * 1e6  # noqa: E731
    measured = (f"shipped {speedup:.0f}x (min {ratios.min():.0f}, max {ratios.max():.0f}; {med(t_shipped):.1f} us vs "
                f"{med(t_mr):.0f} us CPU), textbook {speedup_textbook:.0f}x (min {ratios_textbook.min():.0f}, max "
                f"{ratios_textbook.max():.0f}; {med(t_textbook):.1f} us); agree to {worst_textbook:.1e} "
                f"(textbook vs MR) and {worst_shipped:.1e} (shipped vs numpy reference, {med(t_reference):.0f} us) "
                f"on all {len(inputs)} samples; simulate() {med(t_sim):.0f} us/tick on the default task "
                f"({med(t_plan):.0f} of them planning the reference); kernel start-up "
                + (f"cold {start['cold_s']:.0f} s, " if "cold_s" in start else "")
                + f"warm {start['warm_s']:.1f} s per process (load average {load:.1f} on {os.cpu_count()} cores)")
    return {
        "id": "B1",
        "what": "servo step (control law + NextState) as shipped and as the textbook law, vs modern_robotics, "
                "same inputs",
        "backend": backend.name,
        "samples": len(inputs),
        "repeats": repeats,
        "max_abs_difference_textbook_vs_mr": worst_textbook,
        "max_abs_difference_shipped_vs_reference": worst_shipped,
        "shipped_us": _stats_us(t_shipped),
        "textbook_us": _stats_us(t_textbook),
        "modern_robotics_us": _stats_us(t_mr),
        "numpy_reference_shipped_us": _stats_us(t_reference),
        "speedup_shipped": speedup,
        "speedup_shipped_range": [float(ratios.min()), float(ratios.max())],
        "speedup_textbook": speedup_textbook,
        "speedup_textbook_range": [float(ratios_textbook.min()), float(ratios_textbook.max())],
        "load_average_1min": load,
        "simulate_us_per_tick": _stats_us(t_sim),
        "plan_us_per_tick": _stats_us(t_plan),
        "kernel_start_up": start,
        "measured": measured,
        "target": ">= 30x shipped, >= 50x textbook, agree to 1e-9",
        "met": backend.name == "compiled" and speedup >= 30.0 and speedup_textbook >= 50.0,
        "notes": "step times are CPU time of this thread, medians of the per-repeat means, the three steps taking "
                 "turns in each repeat; each ratio is the median (min-max) of the per-repeat ratios of one run. "
                 "simulate() and the kernel start-up are wall times (they include waiting on a shared machine: see "
                 "the load average); kernel start-up is a fresh `python -m youbot_core.warm` (interpreter, "
                 "numpy, numba and the kernel), cold into an empty NUMBA_CACHE_DIR, warm from the cache "
                 "`make setup` fills",
    }
