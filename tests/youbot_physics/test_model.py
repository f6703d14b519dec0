"""The MuJoCo model: its kinematics are youbot_core's, its masses the URDF's, and the URDF loads in MuJoCo."""

from __future__ import annotations

import mujoco
import numpy as np

from youbot_core import model
from youbot_core.task import Task
from youbot_description.scene import urdf_paths
from youbot_mujoco import mjcf
from youbot_mujoco.config import PhysicsConfig
from youbot_mujoco.engine import PhysicsWorld, forward_pose


def test_the_mjcf_end_effector_equals_youbot_cores_fk_at_random_configurations():
    world = PhysicsWorld(mjcf.WorldSpec(Task().tsc_initial()))
    rng = np.random.default_rng(30)
    low, high = model.DEFAULT_JOINT_LIMITS[:, 0], model.DEFAULT_JOINT_LIMITS[:, 1]
    worst = 0.0
    for _ in range(300):
        config = np.concatenate([rng.uniform(-7.0, 7.0, 1), rng.uniform(-3.0, 3.0, 2), rng.uniform(low, high)])
        worst = max(worst, float(np.max(np.abs(forward_pose(world, config) - model.end_effector_pose(config)))))
    assert worst <= 1e-9


def test_the_urdf_with_its_inertials_loads_in_mujoco_with_the_published_masses():
    m = mujoco.MjModel.from_xml_path(str(urdf_paths()["youbot"]))
    masses = {m.body(i).name: float(m.body_mass[i]) for i in range(m.nbody)}
    assert masses["arm_link_2"] == 1.318 and masses["wheel_fl_link"] == 1.4 and masses["gripper_finger_l"] == 0.01


def test_the_servo_torque_limits_and_finger_force_are_the_configured_ones():
    cfg = PhysicsConfig()
    world = PhysicsWorld(mjcf.WorldSpec(Task().tsc_initial(), physics=cfg))
    m = world.model
    for name, tau in zip(model.ARM_JOINT_NAMES, cfg.arm_torque_nm):
        assert tuple(m.jnt_actfrcrange[m.joint(name).id]) == (-tau, tau)
    for name in mjcf.FINGER_JOINTS:
        assert tuple(m.actuator_forcerange[m.actuator(name).id]) == (-cfg.finger_force_n, cfg.finger_force_n)
    assert m.geom_size[m.geom(mjcf.CUBE).id].tolist() == [0.025, 0.025, 0.025]
    assert abs(m.body_mass[m.body(mjcf.CUBE).id] - cfg.cube_mass_kg) < 1e-12
