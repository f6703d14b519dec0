"""B15 launch phases: where a launch's wall time goes, with the shipped Fast DDS profile and with Fast DDS' defaults.

``youbot-launch`` of a short task (the default task at three times the reference speeds), as a user runs it,
split by what the run leaves behind: start to the trajectory's plan (the processes' imports and set-up, from
the trajectory's log stamp), the plan to the plant's first tick (discovery: the plant waits for the plan and
its subscribers; the first tick is the plant's ``task done`` stamp minus the loop's wall time in result.json),
the loop, and the last tick to the launcher's exit (the nodes' and the recorder's shut-down).

The two ways take turns, run after run: ``shipped`` is youbot_ros.dds's profile (the launcher writes it);
``Fast DDS defaults`` sets ``FASTRTPS_DEFAULT_PROFILES_FILE`` to a profile that sets no default, which the
launcher leaves alone, so every participant and writer keeps Fast DDS' own settings. Medians per phase.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from graph_runs import cleanup, launch, short_config

REPEATS = 5
#: A profile that is no one's default: Fast DDS keeps its own settings, and the launcher writes none of its own.
EMPTY_PROFILE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="unused_defaults">
      <rtps/>
    </participant>
  </profiles>
</dds>
"""
PHASES = ("start_to_plan_s", "plan_to_first_tick_s", "loop_s", "last_tick_to_exit_s", "total_s")
_STAMP = re.compile(r"\[(\d+\.\d+)\]")


def _stamp(log: Path, marker: str) -> float:
    """The wall-clock stamp (s) of the first line of ``log`` that holds ``marker`` (rclpy's log format)."""
    for line in log.read_text(encoding="utf-8", errors="replace").splitlines():
        if marker in line and (m := _STAMP.search(line)):
            return float(m.group(1))
    raise RuntimeError(f"{log}: no line with {marker!r}")


def phases(config: Path, env: dict[str, str] | None) -> dict[str, float]:
    """One launch, split into :data:`PHASES` (s)."""
    t0 = time.time()
    result = launch(config=config, env=env)
    t1 = time.time()
    try:
        logs = Path(result["dir"]) / "logs"
        plan = _stamp(logs / "trajectory_node.log", "plan:")
        done = _stamp(logs / "plant_node.log", "task done")
        loop = float(result["wall_time_s"])
        return {"start_to_plan_s": plan - t0, "plan_to_first_tick_s": done - loop - plan, "loop_s": loop,
                "last_tick_to_exit_s": t1 - done, "total_s": t1 - t0}
    finally:
        cleanup(result)


def run(quick: bool = False) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="youbot-b15-"))
    try:
        config = short_config(tmp, faster=3.0)
        empty = tmp / "empty.xml"
        empty.write_text(EMPTY_PROFILE, encoding="utf-8")
        ways = {"shipped": None, "Fast DDS defaults": {"FASTRTPS_DEFAULT_PROFILES_FILE": str(empty),
                                                       "FASTDDS_DEFAULT_PROFILES_FILE": str(empty)}}
        runs: dict[str, list[dict[str, float]]] = {w: [] for w in ways}
        for _ in range(1 if quick else REPEATS):
            for way, env in ways.items():
                runs[way].append(phases(config, env))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    median = {w: {p: float(np.median([r[p] for r in rs])) for p in PHASES} for w, rs in runs.items()}
    ours, theirs = median["shipped"], median["Fast DDS defaults"]
    overhead = {w: m["total_s"] - m["loop_s"] for w, m in median.items()}

    def text(m: dict[str, float]) -> str:
        return (f"start to plan {m['start_to_plan_s']:.2f} s, plan to first tick {m['plan_to_first_tick_s']:.2f} s, "
                f"loop {m['loop_s']:.2f} s, last tick to exit {m['last_tick_to_exit_s']:.2f} s: "
                f"{m['total_s']:.2f} s")

    load = os.getloadavg()[0]
    return {
        "id": "B15",
        "what": "youbot-launch of a short task split into start-up, discovery, loop and shut-down: the shipped "
                "Fast DDS profile (youbot_ros.dds) against Fast DDS' defaults, taking turns; medians",
        "measured": (f"{len(runs['shipped'])} runs each: shipped: {text(ours)}; Fast DDS defaults: {text(theirs)}; "
                     f"all but the loop {overhead['shipped']:.2f} s against {overhead['Fast DDS defaults']:.2f} s; "
                     f"load average {load:.1f} on {os.cpu_count()} cores"),
        "target": "the shipped profile's start-up and shut-down shorter than the defaults'",
        "runs": runs,
        "median": median,
        "met": (not quick) and overhead["shipped"] < overhead["Fast DDS defaults"],
    }
