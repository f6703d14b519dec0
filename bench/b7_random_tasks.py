"""B7: the random-task success rate of the shipped controller against the capstone's textbook law.

Seeded tasks from :func:`youbot_core.task.random_task` (cube start and goal anywhere in a 4 m square,
any yaw, a random robot start), each run with the shipped default config and with the same config
turned into the textbook law (:func:`youbot_core.control.textbook_overrides`). The README and the
docstrings cite this benchmark for every random-task figure.
"""

from __future__ import annotations

import numpy as np

from youbot_core import SimConfig, servo, shipped_config
from youbot_core.batch import failure_reason, simulate_batch
from youbot_core.control import textbook_overrides
from youbot_core.task import random_task

SEED = 7
TASKS = 50


def run_task(cfg: SimConfig, max_ticks: int | None) -> dict:
    """One closed-loop run at the config's gains: its summary, with ``failure`` (why not placed)."""
    s = simulate_batch(cfg, [cfg.control.kp], [cfg.control.ki], max_ticks=max_ticks).summary(0)
    s["failure"] = failure_reason(s, cfg.task)
    return s


def tasks(n: int, seed: int = SEED) -> list[dict]:
    """The benchmark's ``n`` tasks (``task.*`` overrides), from one seeded generator."""
    rng = np.random.default_rng(seed)
    return [random_task(rng) for _ in range(n)]


def run(quick: bool = False) -> dict:
    """50 seeded random tasks, shipped vs textbook (quick: 2 tasks, 50 ticks)."""
    n, max_ticks = (2, 50) if quick else (TASKS, None)
    base = SimConfig.from_file(shipped_config("default"))
    textbook = base.override("control", **textbook_overrides())
    servo.backend()
    per_task, placed = [], {"shipped": 0, "textbook": 0}
    for i, overrides in enumerate(tasks(n)):
        row = {"task": i, **overrides}
        for name, cfg in (("shipped", base), ("textbook", textbook)):
            s = run_task(cfg.override("task", **overrides), max_ticks)
            placed[name] += bool(s["success"])
            row[name] = s["failure"] or "placed"
        per_task.append(row)
    failures = {name: [r["task"] for r in per_task if r[name] != "placed"] for name in placed}
    return {
        "id": "B7",
        "what": f"random tasks (seed {SEED}, youbot_core.task.random_task: cube start and goal in a 4 m square, any "
                f"yaw, random robot start), default gains Kp = {base.control.kp:g}, Ki = {base.control.ki:g}: cube "
                f"placed, shipped controller vs the textbook law",
        "tasks": n,
        "placed": placed,
        "failed_tasks": failures,
        "per_task": per_task,
        "measured": f"shipped places {placed['shipped']} of {n}, textbook {placed['textbook']} of {n}"
                    + (" (quick: 50 ticks, nothing placed)" if quick else ""),
        "target": "shipped places every task, and more than the textbook law",
        "met": (not quick) and placed["shipped"] == n and placed["shipped"] > placed["textbook"],
        "notes": "failures (controller task: reason): " + ("; ".join(
            f"{name} {r['task']}: {r[name]}" for name in placed for r in per_task if r[name] != "placed") or "none"),
    }
