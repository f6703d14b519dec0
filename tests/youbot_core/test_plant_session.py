"""PlantSession: the plant of one run, shared by the plant node (tick by tick) and the simulators (in stretches)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from youbot_core import SimConfig, servo, shipped_config, simulate
from youbot_core.control import ControlLaw
from youbot_core.cube import CubeState
from youbot_core.plant_faults import PlantFaults
from youbot_core.plant_session import GRASP_MISSED, PlantSession, verdict
from youbot_core.se3 import planar_pose, row_to_se3
from youbot_core.task import CUBE_SIZE

DEFAULT = SimConfig.from_file(shipped_config("default"))


@pytest.fixture(scope="module")
def short(tmp_path_factory) -> SimConfig:
    from tests.youbot_bringup.test_inprocess import short_task_config

    return SimConfig.from_file(short_task_config(Path(tmp_path_factory.mktemp("short")) / "short.yaml"))


def tick_by_tick(cfg: SimConfig) -> tuple[np.ndarray, PlantSession]:
    """The node's way: control_step, then PlantSession.advance, one tick at a time."""
    plan = cfg.plan()
    rows = plan.rows
    law = ControlLaw.from_config(cfg.control, cfg.plant)
    session = PlantSession(cfg.task, cfg.plant, plan.dt, gripper=float(rows[0, 12]))
    integral = np.zeros(6)
    configs = [session.state.config]
    for i in range(len(rows) - 1):
        fb = servo.control_step(law, session.state.config, row_to_se3(rows[i]), row_to_se3(rows[i + 1]), integral)
        integral = fb.integral
        session.advance(fb.controls, float(rows[i + 1, 12]))
        configs.append(session.state.config)
    return np.array(configs), session


def test_tick_by_tick_equals_the_closed_loop_in_stretches(short) -> None:
    configs, session = tick_by_tick(short)
    run = simulate(short)
    np.testing.assert_allclose(configs, run.configs, atol=1e-12, rtol=0)
    assert session.result() == run.plant_result
    assert run.plant_result["success"] and run.plant_result["ticks"] == len(run.configs)


def test_a_missed_grasp_latches_a_safe_stop_and_the_robot_holds_from_the_next_tick() -> None:
    # Grasp tolerances of 1 µm: the gripper closes with the cube not "within grasp", on nothing.
    cfg = DEFAULT.override("plant", grasp_closing_axis_m=1e-6, grasp_across_m=1e-6, grasp_approach_m=1e-6)
    run = simulate(cfg)
    closes = int(np.flatnonzero(np.diff(run.plan.rows[:, 12]) > 0)[0]) + 1  # the tick the gripper closes at
    assert run.plant_result["safe_stop"] == GRASP_MISSED
    s = run.summary()
    assert s["safe_stop"] == GRASP_MISSED and not s["success"] and not s["grasped"]
    # Every configuration after the closing tick is the closing tick's (zero speeds), gripper held closed.
    np.testing.assert_array_equal(run.configs[closes:], np.broadcast_to(run.configs[closes], run.configs[closes:].shape))
    assert np.all(run.gripper[closes:] == 1.0)  # held as it was, though the plan opens it later
    assert not run.saturated[closes:].any()


def test_bad_commands_latch_a_safe_stop_once_at_the_limit() -> None:
    session = PlantSession(DEFAULT.task, DEFAULT.plant, 0.01, safe_stop_bad_commands=3)
    assert session.bad_command() is None and session.bad_command() is None
    assert session.bad_command() == "3 commands ignored"
    assert session.bad_command() is None  # latched already: reported once
    start = session.state.config.copy()
    tick = session.advance(np.full(9, 1.0), 1.0)
    np.testing.assert_array_equal(session.state.config, start)  # holds
    assert tick == type(tick)(saturated=False, safe_stop=None)
    assert session.state.gripper == 0.0  # the gripper holds too
    assert session.result()["safe_stop"] == "3 commands ignored"


def test_wheel_slip_moves_the_chassis_less_than_the_encoders_report() -> None:
    slip = PlantFaults(wheel_slip=0.25, seed=3)
    session = PlantSession(DEFAULT.task, DEFAULT.plant, 0.01, faults=slip)
    start = session.state.config.copy()
    for _ in range(10):
        session.advance(np.array([0, 0, 0, 0, 0, 4.0, 4.0, 4.0, 4.0]), 0.0)
    turned = session.encoders[8:] - start[8:]
    np.testing.assert_allclose(turned, 0.4, atol=1e-12)  # the encoders see every radian
    np.testing.assert_allclose(session.state.config[8:] - start[8:], 0.3, atol=1e-12)  # the chassis 3/4 of it
    assert session.result()["injected_faults"]["wheel_slip"] == 0.25


def test_the_same_fault_seed_gives_the_same_run() -> None:
    def noisy() -> np.ndarray:
        s = PlantSession(DEFAULT.task, DEFAULT.plant, 0.01, faults=PlantFaults(joint_velocity_noise=0.5, seed=9))
        for _ in range(20):
            s.advance(np.full(9, 0.3), 0.0)
        return s.state.config

    np.testing.assert_array_equal(noisy(), noisy())


def test_verdict_success_needs_a_grasped_released_cube_within_both_tolerances() -> None:
    task = DEFAULT.task
    goal = task.tsc_final()
    x, y, yaw = goal[0, 3], goal[1, 3], math.atan2(goal[1, 0], goal[0, 0])

    def cube(dx=0.0, dyaw=0.0, **flags) -> CubeState:
        return CubeState(planar_pose(x + dx, y, yaw + dyaw, CUBE_SIZE / 2), **flags)

    placed = {"grasped_ever": True, "released": True}
    assert verdict(task, cube(**placed))["success"]
    assert not verdict(task, cube(dx=task.place_tolerance_m * 1.01, **placed))["success"]
    assert not verdict(task, cube(dyaw=task.place_tolerance_rad * 1.01, **placed))["success"]
    assert not verdict(task, cube(grasped_ever=False, released=True))["success"]
    carried = verdict(task, cube(grasped_ever=True, attached=True))
    assert not carried["placed"] and not carried["success"]
    assert verdict(task, cube(dx=0.003, **placed))["cube_goal_position_error_m"] == pytest.approx(0.003, abs=1e-12)
