"""The shipped URDFs, generated from the one source of each number.

Kinematics (joint origins, axes, limits) come from ``youbot_core.model`` for the robot and from
``lift_hydraulics.lift_params.LiftParams`` defaults for the lift; only the primitive shapes drawn
around them are chosen here (sizes after the real youBot: a 0.58 x 0.38 m base, 0.0475 m
wheels). ``python -m youbot_description.generate`` rewrites ``urdf/youbot.urdf`` and
``urdf/lift.urdf``; ``tests/youbot_description`` checks that the shipped files equal this output.

The youBot tree (link names as on a real youBot, joint names as on ``/joint_states``)::

    base_footprint -> base_link -> wheel_{fl,fr,rr,rl}_link (continuous)
                                -> arm_link_0 -> arm_link_1 .. arm_link_5 (arm_joint_1..5)
                                                 arm_link_5 -> end_effector ({e} of the capstone)
                                                            -> gripper_finger_{l,r} (gripper_finger_joint_{l,r})

The fingers are two prismatic joints in metres, as on a real youBot (``youbot_core.model.FINGER_JOINT_NAMES``):
each finger's opening from its closed position, 0 (on the cube's faces) to ``FINGER_TRAVEL`` (open), both
on ``/joint_states``. The capstone's gripper state (0 open, 1 closed) is ``youbot_core.model.gripper_state``
of an opening, and an opening is ``finger_opening`` of a state.

The lift (root ``lift_base``, on the floor at the station pose of :mod:`youbot_description.scene`):
the platform rides the main cylinder (``lift_cylinder``, prismatic, 0..stroke); the four clamp
jaws move in by the clamp travel (``lift_clamp`` and three mimics). In a workcell the same tree is
drawn with the cell's platform (:func:`lift_drawing`, ``lift_urdf(cell=...)``); only the shipped
lift, outside a cell, is a file.
"""

from __future__ import annotations

import math
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from lift_hydraulics import design
from lift_hydraulics.lift_params import LiftParams
from youbot_core import model
from youbot_core.robot_plant import PlantConfig
from youbot_core.task import CUBE_SIZE

URDF_DIR = Path(__file__).resolve().parent / "urdf"

# --- drawing choices (m); none of them moves a frame the kinematics use ----------------------------
BODY_SIZE = (model.FOOTPRINT_LENGTH, 0.22, 0.075)  #: chassis body between the wheels
BODY_Z = -0.045  #: its centre below {b}
PLATE_SIZE = (model.FOOTPRINT_LENGTH, model.FOOTPRINT_WIDTH, 0.012)  #: top plate over the wheels: the footprint
PLATE_Z = -0.004
WHEEL_WIDTH = 0.07
#: Joint 5 turns about the approach axis z_e, so where along it the joint sits is a drawing choice.
JOINT_5_AFTER_JOINT_4 = 0.10
#: Each finger moves this far from its closed position (the real youBot's finger travel), m.
FINGER_TRAVEL = model.FINGER_TRAVEL
FINGER_SIZE = (0.02, 0.01, 0.055)  #: x, thickness (y), length (z)
FINGER_TIP_PAST_E = 0.015  #: the finger tips reach this far past {e} along z_e
PALM_BEHIND_E = 0.04  #: the palm's face is this far behind {e}
#: Effort limits are not modelled (the plant is kinematic): a nominal figure for the URDF.
NOMINAL_EFFORT = 10.0

