"""The MuJoCo model of a run: the youBot translated from its URDF, the floor, the cube and, in a cell, the lift.

The robot is not described a second time: :func:`scene_xml` reads the URDF that
``youbot_description.generate.youbot_urdf`` writes (the shipped ``youbot.urdf``) — its joints through
``youbot_description.urdf.parse_urdf``, its links' boxes and cylinders and their inertials (the
youBot's published masses) from the same text — so the kinematics are the URDF's, which are
``youbot_core.model``'s (``tests/youbot_physics`` holds the two to 1e-9). Only what a URDF does not say is
chosen here: the chassis' planar joints, the servos, the contacts and the world around the robot.

Bodies, by the collision group they are in (:data:`GROUPS`):

- ``floor``: the plane z = 0;
- ``chassis``: ``base_link``, the wheels and ``arm_link_0`` (moved kinematically along the run's (φ, x, y));
- ``arm``: ``arm_link_1..5`` and the two fingers (position servos; no contacts among themselves);
- ``cube``: a free body of edge ``CUBE_SIZE``;
- ``lift``: in a cell, the platform (moved kinematically to its recorded height) and the floor frame under it.

The chassis never touches the floor (it is carried at its height), so the floor and the chassis do
not collide; every other pair of groups does, and :mod:`youbot_mujoco.engine` sorts the contacts.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from youbot_core import model
from youbot_core.se3 import SE3
from youbot_core.task import CUBE_SIZE
from youbot_description import generate
from youbot_description.urdf import Robot, parse_urdf, rpy_to_quaternion
from youbot_mujoco.config import PhysicsConfig, finger_kv, servo_gains

#: Collision groups and their bit in MuJoCo's contype/conaffinity.
GROUPS = {"floor": 1, "lift": 2, "chassis": 4, "arm": 8, "cube": 16}
#: Which groups collide (symmetric): everything but floor-chassis (the chassis rides above the floor),
#: floor-lift (the lift stands on it) and arm-arm (the links' drawn boxes overlap at the joints).
COLLIDES = {
    "floor": ("arm", "cube"),
    "lift": ("chassis", "arm", "cube"),
    "chassis": ("lift", "arm", "cube"),
    "arm": ("floor", "lift", "chassis", "cube"),
    "cube": ("floor", "lift", "chassis", "arm"),
}
CHASSIS_LINKS = ("base_link", *(f"{w}_link" for w in model.WHEEL_JOINT_NAMES), "arm_link_0")
FINGER_LINKS = ("gripper_finger_l", "gripper_finger_r")
FINGER_JOINTS = model.FINGER_JOINT_NAMES
#: The chassis' planar joints on ``base_footprint``, in the CSV's order φ, x, y.
CHASSIS_JOINTS = ("chassis_phi", "chassis_x", "chassis_y")
CUBE, PLATFORM, LIFT_JOINT, EE_SITE = "cube", "lift_platform", "lift_platform_z", "end_effector"
#: Kinematically driven joints get this armature (kg, kg m^2), so the contact forces of a step cannot move
#: them before the next step sets them again: they follow the run as if infinitely heavy.
KINEMATIC_ARMATURE = 1e6


@dataclass(frozen=True)
class LiftGeometry:
    """The lift of a cell, as drawn (``youbot_description.generate.lift_drawing``): its axis on the floor (m),
    the platform's size (m, length x width x thickness) and the floor frame's size (m)."""

    xy: tuple[float, float]
    platform_size: tuple[float, float, float]
    frame_size: tuple[float, float, float]


@dataclass(frozen=True)
class WorldSpec:
    """What a run's world is made of: where the cube starts (T_sc), the lift in a cell, the physics parameters."""

    cube_pose: SE3
    lift: LiftGeometry | None = None
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    timestep_s: float = 0.002
    #: The wheels are driven by velocity servos (the plant, :mod:`youbot_mujoco.plant`) instead of being turned
    #: kinematically to recorded angles (the check).
    driven_wheels: bool = False


@dataclass(frozen=True)
class LinkShapes:
    """A URDF link's drawn primitives (shape, size, xyz, rpy, rgba) and its inertial (or None)."""

    shapes: tuple[tuple[str, tuple, tuple, tuple, tuple], ...]
    inertial: tuple[float, tuple, tuple] | None  #: (mass kg, com m, (ixx, iyy, izz, ixy, ixz, iyz) kg m^2)


