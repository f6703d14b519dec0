"""B2: the batch gain sweep (youbot-tune's engine) — pairs per second, and equality with simulate()."""

from __future__ import annotations

import time

import numpy as np

from youbot_core import SimConfig, shipped_config, simulate
from youbot_core.batch import simulate_batch, sweep_rows


def check_against_single(cfg: SimConfig, pairs) -> float:
    """Largest |batch − single| over configurations and X_err of the full task for these (kp, ki) pairs."""
    kp, ki = zip(*pairs)
    batch = simulate_batch(cfg, kp, ki, keep_configs=True)
    worst = 0.0
    for b, (p, i) in enumerate(pairs):
        r = simulate(cfg.override("control", kp=p, ki=i))
        worst = max(worst, float(np.max(np.abs(r.configs - batch.configs[b]))),
                    float(np.max(np.abs(r.xerr - batch.xerr[b]))))
    return worst


def run(quick: bool = False) -> dict:
    """Time a 20 × 10 (Kp, Ki) grid of the full default task (quick: 2 pairs, 50 ticks)."""
    cfg = SimConfig.from_file(shipped_config("default"))
    if quick:
        kps, kis, max_ticks, repeats = np.array([1.0, 2.0]), np.array([0.0]), 50, 1
    else:
        kps, kis, max_ticks, repeats = np.linspace(0.5, 8.0, 20), np.linspace(0.0, 10.0, 10), None, 3
    KP, KI = np.meshgrid(kps, kis)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = simulate_batch(cfg, KP.ravel(), KI.ravel(), max_ticks=max_ticks)
        rows = sweep_rows(result)
        times.append(time.perf_counter() - t0)
    n = len(rows)
    # Equality with single runs: the default gains, an overshooting pair (Ki = 6) and a stiff one.
    check_pairs = [(2.0, 0.0), (2.0, 6.0), (8.0, 1.0)]
    worst = check_against_single(cfg, check_pairs) if not quick else float("nan")
    assert quick or worst <= 1e-9, f"B2: batch and simulate() differ by {worst:.3g} > 1e-9"
    med = float(np.median(times))
    return {
        "id": "B2",
        "what": f"batch gain sweep, {n} (Kp, Ki) pairs of the full default task, vectorised",
        "pairs": n,
        "ticks": int(result.xerr.shape[1]),
        "repeats": repeats,
        "wall_s": {"median": med, "min": float(min(times)), "max": float(max(times))},
        "pairs_per_s": n / med,
        "max_abs_difference_vs_simulate": worst,
        "measured": f"{n} pairs in {med:.2f} s (min {min(times):.2f}, max {max(times):.2f}) = {n / med:.0f} pairs/s"
                    + ("" if quick else f"; equals simulate() to {worst:.1e}"),
        "target": ">= 200 pairs in <= 10 s, equal to simulate() to 1e-9",
        "met": (not quick) and n >= 200 and med <= 10.0 and worst <= 1e-9,
    }
