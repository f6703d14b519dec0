"""Batch gain sweeps: the full closed-loop task for many (Kp, Ki) pairs at once.

Every member runs :func:`youbot_core.simulate.run_closed_loop`, the loop ``simulate`` runs: the
compiled kernel spreads the members over the cores (``prange``), each through the same serial
loop a single run uses, so member b equals ``simulate(cfg.override("control", kp=kp[b], ki=ki[b]))``.
"""

from __future__ import annotations

from collections.abc import Callable

from youbot_core.sim_config import SimConfig
from youbot_core.simulate import ClosedLoop, run_closed_loop

#: What :func:`simulate_batch` returns: member b's arrays are ``result.run.xerr[b]`` and so on, and
#: ``result.member(b)`` is that member as the :class:`youbot_core.simulate.SimResult` of a single run.
BatchResult = ClosedLoop


def simulate_batch(
    cfg: SimConfig,
    kp,
    ki,
    *,
    keep_configs: bool = False,
    max_ticks: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> BatchResult:
    """Run ``cfg``'s task for every (kp[b], ki[b]) (scalars, 1/s and 1/s²) at once.

    ``keep_configs`` keeps every tick's configuration (``run.configs`` (B, N, 12); else only the start).
    ``max_ticks`` stops after that many servo ticks (smoke runs); the summaries then describe the cut run.
    ``progress(n)`` is told how many ticks were done, as by ``simulate``.
    """
    return run_closed_loop(cfg, kp, ki, keep_configs=keep_configs, max_ticks=max_ticks, progress=progress)


def failure_reason(summary: dict, task) -> str:
    """Why a run did not place the cube ('' when it did): grasp missed, not released, placement error
    (with the error), and 'never settled' when ‖X_err‖ never stayed below the settling threshold.

    >>> from youbot_core.task import Task
    >>> failure_reason({"success": False, "grasped": True, "placed": True, "settling_time_s": None,
    ...                 "cube_goal_position_error_m": 0.0112, "cube_goal_yaw_error_rad": 0.001}, Task())
    'placement error 11.2 mm / 0.0010 rad; never settled'
    """
    if summary["success"]:
        return ""
    reasons = []
    if not summary["grasped"]:
        reasons.append("grasp missed")
    elif not summary["placed"]:
        reasons.append("not released")
    else:
        reasons.append(
            f"placement error {summary['cube_goal_position_error_m'] * 1000:.1f} mm / "
            f"{summary['cube_goal_yaw_error_rad']:.4f} rad"
        )
    if summary["settling_time_s"] is None:
        reasons.append("never settled")
    return "; ".join(reasons)


def sweep_rows(result: BatchResult) -> list[dict]:
    """One CSV row per pair: gains, settling time, overshoot per component, final error, success, and
    ``failure``: why the cube was not placed (:func:`failure_reason`; empty on success)."""
    out = []
    for b in range(len(result.run.kp)):
        s = result.summary(b)
        row = {"kp": float(result.run.kp[b]), "ki": float(result.run.ki[b]), "settling_time_s": s["settling_time_s"]}
        row.update(
            {f"overshoot_{c}": o for c, o in zip(("wx", "wy", "wz", "vx", "vy", "vz"), s["overshoot"], strict=True)}
        )
        row.update(
            {
                "overshoot_max": max(s["overshoot"]),
                "xerr_final_norm": s["xerr_final_norm"],
                "cube_goal_position_error_m": s["cube_goal_position_error_m"],
                "limited_joint_ticks": s["limited_joint_ticks"],
                "speed_saturations": s["speed_saturations"],
                "success": s["success"],
                "failure": failure_reason(s, result.config.task),
            }
        )
        out.append(row)
    return out
