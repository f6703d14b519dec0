"""B8: gain pairs that place the cube, with and without anti-windup (issue 19).

A grid over Kp ∈ [1, 4] and Ki ∈ [0, 4] finer than the test's (7 × 11 pairs, dense in the small Ki
where the textbook law fails), each pair the full task in one batch sweep (youbot-tune's engine), on
the two shipped tasks and on seeded random tasks (:func:`youbot_core.task.random_task`, B7's
generator), with every ``anti_windup`` method: the shipped one, the other candidate, and ``none``
(the textbook integral). Reported: pairs placed out of pairs tried, per task and method. This is the
measurement the default method is chosen by.
"""

from __future__ import annotations

import numpy as np

from youbot_core import SimConfig, servo, shipped_config
from youbot_core.batch import simulate_batch, sweep_rows
from youbot_core.control import ANTI_WINDUP
from youbot_core.task import random_task

SEED = 8
RANDOM_TASKS = 4
KPS = np.linspace(1.0, 4.0, 7)
KIS = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.6, 1.0, 1.5, 2.0, 3.0, 4.0])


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
    """7 × 11 pairs on 2 shipped + 4 random tasks, each anti-windup method (quick: 2 × 2 pairs, 50 ticks, 1 task)."""
    if quick:
        kps, kis, n_random, max_ticks = KPS[:2], KIS[:2], 0, 50
    else:
        kps, kis, n_random, max_ticks = KPS, KIS, RANDOM_TASKS, None
    configs = task_configs(n_random)
    if quick:
        configs = {"default": configs["default"]}
    shipped = configs["default"].control.anti_windup
    methods = (shipped, *(m for m in ANTI_WINDUP if m != shipped))
    servo.backend()
    per_task, totals = {}, {m: [0, 0] for m in methods}
    for name, cfg in configs.items():
        per_task[name] = {}
        for method in methods:
            ok, tried, failed = placed(cfg.override("control", anti_windup=method), kps, kis, max_ticks)
            totals[method][0] += ok
            totals[method][1] += tried
            per_task[name][method] = {"placed": ok, "tried": tried,
                                      "failed": [(r["kp"], r["ki"], r["failure"]) for r in failed]}
    text = "; ".join(f"{name}: " + ", ".join(f"{v[m]['placed']}/{v[m]['tried']} {m}" for m in methods)
                     for name, v in per_task.items())
    shipped_tasks_ok = all(per_task[n][shipped]["placed"] == per_task[n][shipped]["tried"]
                           for n in ("default", "newtask") if n in per_task)
    return {
        "id": "B8",
        "what": f"gain pairs placing the cube, Kp 1..4 x Ki 0..4 ({len(kps)} x {len(kis)}), shipped default and "
                f"newtask + {n_random} random tasks (seed {SEED}), each anti_windup (shipped: {shipped})",
        "per_task": per_task,
        "totals": {m: {"placed": v[0], "tried": v[1]} for m, v in totals.items()},
        "measured": ", ".join(f"{m}: {totals[m][0]} of {totals[m][1]} pairs placed" for m in methods) + f" ({text})",
        "target": f"with {shipped}, every pair placed on default and newtask, and no method places more pairs",
        "met": (not quick) and shipped_tasks_ok and totals[shipped][0] == max(v[0] for v in totals.values()),
    }
