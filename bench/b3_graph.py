"""B3: the lockstep graph's real-time factor (sim time / wall time of the loop), multi-process with
the recorder (the target: the demo as shipped) and without, and in-process, at k = 1 (100 Hz) and
k = 10 (1 kHz), with the per-tick cost, its share per hop, and each process's CPU time.

The loop's wall time is the plant's, from its first tick to its last: start-up and shutdown are not
in it (the "marginal" rate). The critical path of a tick crosses three hops: plant -> odometry
(joint_states), odometry -> controller (odom), controller -> plant (commands); the trajectory and
lift hops run beside it. The CPU seconds per process (start-up included) say where a 2-core
machine's time goes: when their sum is near 2 x the wall time, the graph is CPU-bound.

Composition at k = 1 (issue 29): the whole graph in one process as ``youbot-launch --in-process`` ships
it (recording, and without), and its executor options (``YOUBOT_EXECUTOR``, youbot_ros.main): rclpy's
MultiThreadedExecutor (a thread per core) and an events executor per node, each in a thread of its own
(``per-node``), against the one events executor that ships.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

from graph_runs import cleanup, launch, real_time_factor, short_config

HOPS_ON_CRITICAL_PATH = 3
#: The issue's targets: multi-process with recording on (as the demo runs).
TARGETS = {("multi-process, recording", 1): 10.0, ("multi-process, recording", 10): 1.0}
MODES = {"multi-process, recording": [], "multi-process": ["--no-record"],
         "in-process": ["--no-record", "--in-process"],
         "in-process, recording": ["--in-process"],
         "in-process, multi-threaded executor": ["--no-record", "--in-process"],
         "in-process, an executor thread per node": ["--no-record", "--in-process"]}
#: The executor each mode runs (YOUBOT_EXECUTOR); the others run the shipped one (events).
EXECUTOR = {"in-process, multi-threaded executor": "multi", "in-process, an executor thread per node": "per-node"}
#: Modes measured at k = 1 only (composition and executor options).
K1_ONLY = ("in-process, recording", *EXECUTOR)


def measure(mode: str, k: int, config: Path | None, repeats: int) -> dict:
    args = [*MODES[mode], "--k", str(k)]
    runs = []
    for _ in range(repeats):
        r = launch(*args, config=config, env={"YOUBOT_EXECUTOR": EXECUTOR[mode]} if mode in EXECUTOR else None)
        runs.append(r)
        cleanup(r)
    rtf = [real_time_factor(r) for r in runs]
    tick_ms = [r["wall_time_s"] / r["ticks"] * 1e3 for r in runs]
    middle = runs[rtf.index(statistics.median_low(rtf))]
    return {"mode": mode, "k": k, "rtf_median": statistics.median(rtf), "rtf_min": min(rtf), "rtf_max": max(rtf),
            "tick_ms_median": statistics.median(tick_ms), "ticks": runs[0]["ticks"], "cpu_s": middle["cpu_s"]}


def _cpu_text(c: dict) -> str:
    cpu = c["cpu_s"]
    if not cpu:
        return ""
    short = {"trajectory_node": "trajectory", "odometry_node": "odometry", "controller_node": "controller",
             "lift_node": "lift", "plant_node": "plant", "recorder": "recorder"}
    each = ", ".join(f"{short.get(n, n)} {s:.1f}" for n, s in sorted(cpu.items(), key=lambda kv: -kv[1]))
    return f"; CPU s per process: {each}; total {sum(cpu.values()):.1f}"


def run(quick: bool = False) -> dict:
    config = short_config(Path(tempfile.mkdtemp()), faster=3.0) if quick else None
    cases = [measure(mode, k, config, 1 if (quick or k == 10) else 3)
             for k in (1, 10) for mode in MODES
             if not (mode.startswith("in-process") and k == 10 and quick) and not (mode in K1_ONLY and k == 10)
             and not (quick and mode in EXECUTOR)]
    parts, met = [], True
    for c in cases:
        target = TARGETS.get((c["mode"], c["k"]))
        ok = target is None or c["rtf_median"] >= target
        met &= ok
        hop = c["tick_ms_median"] / HOPS_ON_CRITICAL_PATH
        spread = f", min {c['rtf_min']:.1f} max {c['rtf_max']:.1f}" if c["rtf_min"] != c["rtf_max"] else ""
        cpu = _cpu_text(c) if c["mode"] != "in-process" and c["k"] == 1 else ""
        parts.append(f"{c['mode']} k={c['k']}: {c['rtf_median']:.1f}x{spread} ({c['tick_ms_median']:.2f} ms/tick, "
                     f"{hop:.2f} ms per critical-path hop{cpu})")
    return {
        "id": "B3",
        "what": "graph real-time factor of the loop (start-up excluded), default lockstep task, EventsExecutor, lift "
                "running: multi-process with the recorder (the demo as shipped), without it, and in-process (with "
                "and without the recorder; at k=1 also on rclpy's MultiThreadedExecutor and on an executor thread "
                "per node)",
        "measured": "; ".join(parts),
        "target": ">= 10x at k=1 and >= 1x at k=10, multi-process with recording",
        "met": met and not quick,
        "cases": cases,
        "notes": ("per tick the plant, odometry and controller each run in turn (3 hops on the critical path), and six "
                  "processes share 2 cores; in-process the same work costs about a third, so most of the multi-process "
                  "tick is inter-process hop latency and scheduling, not computation (see B1 for the control step)."),
    }
