"""B4: the recorder at k = 10: every message published is recorded, and what recording costs."""

from __future__ import annotations

import tempfile
from pathlib import Path

from graph_runs import bag_counts, cleanup, launch, short_config

from youbot_bag.recorded import LIFT_TOPICS

#: Topics published once per tick (N), once per controller step (N - 1) and once per run. The lift's
#: topics are published on change (lift_node: signals and state on change, joint states at 10 Hz while
#: changing), so their count is not a function of N: they must be in the bag (ON_CHANGE), not counted.
PER_TICK = ("/clock", "/joint_states", "/ground_truth/odom", "/cube/pose", "/odom")
ON_CHANGE = tuple(t for t, _ in LIFT_TOPICS)
PER_STEP = ("/reference/current", "/arm/command", "/cmd_vel", "/ee_error")
ONCE = ("/reference/plan", "/reference/path", "/plant/result", "/task/config")


def run(quick: bool = False) -> dict:
    config = short_config(Path(tempfile.mkdtemp()), faster=3.0) if quick else None
    k = "2" if quick else "10"
    recorded = launch("--k", k, config=config)
    bare = launch("--k", k, "--no-record", config=config)
    n = recorded["ticks"]
    counts = bag_counts(recorded["dir"] / "bag")
    expected = {**{t: n for t in PER_TICK}, **{t: n - 1 for t in PER_STEP}, **{t: 1 for t in ONCE}}
    lost = {t: want - counts.get(t, 0) for t, want in expected.items() if counts.get(t, 0) != want}
    lost.update({t: "none recorded" for t in ON_CHANGE if not counts.get(t)})
    overhead = recorded["wall_time_s"] / bare["wall_time_s"] - 1.0
    cleanup(recorded)
    cleanup(bare)
    return {
        "id": "B4",
        "what": f"recorder at k={k}: recorded == published per topic, and wall-time overhead of recording",
        "measured": (f"{sum(counts.values())} messages on {len(counts)} topics, "
                     f"{'none lost' if not lost else 'lost: ' + str(lost)}; overhead {overhead * 100:.0f}% "
                     f"({recorded['wall_time_s']:.1f} s vs {bare['wall_time_s']:.1f} s)"),
        "target": "none lost, overhead <= 10%",
        "met": not lost and overhead <= 0.10,
        "overhead": overhead,
        "lost": lost,
    }
