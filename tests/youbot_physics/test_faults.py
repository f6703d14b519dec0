"""Runs the physics must fail, each for its own reason: the gripper opened mid-carry, the arm driven through the floor
or the chassis, a grasp 3 cm off the cube; bad input exits 2 in one line."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import yaml

from youbot_core import model
from youbot_core.task import CUBE_SIZE
from youbot_description.generate import BODY_SIZE, BODY_Z

from .conftest import copy_run, physics, rows, run, write_rows


def blend_arm(values: np.ndarray, start: int, target: np.ndarray, ramp: int = 100, hold: int = 100) -> np.ndarray:
    """The rows with the arm driven from row ``start`` to ``target`` over ``ramp`` rows, held, and back."""
    out = values.copy()
    for i in range(2 * ramp + hold):
        a = min(1.0, i / ramp, (2 * ramp + hold - i) / ramp)
        out[start + i, 3:8] = (1 - a) * values[start + i, 3:8] + a * target
    return out


def test_the_gripper_opened_mid_carry_drops_the_cube(tmp_path, default_dir):
    d = copy_run(default_dir, tmp_path / "drop")
    values = rows(d)
    closed = np.flatnonzero(values[:, 12] == 1.0)
    drop = int(closed[0] + (closed[-1] - closed[0]) // 2)  # the middle of the carry
    values[drop:, 12] = 0.0
    write_rows(d, values)
    ran, doc = physics(d)
    v = doc["verdict"]
    assert ran.code == 1 and not v["placed"] and v["collisions"] == []
    # It fell to the floor where it was let go, far from its goal.
    where = model.end_effector_pose(values[drop])[:2, 3]
    assert abs(v["cube_final"][2] - CUBE_SIZE / 2) < 0.002
    assert np.hypot(*(np.array(v["cube_final"][:2]) - where)) < 0.15 < v["cube_goal_position_error_m"]
    assert ran.stdout.startswith("youbot-physics: NOT PLACED")


def test_the_arm_driven_through_the_floor_is_reported_with_its_bodies(tmp_path, default_dir):
    d = copy_run(default_dir, tmp_path / "floor")
    values = rows(d)
    start = 200  # segment 1, gripper open
    grid = itertools.product([-1.9, -1.7, -1.5], [-1.2, -0.8, -0.4], [-1.2, -0.6, -0.2])
    target = next(np.array([0.0, t2, t3, t4, 0.0]) for t2, t3, t4 in grid
                  if model.end_effector_pose(np.concatenate([values[start + 150, :3], [0.0, t2, t3, t4, 0.0]]))[2, 3] < -0.05)
    write_rows(d, blend_arm(values, start, target))
    ran, doc = physics(d)
    hits = [c for c in doc["verdict"]["collisions"] if c["kind"] == "arm-floor"]
    assert ran.code == 1 and hits, ran.stdout
    assert all("floor" in c["bodies"] for c in hits)
    assert {b for c in hits for b in c["bodies"]} & {"arm_link_4", "arm_link_5", "gripper_finger_l", "gripper_finger_r"}
    assert 2.0 <= hits[0]["start_s"] <= 5.0
    assert "arm-floor" in ran.stdout


def _inside_the_chassis_body(thetas: np.ndarray) -> bool:
    """Whether a point of the arm's skeleton (wrist or end effector) lies inside base_link's body box, in {b}."""
    points = model.arm_joint_points(thetas)[3:] + model.T_B0[:3, 3]
    half = np.array(BODY_SIZE) / 2
    return bool(np.any(np.all(np.abs(points - [0.0, 0.0, BODY_Z]) < half, axis=1)))


def test_the_arm_driven_through_the_chassis_is_reported_with_its_bodies(tmp_path, default_dir):
    d = copy_run(default_dir, tmp_path / "chassis")
    values = rows(d)
    low, high = model.DEFAULT_JOINT_LIMITS[:, 0], model.DEFAULT_JOINT_LIMITS[:, 1]
    grid = itertools.product([2.9, -2.9], np.linspace(low[1], high[1], 9), np.linspace(low[2], high[2], 7),
                             np.linspace(low[3], high[3], 5))
    target = next(np.array([t1, t2, t3, t4, 0.0]) for t1, t2, t3, t4 in grid
                  if _inside_the_chassis_body(np.array([t1, t2, t3, t4, 0.0])))
    write_rows(d, blend_arm(values, 200, target))
    ran, doc = physics(d)
    hits = [c for c in doc["verdict"]["collisions"] if c["kind"] == "arm-chassis"]
    assert ran.code == 1 and hits, ran.stdout
    chassis = {"base_link", "arm_link_0", "wheel_fl_link", "wheel_fr_link", "wheel_rr_link", "wheel_rl_link"}
    for c in hits:
        assert len(set(c["bodies"]) & chassis) == 1


def test_a_grasp_3_cm_off_the_cube_grasps_nothing(tmp_path, default_dir):
    d = copy_run(default_dir, tmp_path / "off")
    params = yaml.safe_load((d / "params.yaml").read_text(encoding="utf-8"))
    task = params["/**"]["ros__parameters"]["task"]
    x, y, yaw = task["cube_initial"]
    task["cube_initial"] = [x + 0.03 * math.cos(yaw), y + 0.03 * math.sin(yaw), yaw]  # 3 cm along the approach
    (d / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False), encoding="utf-8")
    ran, doc = physics(d)
    v = doc["verdict"]
    assert ran.code == 1 and not v["grasped"] and not v["placed"]
    # The fingers close on the cube's edge at most: it stays (or falls back) on the floor, nudged from its start.
    moved = np.hypot(v["cube_final"][0] - task["cube_initial"][0], v["cube_final"][1] - task["cube_initial"][1])
    assert moved < 0.1 < v["cube_goal_position_error_m"] and abs(v["cube_final"][2] - CUBE_SIZE / 2) < 0.002
    assert "nothing carried" in ran.stdout or "NOT grasped" in ran.stdout


def _csv(d, text):
    (d / "youbot_scene6.csv").write_text(text, encoding="utf-8")


@pytest.mark.parametrize("case, expect", [
    ("missing", "no such file or directory"),
    ("columns", "has 12 columns, expected 13"),
    ("nan", "not a finite number"),
    ("empty", "empty"),
    ("gripper", "must be 0 (open) or 1 (closed)"),
    ("params", "cube_initial"),
    ("no_params", "no params.yaml"),
    ("out", "is not a directory"),
])
def test_bad_input_exits_2_in_one_line(tmp_path, default_dir, case, expect):
    d = copy_run(default_dir, tmp_path / "bad")
    args = [str(d)]
    good = (d / "youbot_scene6.csv").read_text(encoding="utf-8").splitlines()
    if case == "missing":
        args = [str(tmp_path / "nowhere")]
    elif case == "columns":
        _csv(d, "\n".join(good[:5] + [",".join(good[5].split(",")[:12])] + good[6:]) + "\n")
    elif case == "nan":
        _csv(d, "\n".join(good[:3] + [good[3].replace(good[3].split(",")[2], "nan", 1)] + good[4:]) + "\n")
    elif case == "empty":
        _csv(d, "")
    elif case == "gripper":
        _csv(d, "\n".join(good[:7] + [",".join(good[7].split(",")[:12] + ["0.5"])] + good[8:]) + "\n")
    elif case == "params":
        text = (d / "params.yaml").read_text(encoding="utf-8")
        (d / "params.yaml").write_text(text.replace("cube_initial:", "cube_initial: 7\n      cube_initial_x:", 1),
                                       encoding="utf-8")
    elif case == "no_params":
        (d / "params.yaml").unlink()
    elif case == "out":
        (tmp_path / "file").write_text("", encoding="utf-8")
        args += ["--out", str(tmp_path / "file")]
    ran = run("youbot-physics", *args)
    assert ran.code == 2 and ran.stdout == "", ran.stdout + ran.stderr
    assert len(ran.stderr.strip().splitlines()) == 1 and "Traceback" not in ran.stderr
    assert ran.stderr.startswith("youbot-physics: error: ") and expect in ran.stderr, ran.stderr