def _floats(text: str | None, n: int) -> tuple[float, ...]:
    values = tuple(float(v) for v in (text or "").split())
    return values if values else (0.0,) * n


def link_shapes(urdf_text: str) -> dict[str, LinkShapes]:
    """Every link's visuals and inertial, read from the URDF text (the generator's: boxes and cylinders only)."""
    root = ET.fromstring(urdf_text)
    colours = {m.get("name"): _floats(m.find("color").get("rgba"), 4) for m in root.findall("material")
               if m.find("color") is not None}
    out = {}
    for link in root.findall("link"):
        shapes = []
        for visual in link.findall("visual"):
            origin = visual.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, 3)
            rpy = _floats(origin.get("rpy") if origin is not None else None, 3)
            geometry = visual.find("geometry")
            material = visual.find("material")
            rgba = colours.get(material.get("name") if material is not None else None, (0.7, 0.7, 0.7, 1.0))
            box, cyl = geometry.find("box"), geometry.find("cylinder")
            if box is not None:
                shapes.append(("box", _floats(box.get("size"), 3), xyz, rpy, rgba))
            elif cyl is not None:
                shapes.append(("cylinder", (float(cyl.get("radius")), float(cyl.get("length"))), xyz, rpy, rgba))
        inertial = None
        el = link.find("inertial")
        if el is not None:
            i = el.find("inertia")
            inertial = (float(el.find("mass").get("value")), _floats(el.find("origin").get("xyz"), 3),
                        tuple(float(i.get(k)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")))
        out[link.get("name")] = LinkShapes(tuple(shapes), inertial)
    return out


def _n(v: float) -> str:
    return repr(float(v))


def _ns(values) -> str:
    return " ".join(_n(v) for v in values)


def _wxyz(quat_xyzw) -> tuple[float, float, float, float]:
    x, y, z, w = quat_xyzw
    return (w, x, y, z)


def rotation_quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a rotation matrix (Shepperd's method: the largest of the four first, so no cancellation).

    >>> [round(v, 6) for v in rotation_quaternion(np.diag([1.0, -1.0, -1.0]))]
    [0.0, 1.0, 0.0, 0.0]
    """
    t = np.trace(R)
    candidates = [t, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = (s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s)
    elif k == 1:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = ((R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s)
    elif k == 2:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = ((R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = ((R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4)
    return tuple(float(v) for v in q)


def group_of(link: str) -> str:
    """The collision group of a robot link."""
    return "chassis" if link in CHASSIS_LINKS else "arm"


def _collision(group: str) -> dict[str, str]:
    affinity = sum(GROUPS[g] for g in COLLIDES[group])
    return {"contype": str(GROUPS[group]), "conaffinity": str(affinity)}


def _geom(parent: ET.Element, name: str, shape: str, size, xyz, quat, rgba, group: str, **extra) -> ET.Element:
    size_text = _ns((size[0] / 2, size[1] / 2, size[2] / 2)) if shape == "box" else _ns((size[0], size[1] / 2))
    return ET.SubElement(parent, "geom", name=name, type=shape, size=size_text, pos=_ns(xyz), quat=_ns(quat),
                         rgba=_ns(rgba), **_collision(group), **extra)


def _robot_body(parent: ET.Element, robot: Robot, link: str, shapes: dict[str, LinkShapes], gains: dict[str, tuple],
                cfg: PhysicsConfig, xyz=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0),
                wheel_armature: float = KINEMATIC_ARMATURE) -> None:
    body = ET.SubElement(parent, "body", name=link, pos=_ns(xyz), quat=_ns(quat))
    group = group_of(link)
    if group == "arm":
        body.set("gravcomp", "1")  # the servos carry the arm's weight within their torque (actuatorgravcomp)
    info = shapes[link]
    if info.inertial is not None:
        mass, com, (ixx, iyy, izz, ixy, ixz, iyz) = info.inertial
        ET.SubElement(body, "inertial", pos=_ns(com), mass=_n(mass), fullinertia=_ns((ixx, iyy, izz, ixy, ixz, iyz)))
    for i, (shape, size, gxyz, rpy, rgba) in enumerate(info.shapes):
        _geom(body, f"{link}/{i}", shape, size, gxyz, _wxyz(rpy_to_quaternion(*rpy)), rgba, group)
    if link == "end_effector":
        ET.SubElement(body, "site", name=EE_SITE, size="0.005", rgba="0 0.8 0 1")
    for j in robot.joints:
        if j.parent != link:
            continue
        child = ET.Element("placeholder")
        _robot_body(child, robot, j.child, shapes, gains, cfg, j.xyz, _wxyz(rpy_to_quaternion(*j.rpy)), wheel_armature)
        child_body = child[0]
        if j.type != "fixed":
            attrs = {"name": j.name, "axis": _ns(j.axis)}
            if j.name in model.ARM_JOINT_NAMES:
                i = model.ARM_JOINT_NAMES.index(j.name)
                tau = float(cfg.arm_torque_nm[i])
                attrs.update(type="hinge", range=_ns((j.lower, j.upper)), actuatorfrcrange=_ns((-tau, tau)),
                             actuatorgravcomp="true")
            elif j.name in FINGER_JOINTS:
                attrs.update(type="slide", range=_ns((-cfg.finger_press_m, j.upper)), actuatorgravcomp="true")
            elif j.type == "prismatic":
                attrs.update(type="slide")
            else:  # the wheels: turned kinematically to the run's wheel angles, or driven with the chassis' load
                attrs.update(type="hinge", armature=_n(wheel_armature))
            child_body.insert(0, ET.Element("joint", attrs))
        body.append(child_body)


def lift_geometry(cell) -> LiftGeometry:
    """The lift of a cell (a ``youbot_cell.config.CellConfig`` with ``enabled``), as it is drawn."""
    d = generate.lift_drawing(cell)
    return LiftGeometry((float(cell.lift_xy[0]), float(cell.lift_xy[1])), tuple(d.platform_size), tuple(d.frame_size))


def scene_xml(spec: WorldSpec, urdf_text: str | None = None, gains: dict[str, tuple[float, float]] | None = None) -> str:
    """The MJCF document of a run's world. ``gains``: (kp, kv) per arm joint (:func:`youbot_mujoco.engine.arm_gains`
    computes them from this model without gains); ``urdf_text``: the youBot URDF (default: the generator's)."""
    cfg = spec.physics
    text = generate.youbot_urdf() if urdf_text is None else urdf_text
    robot, shapes = parse_urdf(text), link_shapes(text)
    gains = gains or {name: (1.0, 0.1) for name in model.ARM_JOINT_NAMES}
    root = ET.Element("mujoco", model="youbot_physics")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=_n(spec.timestep_s), integrator="implicitfast", cone="elliptic",
                  impratio=_n(cfg.impratio), noslip_iterations=str(cfg.noslip_iterations),
                  gravity=_ns((0.0, 0.0, -9.81)))
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="640", offheight="480")
    ET.SubElement(visual, "quality", shadowsize="2048")
    ET.SubElement(ET.SubElement(root, "default"), "geom", condim=str(cfg.condim), friction=_ns((cfg.friction, 0.005, 0.0001)),
                  solref=_ns(cfg.solref), solimp=_ns(cfg.solimp), margin=_n(cfg.contact_margin_m))
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", name="grid", type="2d", builtin="checker", rgb1="0.82 0.82 0.80",
                  rgb2="0.72 0.72 0.70", width="256", height="256")
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="8 8", reflectance="0.05")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", name="sun", pos="0 0 4", dir="0 0 -1", directional="true", diffuse="0.8 0.8 0.8")
    ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 0.05", material="grid", **_collision("floor"))
    footprint = ET.SubElement(world, "body", name="base_footprint")
    # x and y first: MuJoCo composes a body's joints in order, so they slide along the floor frame's axes.
    for name, kind, axis in ((CHASSIS_JOINTS[1], "slide", "1 0 0"), (CHASSIS_JOINTS[2], "slide", "0 1 0"),
                             (CHASSIS_JOINTS[0], "hinge", "0 0 1")):
        ET.SubElement(footprint, "joint", name=name, type=kind, axis=axis, armature=_n(KINEMATIC_ARMATURE))
    ET.SubElement(footprint, "inertial", pos="0 0 0", mass=_n(generate.TOKEN_MASS),
                  diaginertia=_ns((generate.TOKEN_INERTIA,) * 3))
    base = robot.joint("base_footprint_joint")
    load = wheel_load_inertia(shapes) if spec.driven_wheels else KINEMATIC_ARMATURE
    _robot_body(footprint, robot, base.child, shapes, gains, cfg, base.xyz, _wxyz(rpy_to_quaternion(*base.rpy)), load)
    cube = ET.SubElement(world, "body", name=CUBE, pos=_ns(spec.cube_pose[:3, 3]),
                         quat=_ns(rotation_quaternion(spec.cube_pose[:3, :3])))
    ET.SubElement(cube, "freejoint", name=CUBE)
    _geom(cube, CUBE, "box", (CUBE_SIZE,) * 3, (0, 0, 0), (1, 0, 0, 0), (0.85, 0.15, 0.1, 1.0), "cube",
          mass=_n(cfg.cube_mass_kg))
    if spec.lift is not None:
        lift = spec.lift
        x, y = lift.xy
        # The frame around the pit is flush with the floor (drawn, as youbot_description draws it, but the robot
        # drives over it): no collisions.
        frame = _geom(world, "lift_frame", "box", lift.frame_size, (x, y, lift.frame_size[2] / 2), (1, 0, 0, 0),
                      (0.55, 0.55, 0.58, 1.0), "lift")
        frame.set("contype", "0")
        frame.set("conaffinity", "0")
        platform = ET.SubElement(world, "body", name=PLATFORM, pos=_ns((x, y, 0.0)))
        ET.SubElement(platform, "joint", name=LIFT_JOINT, type="slide", axis="0 0 1", armature=_n(KINEMATIC_ARMATURE))
        _geom(platform, PLATFORM, "box", lift.platform_size, (0, 0, -lift.platform_size[2] / 2), (1, 0, 0, 0),
              (0.2, 0.35, 0.7, 1.0), "lift")
    actuators = ET.SubElement(root, "actuator")
    for name in model.ARM_JOINT_NAMES:
        kp, kv = gains[name]
        ET.SubElement(actuators, "position", name=f"{name}/position", joint=name, kp=_n(kp))
        ET.SubElement(actuators, "velocity", name=f"{name}/velocity", joint=name, kv=_n(kv))
    if spec.driven_wheels:
        kv = load * cfg.wheel_servo_bandwidth_rad_s
        for name in model.WHEEL_JOINT_NAMES:
            ET.SubElement(actuators, "velocity", name=f"{name}/velocity", joint=name, kv=_n(kv),
                          forcerange=_ns((-cfg.wheel_torque_nm, cfg.wheel_torque_nm)))
    for name in FINGER_JOINTS:
        # Closing, the target is the stop past the cube: the force limit, not the position, decides the squeeze.
        ET.SubElement(actuators, "position", name=name, joint=name, kp=_n(2.0 * cfg.finger_force_n / cfg.finger_press_m),
                      kv=_n(finger_kv(cfg)), forcerange=_ns((-cfg.finger_force_n, cfg.finger_force_n)))
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def wheel_load_inertia(shapes: dict[str, LinkShapes]) -> float:
    """What one driven wheel accelerates, kg m^2: a quarter of the robot's mass (the URDF's, every link) at the
    wheel's radius, M r^2 / 4 (the chassis rolls on four wheels, so each carries a quarter of its inertia in
    translation; the wheel's own spin inertia is the URDF's, besides this)."""
    mass = sum(info.inertial[0] for info in shapes.values() if info.inertial is not None)
    return mass * model.WHEEL_RADIUS_R ** 2 / 4.0


def arm_gains_from(inertia: dict[str, float], cfg: PhysicsConfig) -> dict[str, tuple[float, float]]:
    """(kp, kv) per arm joint from its joint-space inertia at the home pose (:func:`servo_gains`)."""
    return {name: servo_gains(inertia[name], cfg) for name in model.ARM_JOINT_NAMES}


def servo_note() -> str:
    return ("each arm joint: kp (q_ref - q) + kv (qdot_ref - qdot) + gravity compensation, the sum clamped to the "
            "joint's torque limit")