#: Link masses (kg), the youBot's published figures: the base, wheels and arm links from the youBot's
#: ROS description (youbot_description, urdf/youbot_base/base.urdf.xacro: base 22 kg, each wheel 1.4 kg;
#: urdf/youbot_arm/limits.urdf.xacro, "Alu data sheet": arm links 0..5), the fingers from its gripper
#: (urdf/youbot_gripper/gripper.urdf.xacro: 0.01 kg each). Each link's mass is spread over its drawn
#: primitives by volume (a uniform density), which gives its centre of mass and inertia (:func:`solid_inertial`).
LINK_MASSES = {
    "base_link": 22.0,
    **{f"{name}_link": 1.4 for name in model.WHEEL_JOINT_NAMES},
    "arm_link_0": 0.961, "arm_link_1": 1.390, "arm_link_2": 1.318, "arm_link_3": 0.821, "arm_link_4": 0.769,
    "arm_link_5": 0.687,
    "gripper_finger_l": 0.01, "gripper_finger_r": 0.01,
}
#: A physics engine refuses a moving link without mass (MuJoCo: "mass and inertia of moving bodies must be
#: larger than mjMINVAL"): a token point inertial (kg, kg m^2) that moves nothing, for a moving frame that
#: carries no body (youbot_physics' chassis footprint).
TOKEN_MASS, TOKEN_INERTIA = 1e-6, 1e-12
LIFT_PLATFORM_SIZE = (1.6, 0.6, 0.06)
LIFT_FRAME_SIZE = (1.7, 0.7, 0.01)  #: the floor frame around the pit
#: The workpiece the clamps hold (drawn as a marker); the jaws meet its sides.
WORKPIECE_SIZE = (1.1, 0.30, 0.25)
CLAMP_X = 0.5  #: the clamps sit at x = ±CLAMP_X on the platform
CLAMP_BODY_PAST_JAW = 0.05  #: a clamp cylinder's centre is this far outside its open jaw's face
LIFT_JOINT = "lift_cylinder"  #: the lift node's main-cylinder joint on /lift/joint_states
LIFT_CLAMP_JOINT = "lift_clamp"  #: the lift node's clamp joint (travel from open, m)

MATERIALS = {
    "kuka_orange": (1.0, 0.45, 0.05, 1.0),
    "dark_grey": (0.15, 0.15, 0.15, 1.0),
    "grey": (0.55, 0.55, 0.58, 1.0),
    "steel": (0.78, 0.78, 0.80, 1.0),
    "lift_blue": (0.20, 0.35, 0.70, 1.0),
    "clamp_red": (0.80, 0.15, 0.10, 1.0),
}


def _num(v: float) -> str:
    text = format(float(v), ".12g")
    return "0" if text == "-0" else text


def _nums(values) -> str:
    return " ".join(_num(v) for v in values)


class _Urdf:
    """A tiny builder: links, joints, materials, in the order they are added."""

    def __init__(self, name: str, comment: str) -> None:
        self.root = ET.Element("robot", name=name)
        self.root.append(ET.Comment(comment))
        for material, rgba in MATERIALS.items():
            ET.SubElement(ET.SubElement(self.root, "material", name=material), "color", rgba=_nums(rgba))

    def link(self, name: str, *visuals: tuple[str, tuple, tuple, str, tuple], inertial: Inertial | None = None) -> None:
        """A link with visuals (shape, size, xyz, material, rpy); shape box (x y z) or cylinder (radius, length)."""
        link = ET.SubElement(self.root, "link", name=name)
        if inertial is not None:
            el = ET.SubElement(link, "inertial")
            ET.SubElement(el, "origin", xyz=_nums(inertial.com), rpy="0 0 0")
            ET.SubElement(el, "mass", value=_num(inertial.mass))
            ixx, iyy, izz, ixy, ixz, iyz = inertial.inertia
            ET.SubElement(el, "inertia", ixx=_num(ixx), ixy=_num(ixy), ixz=_num(ixz), iyy=_num(iyy), iyz=_num(iyz),
                          izz=_num(izz))
        for shape, size, xyz, material, rpy in visuals:
            visual = ET.SubElement(link, "visual")
            ET.SubElement(visual, "origin", xyz=_nums(xyz), rpy=_nums(rpy))
            geometry = ET.SubElement(visual, "geometry")
            if shape == "box":
                ET.SubElement(geometry, "box", size=_nums(size))
            else:
                ET.SubElement(geometry, "cylinder", radius=_num(size[0]), length=_num(size[1]))
            ET.SubElement(visual, "material", name=material)

    def joint(self, name: str, kind: str, parent: str, child: str, xyz, *, rpy=(0.0, 0.0, 0.0), axis=None,
              limit: tuple[float, float, float, float] | None = None, mimic: tuple[str, float, float] | None = None) -> None:
        """A joint; ``limit`` is (lower, upper, effort, velocity)."""
        joint = ET.SubElement(self.root, "joint", name=name, type=kind)
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=child)
        ET.SubElement(joint, "origin", xyz=_nums(xyz), rpy=_nums(rpy))
        if axis is not None:
            ET.SubElement(joint, "axis", xyz=_nums(axis))
        if limit is not None:
            lower, upper, effort, velocity = limit
            attrs = {"effort": _num(effort), "velocity": _num(velocity)}
            if kind != "continuous":
                attrs = {"lower": _num(lower), "upper": _num(upper), **attrs}
            ET.SubElement(joint, "limit", **attrs)
        if mimic is not None:
            ET.SubElement(joint, "mimic", joint=mimic[0], multiplier=_num(mimic[1]), offset=_num(mimic[2]))

    def text(self) -> str:
        ET.indent(self.root, space="  ")
        return '<?xml version="1.0"?>\n' + ET.tostring(self.root, encoding="unicode") + "\n"


