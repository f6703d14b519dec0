"""youbot-physics passes the shipped runs and a layout nobody shipped; two replays are identical; frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from youbot_core.model import FOOTPRINT_LENGTH, FOOTPRINT_WIDTH
from youbot_core.task import CUBE_SIZE

from youbot_core.sim_config import shipped_config
from youbot_physics.frames import INSTALL_HINT

from .conftest import copy_run, physics, rows, run, sim, write_rows

#: Off the shipped tasks: negative coordinates, a turned cube, the robot turned the other way.
OFF_TASKS = {
    "negative": ("--cube-initial", "-0.8,-0.6,2.0", "--cube-goal", "0.5,0.9,-1.0"),
    "ahead": ("--cube-initial", "1.3,-0.4,-0.6", "--cube-goal", "-0.6,-0.9,2.4"),
    "behind": ("--cube-initial", "-1.2,0.4,-2.5", "--cube-goal", "-0.4,-1.3,0.7",
               "--initial-config", "2.5,0.1,-0.2,0,-0.2,-0.6,-1.4,0"),
}


@pytest.mark.parametrize("config", ["default", "overshoot", "newtask", "cell"])
def test_the_shipped_runs_pass_in_mujoco(tmp_path, request, config):
    if config == "default":  # the session's youbot-sim run of the shipped default (the same command), copied
        run_dir = copy_run(request.getfixturevalue("default_dir"), tmp_path / config)
    else:
        run_dir = sim(tmp_path / config, "--config", str(shipped_config(config)))
    ran, doc = physics(run_dir)
    assert ran.code == 0, ran.stdout + ran.stderr
    v = doc["verdict"]
    assert v["success"] and v["placed"] and v["grasped"] and v["collisions"] == []
    assert v["cube_goal_position_error_m"] <= doc["physics"]["friction"] * 0 + 0.01
    assert ran.stdout.startswith("youbot-physics: PLACED: grasped")
    assert (run_dir / "physics" / "physics.png").stat().st_size > 10_000
    if config == "cell":  # the cube rode the platform down with the lift, after the robot placed it
        assert v["cube_surface_m"] > 0.0 and v["cube_final"][2] > 0.05


def chassis_sweeps_the_cube(values, cube_xy) -> bool:
    """Whether, before the gripper first closes, the base's outline (FOOTPRINT_LENGTH x FOOTPRINT_WIDTH about {b})
    comes within the cube's half-diagonal of its start: the kinematic plant drives through it there."""
    reach = CUBE_SIZE / math.sqrt(2.0)
    for phi, x, y in values[: int(np.flatnonzero(values[:, 12] == 1.0)[0]), :3]:
        c, s = math.cos(phi), math.sin(phi)
        dx, dy = cube_xy[0] - x, cube_xy[1] - y
        along, across = c * dx + s * dy, -s * dx + c * dy
        if abs(along) <= FOOTPRINT_LENGTH / 2 + reach and abs(across) <= FOOTPRINT_WIDTH / 2 + reach:
            return True
    return False


@pytest.mark.parametrize("task", sorted(OFF_TASKS))
def test_a_task_nobody_shipped_is_judged_by_what_the_chassis_does(tmp_path, task):
    """Passes where the base keeps clear of the cube; where the kinematic plant drives the base through the
    cube before the grasp (the product plans no path around it), MuJoCo reports the cube-chassis collision."""
    run_dir = sim(tmp_path / task, *OFF_TASKS[task])
    ran, doc = physics(run_dir)
    v = doc["verdict"]
    cube = [float(c) for c in OFF_TASKS[task][1].split(",")]
    if chassis_sweeps_the_cube(rows(run_dir), cube):
        assert ran.code == 1 and any(c["kind"] == "cube-chassis" for c in v["collisions"]), ran.stdout
    else:
        assert ran.code == 0, ran.stdout + ran.stderr
        assert v["placed"] and v["grasped"]


def test_two_replays_of_one_run_are_identical_and_record_the_contact_parameters(tmp_path, default_dir):
    short = copy_run(default_dir, tmp_path / "short")
    write_rows(short, rows(short)[:400])
    first, a = physics(short)
    second, b = physics(short)
    assert first.stdout == second.stdout and a == b
    assert {"solref", "solimp", "friction", "condim", "impratio", "noslip_iterations", "max_step_s"} <= set(a["physics"])
    assert a["physics"]["threads"] == 1 and a["model"]["step_s"] <= a["physics"]["max_step_s"]


def test_frames_are_drawn_with_egl(tmp_path, default_dir):
    short = copy_run(default_dir, tmp_path / "frames")
    write_rows(short, rows(short)[:300])
    ran, doc = physics(short, "--frames")
    gif = short / "physics" / "physics.gif"
    assert gif.is_file(), (f"no frames were drawn: {ran.stdout}{ran.stderr}\nThe frames need EGL: {INSTALL_HINT} "
                           "(.ci/run installs libegl1)")
    from PIL import Image

    assert Image.open(gif).n_frames >= 10 and doc is not None


def test_without_a_renderer_it_says_so_in_one_line_and_still_judges(tmp_path, default_dir):
    short = copy_run(default_dir, tmp_path / "noegl")
    write_rows(short, rows(short)[:200])
    ran, doc = physics(short, "--frames", env={"MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"})
    notes = [line for line in ran.stdout.splitlines() if "--frames" in line]
    assert len(notes) == 1 and "no frames" in notes[0] and "libegl1" in notes[0], ran.stdout + ran.stderr
    assert doc is not None and not (short / "physics" / "physics.gif").exists()
    assert "Traceback" not in ran.stderr


def test_a_bag_is_checked_like_its_run_directory(tmp_path):
    """youbot-launch's run directory (a real graph run, its bag/) is read through youbot-analyze's bag reader."""
    out = tmp_path / "launch"
    ran = run("youbot-launch", "--in-process", "--no-lift", "--out", str(out))
    assert ran.code == 0, ran.stdout + ran.stderr
    checked, doc = physics(out)
    assert checked.code == 0, checked.stdout + checked.stderr
    assert doc["verdict"]["placed"] and doc["source"].endswith("bag")
