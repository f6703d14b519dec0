"""The shipped URDFs: generated from the model, and their kinematics are youbot_core's.

The forward kinematics here read the shipped file with the standard library's XML parser
(``youbot_description.urdf``: xml.etree, then the URDF joint rules) and compare with
``youbot_core.model.end_effector_pose``, the capstone's T_sb(q) T_b0 T_0e(θ), which knows
nothing of URDF.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from youbot_core import model
from youbot_core.robot_plant import PlantConfig
from youbot_core.se3 import planar_pose
from youbot_core.task import CUBE_SIZE
from youbot_description import generate, scene
from youbot_description.urdf import Joint, UrdfError, joint_transform, parse_urdf, transform_matrices

TOL = 1e-9
SAMPLES = 300


@pytest.fixture(scope="module")
def youbot():
    return scene.robot("youbot")


@pytest.fixture(scope="module")
def lift():
    return scene.robot("lift")


@pytest.mark.parametrize("name", sorted(generate.GENERATED))
def test_the_shipped_urdf_is_the_generators_output(name):
    shipped = (generate.URDF_DIR / name).read_text(encoding="utf-8")
    assert shipped == generate.GENERATED[name](), f"run `python -m youbot_description.generate` ({name} is stale)"


def test_the_workspace_install_has_the_shipped_urdfs_where_the_ament_index_points(monkeypatch):
    """share/youbot_description/urdf/ of make setup's colcon install, found through the ament index."""
    root = generate.URDF_DIR.parents[4]
    prefix = root / "ros2_ws" / "install" / "youbot_description"
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert scene.share_dir() == prefix / "share" / "youbot_description"
    for which, path in scene.urdf_paths().items():
        assert path.read_text(encoding="utf-8") == (generate.URDF_DIR / path.name).read_text(encoding="utf-8"), which
    assert scene.layout_path().is_file()