@dataclass(frozen=True)
class Inertial:
    """A link's mass (kg), centre of mass in the link frame (m) and inertia about it (kg m^2):
    (ixx, iyy, izz, ixy, ixz, iyz), the products as URDF writes them (I = [[ixx, ixy, ixz], ...])."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]


def _rpy_matrix(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), URDF's fixed-axis rpy."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def solid_inertial(mass: float, visuals) -> Inertial:
    """The inertial of ``mass`` (kg) spread uniformly over the volume of a link's primitives (boxes and
    cylinders, as :meth:`_Urdf.link` takes them): each solid's own inertia, turned by its rpy and moved to
    the common centre of mass (parallel axes).

    >>> i = solid_inertial(12.0, [box((1.0, 2.0, 3.0), (0.0, 0.0, 0.5))])  # a solid box: m (b^2 + c^2) / 12
    >>> i.com, [round(v, 9) for v in i.inertia]
    ((0.0, 0.0, 0.5), [13.0, 10.0, 5.0, 0.0, 0.0, 0.0])
    >>> i = solid_inertial(2.0, [cylinder(1.0, 2.0, (1.0, 0, 0)), cylinder(1.0, 2.0, (-1.0, 0, 0))])
    >>> [round(v, 9) for v in i.inertia]  # about y and z each adds m d^2 = 2 to the two solids own
    [1.166666667, 3.166666667, 3.0, 0.0, 0.0, 0.0]
    """
    parts = []
    for shape, size, xyz, _material, rpy in visuals:
        if shape == "box":
            a, b, c = size
            volume = a * b * c
            own = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) / 12.0
        else:
            r, h = size
            volume = math.pi * r * r * h
            own = np.diag([(3 * r * r + h * h) / 12.0, (3 * r * r + h * h) / 12.0, r * r / 2.0])
        R = _rpy_matrix(rpy)
        parts.append((volume, np.asarray(xyz, dtype=float), R @ own @ R.T))
    total = sum(v for v, _, _ in parts)
    com = sum(v * c for v, c, _ in parts) / total
    inertia = np.zeros((3, 3))
    for volume, centre, own in parts:
        m = mass * volume / total
        d = centre - com
        inertia += m * own + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return Inertial(float(mass), tuple(float(v) for v in com),
                    tuple(float(inertia[i, j]) for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))))


def _massive(name: str, *visuals) -> dict:
    """``link`` keyword arguments: the link's published mass over its visuals (LINK_MASSES)."""
    return {"inertial": solid_inertial(LINK_MASSES[name], visuals)}


def box(size, xyz=(0.0, 0.0, 0.0), material="kuka_orange", rpy=(0.0, 0.0, 0.0)):
    return ("box", tuple(size), tuple(xyz), material, tuple(rpy))


def cylinder(radius, length, xyz=(0.0, 0.0, 0.0), material="kuka_orange", rpy=(0.0, 0.0, 0.0)):
    return ("cylinder", (radius, length), tuple(xyz), material, tuple(rpy))


