"""The MuJoCo plant (``plant.engine: mujoco``) on real MuJoCo: determinism, a grasp held by contact only, odometry
from the simulated wheels, the graph equal to the batch, and the shipped default.

A short task (the reference's speeds raised, :func:`short_config`) serves the claims that hold on any task; one
run of it is shared by the assertions on it (module-scoped fixtures).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from youbot_mujoco.plant import MujocoSession, plant_session, simulate, simulate_stepped

from youbot_core.errors import ConfigError
from youbot_core.mecanum import odometry_step
from youbot_core.model import N_ARM
from youbot_core.odometry import WheelOdometry
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.task import CUBE_SIZE

#: The reference of the default task, driven faster: about 5 s instead of about 17 s.
SHORT = {"trajectory.max_linear_speed": 1.0, "trajectory.max_angular_speed": 2.5, "trajectory.gripper_time": 0.625,
         "trajectory.min_segment_time": 0.3}


def short_config() -> SimConfig:
    flat = {**SimConfig.from_file(shipped_config("default")).to_flat(), **SHORT, "plant.engine": "mujoco"}
    return SimConfig.from_flat(flat)


class Trace:
    """Per tick of a run: the cube's pose, the simulated wheel angles, the session's encoders."""

    def __init__(self) -> None:
        self.cube, self.wheels, self.encoders, self.chassis = [], [], [], []

    def __call__(self, session: MujocoSession) -> None:
        self.cube.append(session.state.cube.pose.copy())
        self.wheels.append(session.world.wheels())
        self.encoders.append(session.encoders.copy())
        self.chassis.append(session.state.config[:3].copy())


#: The second run of the determinism test stops here: past the grasp and the lift (contacts, the cube in the fingers).
AGAIN_TICKS = 420


@pytest.fixture(scope="module")
def short_runs():
    cfg = short_config()
    trace = Trace()
    first = simulate_stepped(cfg, on_tick=trace)
    return cfg, first, simulate(cfg, max_ticks=AGAIN_TICKS), trace


def test_the_plant_node_and_the_batch_get_their_session_from_plant_engine() -> None:
    cfg = short_config()
    assert type(plant_session(cfg.task, cfg.plant, 0.01)) is MujocoSession
    kinematic = cfg.override("plant", engine="kinematic").plant
    assert type(plant_session(cfg.task, kinematic, 0.01)).__name__ == "PlantSession"
    with pytest.raises(ConfigError, match="plant.engine"):
        SimConfig.from_flat({**cfg.to_flat(), "plant.engine": "bullet"})


def test_two_batch_runs_on_mujoco_are_bit_identical(short_runs) -> None:
    _, a, b, trace = short_runs
    n = AGAIN_TICKS + 1
    closed = np.flatnonzero(a.gripper[:n] >= 0.5)
    assert len(closed) > 100 and max(c[2, 3] for c in trace.cube[:n]) > CUBE_SIZE / 2 + 0.02  # it holds the cube
    assert np.array_equal(a.configs[:n], b.configs) and np.array_equal(a.xerr[: n - 1], b.xerr)
    assert np.array_equal(a.gripper[:n], b.gripper)


def test_the_short_task_places_the_cube_held_by_contact(short_runs) -> None:
    _, run, _, trace = short_runs
    heights = np.array([c[2, 3] for c in trace.cube])
    assert run.plant_result["engine"] == "mujoco"
    assert run.plant_result["grasped"] and run.plant_result["success"], run.plant_result
    assert heights.max() > CUBE_SIZE / 2 + 0.05  # it was carried, in the fingers
    assert abs(heights[-1] - CUBE_SIZE / 2) < 1e-3  # and rests on the floor at the goal


def test_opening_the_gripper_mid_carry_drops_the_cube(short_runs) -> None:
    cfg, run, _, trace = short_runs
    rows = run.plan.rows.copy()
    closed = np.flatnonzero(rows[:, 12] >= 0.5)
    heights = np.array([c[2, 3] for c in trace.cube])
    mid = int(closed[np.argmax(heights[closed])])  # the carry's highest point
    rows[mid:, 12] = 0.0
    drop = Trace()
    dropped = simulate_stepped(cfg, rows=rows, on_tick=drop, max_ticks=mid + 80)  # a fall takes 0.2 s
    fallen = np.array([c[2, 3] for c in drop.cube])
    assert heights[mid] > CUBE_SIZE / 2 + 0.05
    assert abs(fallen[-1] - CUBE_SIZE / 2) < 2e-3 or fallen[-1] < heights[mid] - 0.05  # it fell
    assert not dropped.plant_result["success"]
    goal = cfg.task.tsc_final()[:2, 3]
    assert np.hypot(*(drop.cube[-1][:2, 3] - goal)) > 0.05, "the dropped cube is not at the goal"
    # The kinematic plant's attachment would have carried it on: only the contact held it.
    assert np.allclose(drop.cube[mid - 1], trace.cube[mid - 1])


def test_odometry_comes_from_the_simulated_wheel_angles(short_runs) -> None:
    _, run, _, trace = short_runs
    wheels, encoders = np.array(trace.wheels), np.array(trace.encoders)
    # The encoders (what /joint_states carries, what the odometry node integrates) are MuJoCo's wheel joints.
    assert np.array_equal(encoders[:, 3 + N_ARM :], wheels)
    assert np.array_equal(run.configs[:, 3 + N_ARM :], wheels)
    odometry = WheelOdometry(run.configs[0, :3])
    pose = np.array([odometry.update(w) for w in wheels])
    truth = np.array(trace.chassis)
    assert np.abs(pose - truth).max() < 1e-3  # the chassis rolls on its wheels; odometry sees them per tick
    assert np.abs(pose - truth).max() > 0.0  # the plant integrates per physics step, odometry per tick


def test_a_wheel_speed_step_is_reached_through_the_servo_not_at_once() -> None:
    cfg = short_config()
    session = MujocoSession(cfg.task, cfg.plant, 0.01)
    start = session.state.config.copy()
    controls = np.concatenate([np.zeros(N_ARM), np.full(4, 10.0)])
    session.advance(controls, 0.0)
    turned = session.encoders[3 + N_ARM :] - start[3 + N_ARM :]
    assert np.all(turned > 0.0) and np.all(turned < 10.0 * 0.01)  # the kinematic plant turns 0.1 rad
    for _ in range(30):
        session.advance(controls, 0.0)
    # Near the set point (within 1 %: each wheel's drawn tread marker puts its mass a little off the axle, and
    # gravity on it is a load the servo leaves a small error against).
    assert np.allclose(session.joint_speeds[N_ARM:], 10.0, rtol=0.01)
    forward = odometry_step(start[:3], session.encoders[3 + N_ARM :] - start[3 + N_ARM :])
    assert np.allclose(session.state.config[:3], forward, atol=1e-4)


def test_faults_and_a_workcell_are_refused_on_mujoco() -> None:
    from youbot_core.plant_faults import PlantFaults

    cfg = short_config()
    with pytest.raises(ConfigError, match="plant_faults"):
        MujocoSession(cfg.task, cfg.plant, 0.01, faults=PlantFaults(wheel_slip=0.1))
    from youbot_cell.config import CellSimConfig

    cell = CellSimConfig.from_flat({**CellSimConfig.from_file(shipped_config("cell")).to_flat(),
                                    "plant.engine": "mujoco"})
    with pytest.raises(ConfigError, match="workcell"):
        simulate(cell)


# --- the graph ------------------------------------------------------------------------------------

LAUNCH = Path(sys.executable).with_name("youbot-launch")


@pytest.fixture(scope="module")
def graph_run(tmp_path_factory, short_runs):
    base = tmp_path_factory.mktemp("mjgraph")
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    params = doc["/**"]["ros__parameters"]
    params.update({**SHORT, "plant.engine": "mujoco"})
    path = base / "mujoco.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.run([str(LAUNCH), "--config", str(path), "--out", str(base / "run")], cwd=base, env=env,
                          capture_output=True, text=True, timeout=300, check=False)
    return proc, base / "run"


def test_the_graph_on_mujoco_equals_the_batch_to_1e_9(graph_run, short_runs) -> None:
    from tests.youbot_bringup.bags import read_anyreader, recorded_trajectory

    proc, out = graph_run
    assert proc.returncode == 0, proc.stdout + proc.stderr
    msgs, _ = read_anyreader(out / "bag")
    np.testing.assert_allclose(recorded_trajectory(msgs), short_runs[1].scene6_rows, rtol=0, atol=1e-9)


# --- the shipped default ----------------------------------------------------------------------------

def test_the_shipped_default_places_the_cube_on_mujoco() -> None:
    cfg = SimConfig.from_flat({**SimConfig.from_file(shipped_config("default")).to_flat(), "plant.engine": "mujoco"})
    result = simulate(cfg).plant_result
    assert result["grasped"] and result["success"], result


def test_the_workcell_plant_node_refuses_mujoco_before_it_publishes(ros_context) -> None:
    from youbot_cell.cell_plant_node import CellPlantNode
    from youbot_ros.overrides import overrides_for

    with pytest.raises(ConfigError, match="^plant.engine: mujoco runs the robot's task only"):
        CellPlantNode(context=ros_context, parameter_overrides=overrides_for(shipped_config("cell"), "plant_node",
                                                                             {"plant.engine": "mujoco"}))


def test_the_kinematic_sweep_refuses_a_mujoco_config_instead_of_ignoring_it() -> None:
    from youbot_core.batch import simulate_batch
    from youbot_core.errors import InputError

    with pytest.raises(InputError, match="^plant.engine: mujoco: this closed loop"):
        simulate_batch(short_config(), [1.0], [0.0])
