"""The capstone's final program: reference, FF+PI control and the plant in closed loop, without ROS."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from youbot_core.sim_config import SimConfig
from youbot_core.control import feedback_control
from youbot_core.metrics import SETTLE_THRESHOLD, settling_time
from youbot_core.robot_plant import PlantState, initial_plant_state, plant_step
from youbot_core.se3 import row_to_se3, yaw_of
from youbot_core.trajectory import TrajectoryPlan
from youbot_core.model import wrap_angle

@dataclass(frozen=True)
class SimResult:
    """A closed-loop run. Arrays are per tick: ``configs`` (N, 12), ``gripper`` (N), ``xerr`` (N−1, 6)."""

    config: SimConfig
    plan: TrajectoryPlan
    configs: NDArray[np.float64]
    gripper: NDArray[np.float64]
    xerr: NDArray[np.float64]
    limited: NDArray[np.bool_]  #: (N−1, 5): joint held at its limit at that tick
    saturated: NDArray[np.bool_]  #: (N−1,): some speed was clipped at that tick
    final: PlantState

    @property
    def scene6_rows(self) -> NDArray[np.float64]:
        """(N, 13): φ, x, y, J1..J5, W1..W4, gripper — CoppeliaSim scene 6's format."""
        return np.column_stack([self.configs, self.gripper])

    def summary(self) -> dict:
        """The run's headline numbers (written as summary.json)."""
        return summarize(self.config, self.plan, self.xerr, self.limited, self.saturated, self.final)


def summarize(cfg: SimConfig, plan: TrajectoryPlan, xerr, limited, saturated, final: PlantState) -> dict:
    """summary.json: see the README for each key's meaning."""
    goal = cfg.task.tsc_final()
    cube = final.cube.pose
    pos_err = float(math.hypot(cube[0, 3] - goal[0, 3], cube[1, 3] - goal[1, 3]))
    yaw_err = abs(wrap_angle(yaw_of(cube) - yaw_of(goal)))
    grasped = bool(final.cube.grasped_ever)
    placed = bool(final.cube.released and not final.cube.attached)
    settle = settling_time(xerr, plan.dt)
    success = (
        grasped and placed and pos_err <= cfg.task.place_tolerance_m and yaw_err <= cfg.task.place_tolerance_rad
    )
    return {
        "steps": int(len(xerr)),
        "duration_s": round(len(xerr) * plan.dt, 12),
        "k": plan.k,
        "dt_s": plan.dt,
        "xerr_final_norm": float(np.linalg.norm(xerr[-1])),
        "xerr_max_norm": float(np.max(np.linalg.norm(xerr, axis=1))),
        "settling_threshold": SETTLE_THRESHOLD,
        "settling_time_s": settle,
        "settled_in_segment_1": settle is not None and settle <= plan.segment_durations_s[0],
        "segment_starts_s": list(plan.segment_starts_s),
        "grasped": grasped,
        "placed": placed,
        "cube_final": [float(cube[0, 3]), float(cube[1, 3]), float(yaw_of(cube))],
        "cube_goal": [float(goal[0, 3]), float(goal[1, 3]), float(yaw_of(goal))],
        "cube_goal_position_error_m": pos_err,
        "cube_goal_yaw_error_rad": float(yaw_err),
        "joint_limit_hits": int(np.count_nonzero(np.any(limited, axis=1))),
        "speed_saturations": int(np.count_nonzero(saturated)),
        "success": bool(success),
    }


def simulate(cfg: SimConfig, progress: Callable[[int], None] | None = None) -> SimResult:
    """Run the whole task in closed loop; ``progress(n)`` is called every 100 ticks."""
    task, ctl = cfg.task, cfg.control
    plan = cfg.plan()
    rows, dt = plan.rows, plan.dt
    n = len(rows)
    tce_grasp = task.tce_grasp()
    limits = ctl.joint_limits if ctl.joint_limit_avoidance else None
    state = initial_plant_state(task.initial_robot_config(), rows[0, 12], task.tsc_initial())
    configs = np.empty((n, 12))
    gripper = np.empty(n)
    xerr = np.empty((n - 1, 6))
    limited = np.zeros((n - 1, 5), dtype=bool)
    saturated = np.zeros(n - 1, dtype=bool)
    configs[0], gripper[0] = state.config, state.gripper
    integral = np.zeros(6)
    for i in range(n - 1):
        fb = feedback_control(
            state.config, row_to_se3(rows[i]), row_to_se3(rows[i + 1]), ctl.kp, ctl.ki, dt, integral,
            joint_limits=limits, pinv_tol=ctl.pinv_tol, wheel_weight=ctl.wheel_weight, posture_gain=ctl.posture_gain,
            max_speed=cfg.plant.max_speed,
        )
        integral = fb.integral
        state = plant_step(state, fb.controls, rows[i + 1, 12], dt, cfg.plant, tce_grasp)
        configs[i + 1], gripper[i + 1] = state.config, state.gripper
        xerr[i] = fb.xerr
        limited[i, list(fb.limited_joints)] = True
        saturated[i] = state.speed_saturated
        if progress is not None and (i + 1) % 100 == 0:
            progress(100)
    return SimResult(cfg, plan, configs, gripper, xerr, limited, saturated, state)