def _rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy (R = Rz(y) Ry(p) Rx(r)) of a rotation matrix away from pitch ±π/2."""
    return (math.atan2(R[2, 1], R[2, 2]), -math.asin(max(-1.0, min(1.0, R[2, 0]))), math.atan2(R[1, 0], R[0, 0]))


#: Wheel i's centre in {b} (m): (±l, ±w) as in the capstone's F matrix, on the floor at radius r.
WHEEL_SIGNS = ((1, 1), (1, -1), (-1, -1), (-1, 1))


def youbot_urdf() -> str:
    """The youBot URDF."""
    u = _Urdf("youbot", " Generated by youbot_description.generate from youbot_core.model: do not edit. ")
    speed = PlantConfig()
    u.link("base_footprint")
    body = (box(BODY_SIZE, (0, 0, BODY_Z), "dark_grey"), box(PLATE_SIZE, (0, 0, PLATE_Z), "kuka_orange"))
    u.link("base_link", *body, **_massive("base_link", *body))
    u.joint("base_footprint_joint", "fixed", "base_footprint", "base_link", (0, 0, model.CHASSIS_HEIGHT))
    half_pi = math.pi / 2
    for name, (sx, sy) in zip(model.WHEEL_JOINT_NAMES, WHEEL_SIGNS):
        link = f"{name}_link"
        wheel = (cylinder(model.WHEEL_RADIUS_R, WHEEL_WIDTH, material="dark_grey", rpy=(half_pi, 0, 0)),
                 box((0.02, WHEEL_WIDTH + 0.002, 0.02), (model.WHEEL_RADIUS_R - 0.012, 0, 0), "grey"))
        u.link(link, *wheel, **_massive(link, *wheel))
        # Turning about +y rolls the wheel forward (+x), as positive wheel speeds do in F.
        u.joint(name, "continuous", "base_link", link,
                (sx * model.HALF_LENGTH_L, sy * model.HALF_WIDTH_W, model.WHEEL_RADIUS_R - model.CHASSIS_HEIGHT),
                axis=(0, 1, 0), limit=(0, 0, NOMINAL_EFFORT, speed.max_wheel_speed))
    # Arm base {0} in {b}: T_b0.
    arm_base = (cylinder(0.07, 0.06, (0, 0, 0.03), "dark_grey"),)
    u.link("arm_link_0", *arm_base, **_massive("arm_link_0", *arm_base))
    u.joint("arm_base_joint", "fixed", "base_link", "arm_link_0", model.T_B0[:3, 3], rpy=_rpy_of(model.T_B0[:3, :3]))
    # Joint 1 about z_0 through the origin of {0}; joints 2..4 about -y, stacked along z (model.arm_kinematics).
    wrist_to_e = model.HAND - JOINT_5_AFTER_JOINT_4
    chain = (
        ("arm_link_1", (0, 0, 0), (0, 0, 1),
         (box((0.12, 0.11, 0.12), (model.ARM_X_OFFSET / 2, 0, 0.12)),)),
        ("arm_link_2", (model.ARM_X_OFFSET, 0, model.SHOULDER_Z_0), (0, -1, 0),
         (box((0.06, 0.07, model.UPPER_ARM + 0.06), (0, 0, model.UPPER_ARM / 2)),)),
        ("arm_link_3", (0, 0, model.UPPER_ARM), (0, -1, 0),
         (box((0.05, 0.06, model.FOREARM + 0.05), (0, 0, model.FOREARM / 2)),)),
        ("arm_link_4", (0, 0, model.FOREARM), (0, -1, 0),
         (box((0.045, 0.055, JOINT_5_AFTER_JOINT_4 + 0.03), (0, 0, JOINT_5_AFTER_JOINT_4 / 2)),)),
        ("arm_link_5", (0, 0, JOINT_5_AFTER_JOINT_4), (0, 0, 1),
         (cylinder(0.025, wrist_to_e - PALM_BEHIND_E, (0, 0, (wrist_to_e - PALM_BEHIND_E) / 2), "dark_grey"),
          box((0.05, 2 * (CUBE_SIZE / 2 + FINGER_TRAVEL) + 0.02, 0.012),
              (0, 0, wrist_to_e - PALM_BEHIND_E - 0.006), "grey"))),
    )
    parent = "arm_link_0"
    for i, (link, xyz, axis, visuals) in enumerate(chain):
        lower, upper = model.DEFAULT_JOINT_LIMITS[i]
        u.link(link, *visuals, **_massive(link, *visuals))
        u.joint(model.ARM_JOINT_NAMES[i], "revolute", parent, link, xyz, axis=axis,
                limit=(lower, upper, NOMINAL_EFFORT, speed.max_arm_speed))
        parent = link
    u.link("end_effector")
    u.joint("end_effector_joint", "fixed", "arm_link_5", "end_effector", (0, 0, wrist_to_e))
    finger_z = (FINGER_TIP_PAST_E - FINGER_SIZE[2] / 2)
    for joint, (side, sign) in zip(model.FINGER_JOINT_NAMES, (("l", 1), ("r", -1))):
        link = f"gripper_finger_{side}"
        finger = (box(FINGER_SIZE, (0, sign * FINGER_SIZE[1] / 2, finger_z), "grey"),)
        u.link(link, *finger, **_massive(link, *finger))
        u.joint(joint, "prismatic", "arm_link_5", link, (0, sign * CUBE_SIZE / 2, wrist_to_e), axis=(0, sign, 0),
                limit=(0.0, FINGER_TRAVEL, NOMINAL_EFFORT, 0.1))
    return u.text()


class CellLayout(Protocol):
    """What the drawing reads of a workcell's ``cell.*`` group (``youbot_cell.config.CellConfig`` is one): this
    package sits below the cell layer and draws whatever has these attributes."""

    enabled: bool
    lift_xy: tuple  #: the lift's axis on the floor (x, y), m
    platform_half_size_m: float
    platform_height_at_home_m: float


def in_cell(cell: CellLayout | None) -> bool:
    """Whether ``cell`` is a workcell's (given and ``cell.enabled``): then the lift is drawn as the cell's."""
    return cell is not None and cell.enabled


@dataclass(frozen=True)
class LiftDrawing:
    """The lift's drawn geometry in ``lift_base`` (m), what its URDF and animation.gif draw.

    ``lift_base`` is on the floor; the platform frame (``lift_platform``) is the platform's top face,
    which at home rests on the floor frame: :attr:`home_height_m` above the floor.
    """

    platform_size: tuple[float, float, float]  #: length (x), width (y), thickness (z)
    frame_size: tuple[float, float, float]  #: the floor frame around the pit, lying on the floor
    clamp_x: float  #: the clamp jaws sit at x = ±clamp_x on the platform
    open_y: float  #: open, the jaws' faces are at y = ±open_y; they close inwards by the clamp travel
    workpiece_size: tuple[float, float, float] | None  #: what the jaws hold (a marker); None: nothing

    @property
    def home_height_m(self) -> float:
        """The platform's top above the floor with the lift at home, m."""
        return self.frame_size[2] + self.platform_size[2]