def random_configs(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 12) configurations: chassis anywhere in a 6 m square, any yaw, arm joints in their limits."""
    lo, hi = model.DEFAULT_JOINT_LIMITS.T
    return np.column_stack([rng.uniform(-math.pi, math.pi, n), rng.uniform(-3, 3, (n, 2)),
                            rng.uniform(lo, hi, (n, model.N_ARM)), rng.uniform(-50, 50, (n, model.N_WHEELS))])


def joint_positions(configs: np.ndarray, gripper: np.ndarray) -> dict[str, np.ndarray]:
    """/joint_states of configurations and gripper states, by joint name, as the plant publishes them."""
    names = (*model.ARM_JOINT_NAMES, *model.WHEEL_JOINT_NAMES)
    out = {name: configs[:, 3 + i] for i, name in enumerate(names)}
    out.update({name: model.finger_opening(gripper) for name in model.FINGER_JOINT_NAMES})
    return out


def test_urdf_forward_kinematics_equal_youbot_core_at_random_configurations(youbot):
    rng = np.random.default_rng(14)
    configs = random_configs(rng, SAMPLES)
    poses = youbot.link_poses(joint_positions(configs, rng.uniform(0, 1, SAMPLES)))
    worst = 0.0
    for config, T_fe in zip(configs, poses["end_effector"]):
        T_of = planar_pose(config[1], config[2], config[0])  # odom -> base_footprint, on the floor
        worst = max(worst, float(np.max(np.abs(T_of @ T_fe - model.end_effector_pose(config)))))
    assert worst <= TOL


def test_base_link_is_the_chassis_frame_and_the_arm_base_is_t_b0(youbot):
    poses = youbot.link_poses(joint_positions(np.zeros((1, 12)), np.zeros(1)))
    chassis = np.eye(4)
    chassis[2, 3] = model.CHASSIS_HEIGHT
    np.testing.assert_allclose(poses["base_link"][0], chassis, atol=TOL)
    np.testing.assert_allclose(poses["arm_link_0"][0], chassis @ model.T_B0, atol=TOL)


def test_joint_names_types_and_limits_are_the_products(youbot):
    speeds = PlantConfig()
    for i, name in enumerate(model.ARM_JOINT_NAMES):
        j = youbot.joint(name)
        assert j.type == "revolute"
        assert (j.lower, j.upper) == tuple(model.DEFAULT_JOINT_LIMITS[i])
    for name in model.WHEEL_JOINT_NAMES:
        assert youbot.joint(name).type == "continuous"
    moving = {j.name for j in youbot.moving_joints if j.mimic is None}
    assert moving == {*model.ARM_JOINT_NAMES, *model.WHEEL_JOINT_NAMES, *model.FINGER_JOINT_NAMES}
    for name in model.FINGER_JOINT_NAMES:  # the fingers: prismatic, in metres, as a real youBot's
        j = youbot.joint(name)
        assert (j.type, j.lower, j.upper) == ("prismatic", 0.0, model.FINGER_TRAVEL)
    text = scene.urdf_text("youbot")
    assert f'velocity="{generate._num(speeds.max_arm_speed)}"' in text
    assert f'velocity="{generate._num(speeds.max_wheel_speed)}"' in text


def test_a_positive_wheel_angle_rolls_the_wheel_forward(youbot):
    """Rolling without slip, the contact point is still: turning by +a about the axle moves the hub +r·a in x."""
    j = youbot.joint(model.WHEEL_JOINT_NAMES[0])
    xyz, quat = joint_transform(j, np.array([0.1]))
    R = transform_matrices(xyz, quat)[0, :3, :3]
    contact = R @ np.array([0.0, 0.0, -model.WHEEL_RADIUS_R])  # the point that was at the bottom, after turning
    assert contact[0] == pytest.approx(-model.WHEEL_RADIUS_R * math.sin(0.1), abs=TOL)  # it went back: hub forward


@pytest.mark.parametrize("gripper, gap", [(1.0, CUBE_SIZE), (0.0, CUBE_SIZE + 2 * generate.FINGER_TRAVEL)])
def test_closed_fingers_touch_the_cube_faces_and_open_ones_clear_them(youbot, gripper, gap):
    poses = youbot.link_poses(joint_positions(np.zeros((1, 12)), np.array([gripper])))
    e_inv = np.linalg.inv(poses["end_effector"][0])
    left, right = (e_inv @ poses[f"gripper_finger_{s}"][0] for s in ("l", "r"))
    assert left[1, 3] - right[1, 3] == pytest.approx(gap, abs=TOL)  # inner faces along y_e
    assert left[0, 3] == right[0, 3] == pytest.approx(0.0, abs=TOL)


def test_lift_urdf_has_the_main_cylinder_and_the_clamps_of_the_lift_node(lift):
    from lift_hydraulics.lift_params import LiftParams
    from lift_hydraulics.node import CLAMP_JOINT_NAME, JOINT_NAME

    p = LiftParams()
    main, clamp = lift.joint(JOINT_NAME), lift.joint(CLAMP_JOINT_NAME)
    assert (main.type, main.lower, main.upper, main.axis) == ("prismatic", 0.0, p.stroke_m, (0.0, 0.0, 1.0))
    assert (clamp.type, clamp.lower, clamp.upper) == ("prismatic", 0.0, p.clamp_travel_m)
    mimics = [j for j in lift.moving_joints if j.mimic is not None]
    assert len(mimics) == 3 and all(j.mimic == (CLAMP_JOINT_NAME, 1.0, 0.0) for j in mimics)
    # Closed, every jaw meets the workpiece's side.
    poses = lift.link_poses({JOINT_NAME: [0.3], CLAMP_JOINT_NAME: [p.clamp_travel_m]})
    platform_inv = np.linalg.inv(poses["lift_platform"][0])
    for i in range(1, 5):
        y = (platform_inv @ poses[f"lift_clamp_{i}"][0])[1, 3]
        assert abs(y) == pytest.approx(generate.WORKPIECE_SIZE[1] / 2, abs=TOL)
    assert poses["lift_platform"][0][2, 3] == pytest.approx(0.3 + lift.joint(JOINT_NAME).xyz[2], abs=TOL)


# --- the reader: each joint rule and each refusal --------------------------------------------------

def one_joint(kind: str, extra: str = "", origin: str = 'xyz="1 2 3" rpy="0 0 0"') -> str:
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind in ("revolute", "prismatic") else ""
    return (f'<robot name="t"><link name="a"/><link name="b"/><joint name="j" type="{kind}"><parent link="a"/>'
            f'<child link="b"/><origin {origin}/><axis xyz="0 0 2"/>{limit}{extra}</joint></robot>')


@pytest.mark.parametrize("kind", ["revolute", "continuous"])
def test_a_rotating_joint_is_its_origin_then_a_rotation_about_the_unit_axis(kind):
    j = parse_urdf(one_joint(kind, origin='xyz="1 2 3" rpy="0 0 1.5707963267948966"')).joint("j")
    T = transform_matrices(*joint_transform(j, np.array([0.3])))[0]
    c, s = math.cos(math.pi / 2 + 0.3), math.sin(math.pi / 2 + 0.3)  # both about z: the angles add
    np.testing.assert_allclose(T, [[c, -s, 0, 1], [s, c, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]], atol=TOL)


def test_a_prismatic_joint_moves_along_its_axis_turned_by_the_origin():
    j = parse_urdf(one_joint("prismatic", origin='xyz="1 2 3" rpy="1.5707963267948966 0 0"')).joint("j")
    T = transform_matrices(*joint_transform(j, np.array([0.5])))[0]
    np.testing.assert_allclose(T[:3, 3], [1, 2 - 0.5, 3], atol=TOL)  # z turned by +90° about x points along -y


def test_a_fixed_joint_ignores_any_position():
    j = parse_urdf(one_joint("fixed")).joint("j")
    xyz, quat = joint_transform(j, np.array([7.0]))
    np.testing.assert_allclose(xyz, [[1, 2, 3]])
    np.testing.assert_allclose(quat, [[0, 0, 0, 1]])


def test_a_mimic_joint_takes_multiplier_times_its_leader_plus_offset():
    text = ('<robot name="t"><link name="a"/><link name="b"/><link name="c"/>'
            '<joint name="lead" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>'
            '<joint name="follow" type="prismatic"><parent link="a"/><child link="c"/><axis xyz="1 0 0"/>'
            '<limit lower="0" upper="1" effort="1" velocity="1"/><mimic joint="lead" multiplier="-2" offset="0.5"/>'
            '</joint></robot>')
    robot = parse_urdf(text)
    assert robot.with_mimics({"lead": [0.1, 0.2]})["follow"].tolist() == pytest.approx([0.3, 0.1])
    with pytest.raises(KeyError, match="no position for joint 'lead'"):
        robot.link_poses({})


@pytest.mark.parametrize("text, message", [
    ("<robot><link", "not well-formed XML"),
    ("<model/>", "root element must be <robot>"),
    (one_joint("floating"), "joint 'j' has type 'floating'"),
    (one_joint("revolute").replace('<child link="b"/>', '<child link="z"/>'), "names link 'z'"),
    (one_joint("revolute").replace('<axis xyz="0 0 2"/>', '<axis xyz="0 0 0"/>'), "zero axis"),
    (one_joint("revolute").replace('xyz="1 2 3"', 'xyz="1 2"'), "origin xyz must have 3 numbers"),
    (one_joint("revolute", '<mimic joint="nobody"/>'), "mimics 'nobody'"),
    ('<robot name="t"><link name="a"/><link name="b"/></robot>', "exactly one root link"),
])
def test_a_malformed_urdf_is_refused_naming_what_is_wrong(text, message):
    with pytest.raises(UrdfError, match=message):
        parse_urdf(text)


def test_joint_defaults_follow_the_urdf_spec():
    j = parse_urdf('<robot name="t"><link name="a"/><link name="b"/><joint name="j" type="continuous">'
                   '<parent link="a"/><child link="b"/></joint></robot>').joint("j")
    assert j == Joint("j", "continuous", "a", "b", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
