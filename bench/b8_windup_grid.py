"""B8: gain pairs that place the cube, with and without anti-windup (issue 19).

A fine grid over Kp ∈ [1, 4] and Ki ∈ [0, 4] (13 × 17 pairs), each pair the full task in one batch
sweep (youbot-tune's engine), on the two shipped tasks and on seeded random tasks
(:func:`youbot_core.task.random_task`, B7's generator), once with the shipped ``anti_windup`` and once
with ``none`` (the textbook integral). Reported: pairs placed out of pairs tried, per task and method.
"""

from __future__ import annotations

import numpy as np

from youbot_core import SimConfig, servo, shipped_config
from youbot_core.batch import simulate_batch, sweep_rows
from youbot_core.task import random_task

SEED = 8
RANDOM_TASKS = 5
KPS = np.linspace(1.0, 4.0, 13)
KIS = np.linspace(0.0, 4.0, 17)


def task_configs(n_random: int) -> dict[str, SimConfig]:
    """The shipped default and newtask, then ``n_random`` seeded random tasks on the default config."""
    out = {name: SimConfig.from_file(shipped_config(name)) for name in ("default", "newtask")}
    rng = np.random.default_rng(SEED)
    for i in range(n_random):
        out[f"random {i}"] = out["default"].override("task", **random_task(rng))
    return out


def placed(cfg: SimConfig, kps, kis, max_ticks: int | None) -> tuple[int, int, list[dict]]:
    """(pairs placed, pairs tried, the failing rows) of a grid sweep of ``cfg``'s task."""
    KP, KI = np.meshgrid(kps, kis)
    rows = sweep_rows(simulate_batch(cfg, KP.ravel(), KI.ravel(), max_ticks=max_ticks))
    return sum(r["success"] for r in rows), len(rows), [r for r in rows if not r["success"]]


def run(quick: bool = False) -> dict:
    """13 × 17 pairs on 2 shipped + 5 random tasks, shipped anti-windup vs none (quick: 2 × 2 pairs, 50 ticks, 1 task)."""
    if quick:
        kps, kis, n_random, max_ticks = KPS[:2], KIS[:2], 0, 50
    else:
        kps, kis, n_random, max_ticks = KPS, KIS, RANDOM_TASKS, None
    configs = task_configs(n_random)
    if quick:
        configs = {"default": configs["default"]}
    shipped = configs["default"].control.anti_windup
    servo.backend()
    per_task, totals = {}, {shipped: [0, 0], "none": [0, 0]}
    for name, cfg in configs.items():
        per_task[name] = {}
        for method in (shipped, "none"):
            ok, tried, failed = placed(cfg.override("control", anti_windup=method), kps, kis, max_ticks)
            totals[method][0] += ok
            totals[method][1] += tried
            per_task[name][method] = {"placed": ok, "tried": tried,
                                      "failed": [(r["kp"], r["ki"], r["failure"]) for r in failed]}
    text = "; ".join(f"{name}: {v[shipped]['placed']}/{v[shipped]['tried']} with {shipped}, "
                     f"{v['none']['placed']}/{v['none']['tried']} with none" for name, v in per_task.items())
    shipped_tasks_ok = all(per_task[n][shipped]["placed"] == per_task[n][shipped]["tried"]
                           for n in ("default", "newtask") if n in per_task)
    return {
        "id": "B8",
        "what": f"gain pairs placing the cube, Kp 1..4 x Ki 0..4 ({len(kps)} x {len(kis)}), shipped default and "
                f"newtask + {n_random} random tasks (seed {SEED}), anti_windup {shipped} vs none",
        "per_task": per_task,
        "totals": {m: {"placed": v[0], "tried": v[1]} for m, v in totals.items()},
        "measured": f"{shipped}: {totals[shipped][0]} of {totals[shipped][1]} pairs placed, none: "
                    f"{totals['none'][0]} of {totals['none'][1]} ({text})",
        "target": f"with {shipped}, every pair placed on default and newtask",
        "met": (not quick) and shipped_tasks_ok,
    }