def lift_drawing(cell: CellLayout | None = None, params: LiftParams | None = None) -> LiftDrawing:
    """The shipped lift, or in a cell (``cell.enabled``) the cell's.

    The cell's platform is a square of side ``2 * cell.platform_half_size_m`` whose top is
    ``cell.platform_height_at_home_m`` above the floor at home; neither it nor the floor frame
    goes below the floor: the frame is ``LIFT_FRAME_SIZE[2]`` thick, or half the home height if
    that is less, and the platform is the rest. The jaws are on its x edges and hold nothing.

    >>> from types import SimpleNamespace as Cell
    >>> d = lift_drawing(Cell(enabled=True, platform_half_size_m=0.2, platform_height_at_home_m=0.05))
    >>> [round(v, 6) for v in (*d.platform_size, d.frame_size[2], d.home_height_m, d.clamp_x)], d.workpiece_size
    ([0.4, 0.4, 0.04, 0.01, 0.05, 0.2], None)
    >>> round(lift_drawing().home_height_m, 6), lift_drawing().workpiece_size
    (0.07, (1.1, 0.3, 0.25))
    """
    travel = (params or LiftParams()).clamp_travel_m
    if not in_cell(cell):
        return LiftDrawing(LIFT_PLATFORM_SIZE, LIFT_FRAME_SIZE, CLAMP_X, WORKPIECE_SIZE[1] / 2 + travel,
                           WORKPIECE_SIZE)
    side, home = 2 * cell.platform_half_size_m, cell.platform_height_at_home_m
    frame = min(LIFT_FRAME_SIZE[2], home / 2)
    border = LIFT_FRAME_SIZE[0] - LIFT_PLATFORM_SIZE[0]  # the frame reaches past the platform as the shipped one
    return LiftDrawing((side, side, home - frame), (side + border, side + border, frame), cell.platform_half_size_m,
                       travel, None)


