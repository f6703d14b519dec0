"""B5: realtime mode at 100 Hz and 1 kHz plant ticks: deadline misses and tick-period jitter, at the recorder
and in each node, and the configurations of the graph compared at 1 kHz, back to back in one run.

Two views of each run:
- the recorder's: the periods between the receive times of /clock (logged by receive time in realtime
  mode); a miss is a period longer than 1.5 nominal periods (1.5 ms at 1 kHz);
- the nodes' own (youbot_core.deadlines, from the last /diagnostics of each in the bag, the plant's
  also in its result file): the plant's ``tick_start`` (each tick's start against its slot on the
  schedule; a miss later than half a period, and ``skipped_periods`` the timer overran) and
  ``command`` (the command of tick k in before tick k+1), the controller's ``handling`` (a tick's
  last input in to its command out; a miss over half a period).

The configurations at 1 kHz (``CONFIGS``, each a youbot-launch as a user runs it): the default (six
processes, every topic recorded); the recorder taking only the state (``--record-topics state``: five
per-tick subscriptions fewer); the lift scanning on its own 100 Hz timer instead of every /clock
(``lift_node.scan_source: timer``: one /clock reader and 900 scans a second fewer); both; and the
whole graph in one process (``--in-process``), with and without both; and no recorder (``--no-record``:
only the plant's counts, from its result file). Their share of periods over 1.5 ms is also given as a
ratio to the default's, measured in the same run.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import yaml
from graph_runs import bag_log_times, cleanup, launch, short_config

WINDOW_S = 30.0
#: What each node counts (its /diagnostics status name) and the name it has in the row.
NODE_VIEWS = {"plant_node: tick_start": "plant tick start", "plant_node: command": "plant command",
              "controller_node: handling": "controller handling"}
#: 1 kHz configurations: (name, youbot-launch arguments, lift on its own timer).
CONFIGS = (
    ("default", (), False),
    ("state recorded", ("--record-topics", "state"), False),
    ("lift on its timer", (), True),
    ("state recorded, lift on its timer", ("--record-topics", "state"), True),
    ("in-process", ("--in-process",), False),
    ("in-process, state recorded, lift on its timer", ("--in-process", "--record-topics", "state"), True),
    # No recorder: no /clock view; the plant's own counts (its result file) say what recording costs.
    ("not recorded", ("--no-record",), False),
)


def lift_on_timer(config: Path) -> Path:
    """``config`` with the lift scanning on its own wall-clock timer (``scan_source: timer``) instead of each /clock."""
    doc = yaml.safe_load(config.read_text(encoding="utf-8"))
    section = doc.setdefault("lift_node", {}).setdefault("ros__parameters", {})
    section["scan_source"] = "timer"
    path = config.with_name(config.stem + "-lift-timer.yaml")
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def node_deadlines(bag: Path) -> dict[str, dict[str, str]]:
    """The last values of each node's deadline statuses in the bag's /diagnostics, by status name."""
    from rosbags.highlevel import AnyReader

    found: dict[str, dict[str, str]] = {}
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        for conn, _, raw in reader.messages(connections=conns):
            for status in reader.deserialize(raw, conn.msgtype).status:
                if status.name in NODE_VIEWS:
                    found[status.name] = {kv.key: kv.value for kv in status.values}
    return found


def measure(k: int, config: Path, window_s: float, args: tuple[str, ...] = (), name: str = "default") -> dict:
    r = launch("--realtime", "--k", str(k), *args, config=config)
    bag = r["dir"] / "bag"
    recorded = bag.is_dir()
    times = np.array(bag_log_times(bag, "/clock") if recorded else [], dtype=np.int64)
    result = json.loads((r["dir"] / "result.json").read_text(encoding="utf-8"))
    plant = result.get("deadlines", {})
    nodes = node_deadlines(bag) if recorded else {f"plant_node: {kind}": v for kind, v in plant.items()}
    cleanup(r)
    case = {"config": name, "k": k, "hz": 100 * k, "placed": bool(r["success"]), "nodes": nodes,
            "plant_result": plant, "run_ticks": int(result["ticks"]), "recorded": recorded}
    if not recorded:
        return case
    times = times[times - times[0] <= window_s * 1e9]
    period = np.diff(times) * 1e-9
    nominal = 0.01 / k
    return {**case, "ticks": int(len(times)),
            "p50_ms": float(np.percentile(period, 50) * 1e3), "p99_ms": float(np.percentile(period, 99) * 1e3),
            "misses": int(np.count_nonzero(period > 1.5 * nominal)),
            "over_share": float(np.mean(period > 1.5 * nominal))}


def _nodes_text(c: dict) -> str:
    parts = []
    for status, label in NODE_VIEWS.items():
        v = c["nodes"].get(status)
        if v is None:
            parts.append(f"{label}: not reported" + ("" if c["recorded"] else " (no bag)"))
            continue
        skipped = f", {v['skipped_periods']} periods skipped" if "skipped_periods" in v else ""
        parts.append(f"{label}: {v['misses']} misses in {v['count']} (over {v['threshold_ms']} ms), "
                     f"p50 {v['p50_ms']} p99 {v['p99_ms']} ms{skipped}")
    return "; ".join(parts)


def _case_text(c: dict, default: dict | None) -> str:
    placed = f"cube {'placed' if c['placed'] else 'NOT placed'}"
    if not c["recorded"]:
        return f"{c['hz']} Hz {c['config']}: {placed} [{_nodes_text(c)}]"
    ratio = ""
    if default is not None and c is not default:
        ratio = (f", {c['over_share'] / default['over_share']:.2f}x the default's share"
                 if default["over_share"] > 0 else "")
    return (f"{c['hz']} Hz {c['config']}: {c['misses']} periods over 1.5 periods in {c['ticks']} ticks "
            f"({c['over_share'] * 100:.1f} %{ratio}), period p50 {c['p50_ms']:.2f} ms p99 {c['p99_ms']:.2f} ms, "
            f"{placed} [{_nodes_text(c)}]")


def run(quick: bool = False) -> dict:
    window = 3.0 if quick else WINDOW_S
    # Slow the reference so the task outlasts the window (the default task is 21 s).
    config = short_config(Path(tempfile.mkdtemp()), slower=1.0 if quick else 2.0)
    timer_config = lift_on_timer(config)
    cases = [measure(1, config, window)]
    configs = CONFIGS[:2] if quick else CONFIGS
    cases += [measure(10, timer_config if timer else config, window, args, name) for name, args, timer in configs]
    default = cases[1]
    best = min((c for c in cases[1:] if c["recorded"]), key=lambda c: (c["over_share"], c["p99_ms"]))
    text = "; ".join(_case_text(c, default if c["k"] == 10 else None) for c in cases)
    return {
        "id": "B5",
        "what": f"realtime mode, {window:.0f} s at 100 Hz and at 1 kHz in {len(configs)} configurations back to back: "
                "periods over 1.5 periods at the recorder (/clock receive times), and each node's own deadline "
                "counts (plant tick start and command arrival, controller handling)",
        "measured": text + f"; closest to the target at 1 kHz: {best['config']}",
        "target": "1 kHz: <= 1 % of periods over 1.5 ms and p99 <= 1.5 ms, cube placed (the best configuration)",
        "met": bool(best["over_share"] <= 0.01 and best["p99_ms"] <= 1.5 and best["placed"]) and not quick,
        "cases": cases,
    }
