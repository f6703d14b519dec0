"""B7: the random-task success rate of the shipped controller against the capstone's textbook law.

Seeded tasks from :func:`youbot_core.task.random_task` (cube start and goal anywhere in a 4 m square,
any yaw, a random robot start), each run with the shipped default config, with the shipped config and
the other ``control.speed_limiting`` (``clip``: the plant clips each speed; ``scale``: the law scales
the whole command), and with the config turned into the textbook law
(:func:`youbot_core.control.textbook_overrides`). The README and the docstrings cite this benchmark
for every random-task figure and for the choice of ``speed_limiting``.
"""

from __future__ import annotations

import numpy as np

from youbot_core import SimConfig, servo, shipped_config
from youbot_core.batch import failure_reason, simulate_batch
from youbot_core.control import SPEED_LIMITING, textbook_overrides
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
    """50 seeded random tasks: shipped, shipped with the other speed limiting, textbook (quick: 2 tasks, 50 ticks)."""
    n, max_ticks = (2, 50) if quick else (TASKS, None)
    base = SimConfig.from_file(shipped_config("default"))
    other = next(m for m in SPEED_LIMITING if m != base.control.speed_limiting)
    variants = {"shipped": base, f"speed_limiting {other}": base.override("control", speed_limiting=other),
                "textbook": base.override("control", **textbook_overrides())}
    servo.backend()
    per_task = []
    placed = dict.fromkeys(variants, 0)
    saturated = dict.fromkeys(variants, 0)
    errors: dict[str, list[float]] = {name: [] for name in variants}
    for i, overrides in enumerate(tasks(n)):
        row = {"task": i, **overrides}
        for name, cfg in variants.items():
            s = run_task(cfg.override("task", **overrides), max_ticks)
            placed[name] += bool(s["success"])
            saturated[name] += s["speed_saturations"]
            if s["success"]:
                errors[name].append(s["cube_goal_position_error_m"])
            row[name] = s["failure"] or "placed"
        per_task.append(row)
    failures = {name: [r["task"] for r in per_task if r[name] != "placed"] for name in variants}
    mean_mm = {name: round(1000 * float(np.mean(e)), 3) if e else None for name, e in errors.items()}
    shipped_mode = base.control.speed_limiting
    return {
        "id": "B7",
        "what": f"random tasks (seed {SEED}, youbot_core.task.random_task: cube start and goal in a 4 m square, any "
                f"yaw, random robot start), default gains Kp = {base.control.kp:g}, Ki = {base.control.ki:g}: cube "
                f"placed, shipped controller (speed_limiting {shipped_mode}) vs speed_limiting {other} vs the "
                f"textbook law",
        "tasks": n,
        "placed": placed,
        "speed_saturated_ticks": saturated,
        "mean_placement_error_mm": mean_mm,
        "failed_tasks": failures,
        "per_task": per_task,
        "measured": ", ".join(f"{name} places {placed[name]} of {n} (speed-clipped ticks {saturated[name]}, mean "
                              f"placement error {mean_mm[name]} mm)" for name in variants)
                    + (" (quick: 50 ticks, nothing placed)" if quick else ""),
        "target": "shipped places every task, more than the textbook law, and no fewer than the other speed limiting",
        "met": (not quick) and placed["shipped"] == n and placed["shipped"] > placed["textbook"]
               and placed["shipped"] >= placed[f"speed_limiting {other}"],
        "notes": "failures (controller task: reason): " + ("; ".join(
            f"{name} {r['task']}: {r[name]}" for name in variants for r in per_task if r[name] != "placed") or "none"),
    }