def lift_urdf(params: LiftParams | None = None, *, cell: CellLayout | None = None) -> str:
    """The lift URDF, sized from LiftParams (stroke, bores, clamp travel), drawn as ``lift_drawing(cell)``."""
    p = params or LiftParams()
    d = lift_drawing(cell, p)
    source = "LiftParams and the cell's parameters" if in_cell(cell) else "lift_hydraulics.LiftParams"
    u = _Urdf("lift", f" Generated by youbot_description.generate from {source}: do not edit. ")
    thickness = d.platform_size[2]
    barrel = p.bore_m / 2 + 0.015
    u.link("lift_base", box(d.frame_size, (0, 0, d.frame_size[2] / 2), "grey"),
           cylinder(barrel, p.stroke_m + 0.05, (0, 0, -(p.stroke_m + 0.05) / 2), "dark_grey"))
    u.link("lift_platform", box(d.platform_size, (0, 0, -thickness / 2), "lift_blue"),
           cylinder(p.rod_m / 2, p.stroke_m, (0, 0, -thickness - p.stroke_m / 2), "steel"),
           *(cylinder(design.CLAMP_BORE_M / 2 + 0.005, 0.08,
                      (sx * d.clamp_x, sy * (d.open_y + CLAMP_BODY_PAST_JAW), 0.04), "clamp_red", (math.pi / 2, 0, 0))
             for sx, sy in WHEEL_SIGNS))
    # The platform frame is its top face; at home that is the floor frame's top.
    u.joint(LIFT_JOINT, "prismatic", "lift_base", "lift_platform", (0, 0, d.home_height_m),
            axis=(0, 0, 1), limit=(0.0, p.stroke_m, p.relief_pressure_pa * p.main.piston_area_m2, p.main.extend_speed_m_s))
    for i, (sx, sy) in enumerate(WHEEL_SIGNS, start=1):
        link = f"lift_clamp_{i}"
        u.link(link, box((0.06, 0.02, 0.08), (0, sy * 0.01, 0.04), "clamp_red"),
               cylinder(design.CLAMP_ROD_M / 2, 0.05, (0, sy * 0.045, 0.04), "steel", (math.pi / 2, 0, 0)))
        name = LIFT_CLAMP_JOINT if i == 1 else f"{LIFT_CLAMP_JOINT}_{i}"
        u.joint(name, "prismatic", "lift_platform", link, (sx * d.clamp_x, sy * d.open_y, 0), axis=(0, -sy, 0),
                limit=(0.0, p.clamp_travel_m, NOMINAL_EFFORT, p.clamp_travel_m),
                mimic=None if i == 1 else (LIFT_CLAMP_JOINT, 1.0, 0.0))
    return u.text()


#: Shipped file name -> its generator.
GENERATED = {"youbot.urdf": youbot_urdf, "lift.urdf": lift_urdf}


def main(argv: list[str] | None = None) -> int:
    """Rewrite the shipped URDFs (``--check``: exit 1 if one differs instead)."""
    check = "--check" in (sys.argv[1:] if argv is None else argv)
    stale = []
    for name, make in GENERATED.items():
        path, text = URDF_DIR / name, make()
        if path.is_file() and path.read_text(encoding="utf-8") == text:
            continue
        stale.append(name)
        if not check:
            path.write_text(text, encoding="utf-8")
    verb = "differ from the generator" if check else "rewritten"
    print(f"youbot_description: {', '.join(stale) or 'nothing'} {verb}")
    return 1 if check and stale else 0


if __name__ == "__main__":
    sys.exit(main())
