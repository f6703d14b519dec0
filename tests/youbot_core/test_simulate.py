"""End to end: the closed loop on each shipped config (about 1.5 s each, each run once per module)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from youbot_core import SimConfig, shipped_config, simulate
from youbot_core.sim_config import SHIPPED_CONFIGS
from youbot_core.metrics import SETTLE_THRESHOLD, overshoot_fraction


@pytest.fixture(scope="module")
def runs() -> dict:
    return {name: simulate(SimConfig.from_file(shipped_config(name))) for name in SHIPPED_CONFIGS}


def test_default_run_grasps_and_places_the_cube_within_1_cm_and_2_degrees(runs) -> None:
    s = runs["default"].summary()
    assert s["grasped"] and s["placed"] and s["success"]
    assert s["cube_goal_position_error_m"] < 0.01
    assert s["cube_goal_yaw_error_rad"] < math.radians(2)
    # Independently of the summary: the final cube pose against the goal (0, −1, −π/2) on the floor.
    cube = runs["default"].final.cube.pose
    assert math.hypot(cube[0, 3] - 0.0, cube[1, 3] + 1.0) < 0.01
    assert cube[2, 3] == pytest.approx(0.025, abs=1e-12)


def test_default_run_settles_before_segment_1_ends(runs) -> None:
    r = runs["default"]
    s = r.summary()
    assert s["settling_time_s"] is not None
    assert s["settling_time_s"] < r.plan.segment_durations_s[0]
    # Settled means ‖X_err‖ stays below the threshold from then on, to the end of the run.
    after = round(s["settling_time_s"] / r.plan.dt)
    assert np.all(np.linalg.norm(r.xerr[after:], axis=1) < SETTLE_THRESHOLD)
    assert np.linalg.norm(r.xerr[after - 1]) >= SETTLE_THRESHOLD


def test_default_run_starts_far_off_the_reference(runs) -> None:
    # The capstone's "best" run: initial end-effector ≥ 30° and ≥ 0.2 m off the reference start.
    from youbot_core.model import end_effector_pose
    from youbot_core.se3 import rotation_angle

    r = runs["default"]
    X0 = end_effector_pose(r.configs[0])
    ref = r.plan.key_poses[0]
    assert np.linalg.norm(X0[:3, 3] - ref[:3, 3]) >= 0.2
    assert rotation_angle(X0[:3, :3].T @ ref[:3, :3]) >= math.radians(30)


@pytest.mark.parametrize("name", SHIPPED_CONFIGS)
def test_every_shipped_config_succeeds(runs, name: str) -> None:
    s = runs[name].summary()
    assert s["success"], s


@pytest.mark.parametrize("name", SHIPPED_CONFIGS)
def test_no_arm_joint_ever_leaves_its_limits(runs, name: str) -> None:
    r = runs[name]
    thetas = r.configs[:, 3:8]
    lower, upper = np.array(r.config.control.joint_lower), np.array(r.config.control.joint_upper)
    assert np.all(thetas >= lower) and np.all(thetas <= upper)


def test_overshoot_config_overshoots(runs) -> None:
    # Ki = 6 with Kp = 2: damping Kp/(2√Ki) ≈ 0.41, an overshoot of exp(−πζ/√(1−ζ²)) ≈ 24% or more.
    r = runs["overshoot"]
    assert overshoot_fraction(r.xerr).max() > 0.10


def test_default_config_does_not_overshoot(runs) -> None:
    # Ki = 0: each error component decays like exp(−Kp t) and never crosses zero by more than 10%.
    r = runs["default"]
    assert overshoot_fraction(r.xerr).max() < 0.10


def test_summary_counts_are_consistent_with_the_arrays(runs) -> None:
    r = runs["default"]
    s = r.summary()
    assert s["steps"] == len(r.xerr) == len(r.configs) - 1 == len(r.plan.rows) - 1
    assert s["limited_joint_ticks"] == int(np.count_nonzero(r.limited.any(axis=1)))
    assert s["speed_saturations"] == int(np.count_nonzero(r.saturated))
    assert r.scene6_rows.shape == (len(r.plan.rows), 13)
    np.testing.assert_array_equal(r.scene6_rows[:, 12], r.gripper)
