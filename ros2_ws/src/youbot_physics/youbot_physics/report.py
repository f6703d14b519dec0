"""What the check writes: physics.json, its one verdict line, and physics.png.

physics.json holds ``verdict`` (:func:`youbot_physics.check.judge`), ``physics`` (every parameter of
the model, contact parameters included, with the hold margin), ``model`` (the step, the steps per row,
MuJoCo's version, the servo gains) and ``source`` (the run).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

PHYSICS_JSON, PHYSICS_PNG, MODEL_XML, FRAMES_GIF = "physics.json", "physics.png", "physics_model.xml", "physics.gif"


def verdict_line(prog: str, v: dict) -> str:
    """The one line a tool prints for a verdict.

    >>> v = {"success": True, "placed": True, "grasped": True, "carry_s": [8.48, 19.26], "max_slip_m": 0.0159,
    ...      "max_slip_rad": 0.062, "cube_goal_position_error_m": 0.0034, "cube_goal_yaw_error_rad": 0.0001,
    ...      "tolerance_m": 0.01, "tolerance_rad": 0.0349, "max_finger_force_n": 2.57, "collisions": []}
    >>> verdict_line("youbot-physics", v)  # doctest: +NORMALIZE_WHITESPACE
    'youbot-physics: PLACED: grasped (both fingers through the 10.78 s carry), slip 15.9 mm / 0.062 rad, cube 3.4 mm
     / 0.0001 rad from its goal (tolerance 10.0 mm / 0.0349 rad), finger force up to 2.57 N, no forbidden collision'
    """
    head = "PLACED" if v["success"] else ("NOT PLACED" if not v["placed"] else "PLACED WITH COLLISIONS")
    if v["carry_s"] is None:
        grasp = "nothing carried (the cube never left its support with the gripper closed)"
    elif v["grasped"]:
        grasp = f"grasped (both fingers through the {v['carry_s'][1] - v['carry_s'][0]:.2f} s carry)"
    else:
        grasp = f"NOT grasped (a finger lost the cube at {v['fingers_lost_at_s']:.2f} s)"
    slip = "" if v["max_slip_m"] is None else f", slip {v['max_slip_m'] * 1000:.1f} mm / {v['max_slip_rad']:.3f} rad"
    place = (f"cube {v['cube_goal_position_error_m'] * 1000:.1f} mm / {v['cube_goal_yaw_error_rad']:.4f} rad from its "
             f"goal (tolerance {v['tolerance_m'] * 1000:.1f} mm / {v['tolerance_rad']:.4f} rad)")
    collisions = v["collisions"]
    if collisions:
        first = collisions[0]
        hit = (f"{len(collisions)} forbidden collision{'s' if len(collisions) > 1 else ''}, the first {first['kind']} "
               f"{first['bodies'][0]}/{first['bodies'][1]} at {first['start_s']:.2f} s")
    else:
        hit = "no forbidden collision"
    return (f"{prog}: {head}: {grasp}{slip}, {place}, finger force up to {v['max_finger_force_n']:.2f} N, {hit}")


def write_json(path: Path, doc: dict) -> None:
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def plot(path: Path, series: dict, verdict: dict, title: str) -> Path:
    """physics.png: the cube's height and its slip in the gripper frame over time, the grasp window and the
    carry shaded, each forbidden collision marked (a red band from its first to its last contact)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = series["t"]
    fig, (ax_h, ax_s, ax_f) = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True,
                                           gridspec_kw={"height_ratios": [3, 2, 1.4]})
    ax_h.plot(t, series["cube_height_m"] * 1000, color="tab:brown", label="cube centre height")
    ax_h.set_ylabel("height (mm)")
    ax_s.plot(t, series["slip_m"] * 1000, color="tab:purple", label="cube slip in the gripper frame")
    ax_s.set_ylabel("slip (mm)")
    forces = series["fingers_n"]
    ax_f.plot(t, forces[:, 0], linewidth=0.8, label="left finger")
    ax_f.plot(t, forces[:, 1], linewidth=0.8, label="right finger")
    ax_f.set_ylabel("force (N)")
    ax_f.set_xlabel("time (s)")
    for ax in (ax_h, ax_s, ax_f):
        if verdict["grasp_window_s"] is not None:
            ax.axvspan(*verdict["grasp_window_s"], color="tab:green", alpha=0.08,
                       label="grasp window (gripper closed)" if ax is ax_h else None)
        if verdict["carry_s"] is not None:
            ax.axvspan(*verdict["carry_s"], color="tab:green", alpha=0.15, label="carry" if ax is ax_h else None)
        for i, c in enumerate(verdict["collisions"]):
            ax.axvspan(c["start_s"], max(c["end_s"], c["start_s"] + 0.02), color="tab:red", alpha=0.35,
                       label="forbidden collision" if ax is ax_h and i == 0 else None)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    for c in verdict["collisions"][:6]:
        ax_h.annotate(f"{c['kind']}: {c['bodies'][0]}/{c['bodies'][1]}", (c["start_s"], ax_h.get_ylim()[1]),
                      fontsize=7, color="tab:red", rotation=90, va="top", ha="right")
    state = "PLACED" if verdict["success"] else "NOT PLACED" if not verdict["placed"] else "PLACED, WITH COLLISIONS"
    ax_h.set_title(f"{title}: {state}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def readme_text(v: dict, line: str) -> str:
    """The lines a capstone folder's README gets about its physics check."""
    return "\n".join([
        "Physics check (youbot-physics: the run replayed in MuJoCo, the cube held by contact only)",
        f"- {line.split(': ', 1)[1]}",
        "- physics.json: the verdict and every parameter of the model; physics.png: the cube's height, its slip "
        "in the gripper and the finger forces over time.",
        "",
    ])


def nan_to_none(values: np.ndarray) -> list:
    return [None if not np.isfinite(x) else float(x) for x in values]
