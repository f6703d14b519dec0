"""B5: realtime mode over 30 s at 100 Hz and 1 kHz plant ticks: deadline misses and tick-period jitter.

The period is measured at the recorder (receive times of /clock, logged by receive time in
realtime mode); a deadline miss is a period longer than 1.5 nominal periods.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from graph_runs import bag_log_times, cleanup, launch, short_config

WINDOW_S = 30.0


def measure(k: int, config: Path, window_s: float) -> dict:
    r = launch("--realtime", "--k", str(k), config=config)
    times = np.array(bag_log_times(r["dir"] / "bag", "/clock"), dtype=np.int64)
    cleanup(r)
    times = times[times - times[0] <= window_s * 1e9]
    period = np.diff(times) * 1e-9
    nominal = 0.01 / k
    return {"k": k, "hz": 100 * k, "ticks": int(len(times)), "p50_ms": float(np.percentile(period, 50) * 1e3),
            "p99_ms": float(np.percentile(period, 99) * 1e3), "misses": int(np.count_nonzero(period > 1.5 * nominal)),
            "placed": bool(r["success"])}


def run(quick: bool = False) -> dict:
    window = 3.0 if quick else WINDOW_S
    # Slow the reference so the task outlasts the window (the default task is 21 s).
    config = short_config(Path(tempfile.mkdtemp()), slower=1.0 if quick else 2.0)
    cases = [measure(k, config, window) for k in (1, 10)]
    text = "; ".join(f"{c['hz']} Hz: {c['misses']} misses in {c['ticks']} ticks, period p50 {c['p50_ms']:.2f} ms "
                     f"p99 {c['p99_ms']:.2f} ms, cube {'placed' if c['placed'] else 'NOT placed'}" for c in cases)
    return {
        "id": "B5",
        "what": f"realtime mode, {window:.0f} s at 100 Hz and 1 kHz: deadline misses and period jitter (at the recorder)",
        "measured": text,
        "target": "reported (no target set)",
        "met": True,
        "cases": cases,
    }
