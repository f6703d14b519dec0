"""B11 demo: ``make demo`` after set-up, the first run and warm runs, split into its two commands.

``make demo`` is what a new user runs: ``make setup`` (a no-op once built), ``youbot-launch``
(the graph in six processes, recorded) and ``youbot-analyze`` of the bag. The first run after
``make setup`` is timed on its own (the kernel loads from the cache setup filled, but nothing
else has run yet in this bench), then the median of the warm runs. The split comes from the
two commands' own lines: youbot-launch's wall time with start-up, and the rest is make,
shutdown and the analysis.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGET_WARM_S = 6.0  # issue 29: a warm `make demo` of <= 6 s, start-up and the analysis included
_LAUNCH = re.compile(r"wall time ([0-9.]+) s with start-up, sim time ([0-9.]+) s; the loop itself ([0-9.]+) s")


def _demo(out: Path, make_args: list[str]) -> dict:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    t0 = time.perf_counter()
    proc = subprocess.run(["make", "-C", str(ROOT), "demo", f"OUT={out}", *make_args], capture_output=True, text=True,
                          timeout=900, env=env, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"make demo failed ({proc.returncode}): {(proc.stdout + proc.stderr)[-800:]}")
    m = _LAUNCH.search(proc.stdout + proc.stderr)
    if m is None:
        raise RuntimeError(f"make demo printed no youbot-launch wall time: {proc.stdout[-500:]}")
    launch_s, sim_s, loop_s = (float(g) for g in m.groups())
    return {"wall_s": wall, "launch_s": launch_s, "loop_s": loop_s, "sim_s": sim_s, "rest_s": wall - launch_s}


def run(quick: bool = False) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="youbot-b11-"))
    make_args = []
    if quick:  # a shorter task, so that the smoke test stays short
        from graph_runs import short_config

        make_args = [f"CONFIG={short_config(tmp, faster=3.0)}"]
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    subprocess.run(["make", "-C", str(ROOT), "setup"], capture_output=True, text=True, timeout=1800, env=env,
                   check=True)
    try:
        first = _demo(tmp / "first", make_args)
        # A quick run (the smoke test) checks the harness: one make demo, no warm runs to take a median of.
        warm = [_demo(tmp / f"warm{i}", make_args) for i in range(0 if quick else 3)]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return summary(first, warm, quick)


def summary(first: dict, warm: list[dict], quick: bool) -> dict:
    """B11's row from the first run and the warm runs (none in a quick run)."""
    median = {k: float(np.median([w[k] for w in warm or [first]])) for k in first}
    load = os.getloadavg()[0]

    def text(r: dict) -> str:
        return (f"{r['wall_s']:.1f} s (youbot-launch {r['launch_s']:.1f} s of which the loop {r['loop_s']:.1f} s for "
                f"{r['sim_s']:.2f} s of sim time; make and youbot-analyze {r['rest_s']:.1f} s)")

    warm_text = (f"warm median of {len(warm)} {text(median)} (min {min(w['wall_s'] for w in warm):.1f}, "
                 f"max {max(w['wall_s'] for w in warm):.1f})" if warm else "no warm runs (quick)")
    return {
        "id": "B11",
        "what": "make demo after make setup (launch, record, analyse the default task): the first run, and warm",
        "measured": f"first {text(first)}; {warm_text}; load average {load:.1f} on {os.cpu_count()} cores",
        "target": f"warm <= {TARGET_WARM_S:g} s",
        "first": first,
        "warm": warm,
        "warm_median": median,
        "load_average": load,
        "met": (not quick) and bool(warm) and median["wall_s"] <= TARGET_WARM_S,
    }
