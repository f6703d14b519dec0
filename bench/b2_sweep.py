"""B2: the batch gain sweep (youbot-tune's engine) over the full default task — pairs per second, and
equality with single runs of simulate()."""

from __future__ import annotations

import time

import numpy as np

from youbot_core import SimConfig, servo, shipped_config, simulate
from youbot_core.batch import simulate_batch, sweep_rows

#: Members checked against single runs: the default gains, the overshooting Ki = 6, a stiff Kp = 8,
#: and the sweep's corners.
CHECK_PAIRS = [(2.0, 0.0), (2.0, 6.0), (8.0, 1.0), (0.5, 0.0), (8.0, 10.0)]


def check_against_single(cfg: SimConfig, pairs) -> float:
    """Largest |batch − single| over configurations and X_err of the full task for these (kp, ki) pairs."""
    kp, ki = zip(*pairs)
    batch = simulate_batch(cfg, kp, ki, keep_configs=True)
    worst = 0.0
    for b, (p, i) in enumerate(pairs):
        r = simulate(cfg.override("control", kp=p, ki=i))
        member = batch.member(b)
        worst = max(worst, float(np.max(np.abs(r.configs - member.configs))),
                    float(np.max(np.abs(r.xerr - member.xerr))))
    return worst


def run(quick: bool = False) -> dict:
    """Time a 40 × 25 (Kp, Ki) grid of the full default task, simulate_batch + sweep_rows (quick: 2 pairs, 50 ticks)."""
    cfg = SimConfig.from_file(shipped_config("default"))
    if quick:
        kps, kis, max_ticks, repeats = np.array([1.0, 2.0]), np.array([0.0]), 50, 1
    else:
        kps, kis, max_ticks, repeats = np.linspace(0.5, 8.0, 40), np.linspace(0.0, 10.0, 25), None, 3
    KP, KI = np.meshgrid(kps, kis)
    servo.backend()  # the kernel's start-up is B1's figure, not a sweep's
    times, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        result = simulate_batch(cfg, KP.ravel(), KI.ravel(), max_ticks=max_ticks)
        rows = sweep_rows(result)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    n = len(rows)
    worst = check_against_single(cfg, CHECK_PAIRS) if not quick else float("nan")
    assert quick or worst <= 1e-9, f"B2: batch and simulate() differ by {worst:.3g} > 1e-9"
    med = float(np.median(times))
    return {
        "id": "B2",
        "what": f"batch gain sweep, {n} (Kp, Ki) pairs of the full default task (simulate_batch + sweep_rows)",
        "backend": servo.backend().name,
        "pairs": n,
        "ticks": int(result.run.xerr.shape[1]),
        "repeats": repeats,
        "wall_s": {"median": med, "min": float(min(times)), "max": float(max(times))},
        "cpu_s": {"median": float(np.median(cpu)), "min": float(min(cpu)), "max": float(max(cpu))},
        "pairs_per_s": n / med,
        "successes": int(sum(r["success"] for r in rows)),
        "max_abs_difference_vs_simulate": worst,
        "measured": f"{n} pairs in {med:.2f} s (min {min(times):.2f}, max {max(times):.2f}; CPU {np.median(cpu):.1f} s "
                    f"on 2 cores) = {n / med:.0f} pairs/s"
                    + ("" if quick else f"; equals simulate() to {worst:.1e} on {len(CHECK_PAIRS)} pairs"),
        "target": ">= 1000 pairs in <= 10 s, equal to simulate() to 1e-9",
        "met": (not quick) and n >= 1000 and med <= 10.0 and worst <= 1e-9,
    }
