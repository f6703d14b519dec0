"""B3: the lockstep graph's real-time factor (sim time / wall time of the loop), multi-process and
in-process, at k = 1 (100 Hz) and k = 10 (1 kHz), with the per-tick cost and its share per hop.

The critical path of a tick crosses three hops: plant -> odometry (joint_states), odometry ->
controller (odom), controller -> plant (commands); the trajectory and lift hops run beside it.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

from graph_runs import cleanup, launch, real_time_factor, short_config

HOPS_ON_CRITICAL_PATH = 3
TARGETS = {("multi-process", 1): 10.0, ("multi-process", 10): 1.0}


def measure(mode: str, k: int, config: Path | None, repeats: int) -> dict:
    args = ["--no-record", "--k", str(k)] + (["--in-process"] if mode == "in-process" else [])
    runs = []
    for _ in range(repeats):
        r = launch(*args, config=config)
        runs.append(r)
        cleanup(r)
    rtf = [real_time_factor(r) for r in runs]
    tick_ms = [r["wall_time_s"] / r["ticks"] * 1e3 for r in runs]
    return {"mode": mode, "k": k, "rtf_median": statistics.median(rtf), "rtf_min": min(rtf), "rtf_max": max(rtf),
            "tick_ms_median": statistics.median(tick_ms), "ticks": runs[0]["ticks"]}


def run(quick: bool = False) -> dict:
    config = short_config(Path(tempfile.mkdtemp()), faster=3.0) if quick else None
    cases = [measure(mode, k, config, 1 if (quick or k == 10) else 3)
             for k in (1, 10) for mode in ("multi-process", "in-process")]
    parts, met = [], True
    for c in cases:
        target = TARGETS.get((c["mode"], c["k"]))
        ok = target is None or c["rtf_median"] >= target
        met &= ok
        hop = c["tick_ms_median"] / HOPS_ON_CRITICAL_PATH
        parts.append(f"{c['mode']} k={c['k']}: {c['rtf_median']:.1f}x ({c['tick_ms_median']:.2f} ms/tick, "
                     f"{hop:.2f} ms per critical-path hop)")
    return {
        "id": "B3",
        "what": "graph real-time factor, default lockstep task (EventsExecutor, lift running, no recording)",
        "measured": "; ".join(parts),
        "target": ">= 10x at k=1 and >= 1x at k=10, multi-process",
        "met": met,
        "cases": cases,
        "notes": ("per tick the plant, odometry and controller each run in turn (3 hops on the critical path), and six "
                  "processes share 2 cores; in-process the same work costs about a third, so most of the multi-process "
                  "tick is inter-process hop latency and scheduling, not computation (see B1 for the control step)."),
    }
