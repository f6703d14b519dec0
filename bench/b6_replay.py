"""B6: replay and playback of the default run: how long ``youbot-replay`` takes per node against
the run itself, and whether ``youbot-bag-play`` keeps the recorded pace.

Both sides are whole commands as a user runs them, start-up included: ``youbot-launch`` (the
graph, recorded), then ``youbot-replay BAG --node N`` (start the node, feed it tick by tick,
record, compare) for the three nodes the issue names, then ``youbot-bag-play`` of the whole bag
at rate 1 and rate 10 with nobody listening (the player's own pace).
"""

from __future__ import annotations

import os
import re
import subprocess
import tempfile
import time
from pathlib import Path

from graph_runs import BIN, cleanup, launch, short_config

NODES = ("odometry_node", "controller_node", "trajectory_node")
#: "Not much longer than the run itself".
REPLAY_VS_RUN = 1.5
#: Playback wall time within this fraction of (bag span / rate) at rate 1.
PACE_TOLERANCE = 0.05


def _timed(argv: list[str]) -> tuple[float, subprocess.CompletedProcess]:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    t0 = time.perf_counter()
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=900, env=env, check=False)
    return time.perf_counter() - t0, proc


def measure(bag: Path, run_wall_s: float, nodes=NODES, rates=(1.0, 10.0), out: Path | None = None) -> dict:
    """Replay each of ``nodes`` against ``bag`` (into ``out``/NODE) and play it at ``rates``; the figures, and what failed."""
    replays, problems = {}, []
    out = Path(tempfile.mkdtemp(prefix="youbot-b6-")) if out is None else out
    for node in nodes:
        wall, proc = _timed([str(BIN / "youbot-replay"), str(bag), "--node", node, "--out", str(out / node)])
        fed = re.search(r"fed (\d+) ticks \((\d+) messages\) in ([\d.]+) s", proc.stdout)
        if proc.returncode != 0 or fed is None:
            problems.append(f"{node}: exit {proc.returncode} {proc.stderr[-300:]}")
            continue
        replays[node] = {"wall_s": wall, "feed_s": float(fed[3]), "ticks": int(fed[1]), "ratio": wall / run_wall_s,
                         "stdout": proc.stdout}
    plays = {}
    for rate in rates:
        wall, proc = _timed([str(BIN / "youbot-bag-play"), str(bag), "--rate", str(rate)])
        got = re.search(r"playing (\d+) messages on \d+ topics, ([\d.]+) s of the bag", proc.stdout)
        played = re.search(r"played \d+ messages in ([\d.]+) s", proc.stdout)
        if proc.returncode != 0 or got is None or played is None:
            problems.append(f"bag-play --rate {rate}: exit {proc.returncode} {proc.stderr[-300:]}")
            continue
        span = float(got[2])
        plays[rate] = {"messages": int(got[1]), "span_s": span, "played_s": float(played[1]),
                       "pace_error": float(played[1]) / (span / rate) - 1.0, "wall_s": wall}
    return {"replays": replays, "plays": plays, "problems": problems}


def run(quick: bool = False) -> dict:
    config = short_config(Path(tempfile.mkdtemp()), faster=3.0) if quick else None
    t0 = time.perf_counter()
    launched = launch(config=config)
    run_wall = time.perf_counter() - t0
    try:
        m = measure(launched["dir"] / "bag", run_wall, NODES[:1] if quick else NODES, out=launched["dir"] / "replays")
    finally:
        cleanup(launched)
    for r in m["replays"].values():
        r.pop("stdout")
    replays = "; ".join(f"{n} {r['wall_s']:.1f} s ({r['ratio']:.2f}x the run; feeding {r['ticks']} ticks "
                        f"{r['feed_s']:.1f} s)" for n, r in m["replays"].items())
    plays = "; ".join(f"rate {rate:g}: {p['played_s']:.2f} s for {p['span_s']:.2f} s of bag "
                      f"({p['pace_error'] * 100:+.1f}%)" for rate, p in m["plays"].items())
    pace_ok = all(abs(p["pace_error"]) <= PACE_TOLERANCE for rate, p in m["plays"].items() if rate == 1.0)
    met = not m["problems"] and all(r["ratio"] <= REPLAY_VS_RUN for r in m["replays"].values()) and pace_ok
    return {
        "id": "B6",
        "what": f"youbot-replay per node vs the recorded run (youbot-launch {run_wall:.1f} s, start-up included); "
                f"youbot-bag-play pace, nobody listening",
        "measured": f"{replays}; bag-play {plays}" + (f"; FAILED: {m['problems']}" if m["problems"] else ""),
        "target": f"each replay <= {REPLAY_VS_RUN}x the run; bag-play at rate 1 within {PACE_TOLERANCE * 100:.0f}% "
                  "of the bag's span",
        "met": met,
        "run_wall_s": run_wall,
        **m,
    }
