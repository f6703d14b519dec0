"""What the physics check assumes about the hardware, the cube and the contacts: every figure once, with its source.

The youBot's own figures (cited in the README's "The run in a physics engine"):

- **Arm joint torques** (N m): 9.5, 9.5, 6, 2, 1 for joints 1..5, the effort limits of the youBot's ROS
  description (``youbot_description``, ``urdf/youbot_arm/arm.urdf.xacro``). The driver's motor data
  (``youbot_driver``, ``config/youbot-manipulator.cfg``: torque constants 0.0335, 0.0335, 0.0335, 0.051,
  0.049 N m/A and gear ratios 156, 156, 100, 71, 71) put them at 1.8, 1.8, 1.8, 0.55 and 0.29 A of motor
  current (:func:`motor_current_a`), within what the arm's motors carry.
- **Gripper**: each finger pushes with at most 1 N and moves at most 0.1 m/s (the description's
  ``urdf/youbot_gripper/gripper.urdf.xacro`` finger joints: effort 1, velocity 0.1), over the driver's
  0.0115 m travel per finger (``youbot_core.model.FINGER_TRAVEL``).

Ours, chosen and justified here:

- **The cube**: 5 cm of pine (about 600 kg/m^3), 0.075 kg, the kind of wooden block a capstone cube
  stands for; its weight, 0.74 N, needs a friction coefficient of at least 0.37 between two 1 N fingers.
- **Friction** 0.5 for every contact (MuJoCo takes the larger of a pair's two coefficients): dry wood on
  aluminium or on a painted floor, 0.3-0.6 in handbooks, the middle of that range. The grasp then holds
  2 x 0.5 x 1 N = 1.0 N against the cube's 0.74 N: a margin of 1.36, which the carry's accelerations eat into.
- **Contacts**: MuJoCo's soft contact made as stiff as MuJoCo advises at the step (solref 0.004 s = twice
  the 2 ms step, damping ratio 1; its default 0.02 s let the 10 g fingers sink 2 mm into the cube at 1 N and
  chatter), solimp 0.9, 0.95, 0.001 m; an elliptic cone, impratio 1, 20 noslip iterations and torsional
  friction (condim 4), the set that measured the least creep of a held cube; one thread and a fixed step, so
  two runs of one input end bit-identical. What is left: a held cube still creeps down the fingers at about
  1.5 mm/s (soft contacts never stick exactly), which physics.json's slip includes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from youbot_core.declared_params import param
from youbot_core.errors import InputError
from youbot_core.task import CUBE_SIZE

#: The driver's motor data per arm joint (youbot_driver config/youbot-manipulator.cfg).
MOTOR_TORQUE_CONSTANT_NM_A = (0.0335, 0.0335, 0.0335, 0.051, 0.049)
GEAR_RATIO = (156, 156, 100, 71, 71)
#: Standard gravity (m/s^2).
GRAVITY = 9.81


@dataclass(frozen=True)
class PhysicsConfig:
    """The physics check's parameters (SI units); the defaults are justified in the module docstring."""

    arm_torque_nm: tuple = param([9.5, 9.5, 6.0, 2.0, 1.0], "arm joint torque limits 1..5, N m (the youBot's "
                                 "published effort limits)", length=5)
    finger_force_n: float = param(1.0, "largest force of one finger, N (the youBot gripper's effort)", gt=0.0)
    finger_speed_m_s: float = param(0.1, "largest speed of one finger, m/s (the youBot gripper's)", gt=0.0)
    finger_press_m: float = param(0.005, "how far past the cube's faces a closing finger may travel, m (its "
                                  "closed stop: the drawing's closed fingers touch the faces, a gripper that "
                                  "presses needs its stop beyond them)", gt=0.0, le=0.02)
    cube_mass_kg: float = param(0.075, "mass of the cube, kg (5 cm of pine)", gt=0.0)
    friction: float = param(0.5, "sliding friction coefficient of every contact", gt=0.0, le=2.0)
    servo_bandwidth_rad_s: float = param(60.0, "natural frequency of the arm's position servos at the arm's "
                                         "home pose, rad/s", gt=0.0, le=300.0)
    servo_damping_ratio: float = param(1.0, "damping ratio of the arm's position servos", gt=0.0, le=5.0)
    wheel_torque_nm: float = param(5.0, "plant (plant.engine: mujoco): torque limit of each wheel's velocity servo, "
                                   "N m", gt=0.0)
    wheel_servo_bandwidth_rad_s: float = param(60.0, "plant: bandwidth of the wheels' velocity servos (kv over "
                                               "the wheel's load inertia), rad/s", gt=0.0, le=300.0)
    max_step_s: float = param(0.002, "largest physics step, s (each CSV row is cut into equal steps no longer)",
                              gt=0.0, le=0.01)
    settle_s: float = param(0.5, "the last row is held this long at the end so a released cube comes to rest, s",
                            ge=0.0, le=5.0)
    solref: tuple = param([0.004, 1.0], "MuJoCo contact solref: time constant s (twice the largest step, the stiffest MuJoCo advises), damping ratio", length=2)
    solimp: tuple = param([0.9, 0.95, 0.001], "MuJoCo contact solimp: dmin, dmax, width m", length=3)
    contact_margin_m: float = param(0.0, "MuJoCo geom margin: contacts are found this far before touching, m",
                                    ge=0.0, le=0.01)
    condim: int = param(4, "MuJoCo contact dimension: 3 sliding friction, 4 adds torsional friction about the "
                        "normal (a pad's grip against a turn)", choices=[3, 4, 6])
    impratio: float = param(1.0, "MuJoCo impratio (frictional to normal impedance) of the elliptic cone", gt=0.0)
    noslip_iterations: int = param(20, "MuJoCo noslip_iterations (a post-solve that removes creep in the friction "
                                   "directions)", ge=0, le=100)

    def __post_init__(self) -> None:
        if any(not (isinstance(t, (int, float)) and t > 0) for t in self.arm_torque_nm):
            raise InputError(f"parameter 'arm_torque_nm' must be 5 positive torques (N m), got {self.arm_torque_nm!r}")

    @property
    def hold_margin(self) -> float:
        """What two fingers at full force hold by friction over the cube's weight (1: just holds).

        >>> round(PhysicsConfig().hold_margin, 2)
        1.36
        """
        return 2.0 * self.friction * self.finger_force_n / (self.cube_mass_kg * GRAVITY)

    def record(self) -> dict:
        """The parameters as physics.json records them, with the derived figures."""
        from youbot_core.declared_params import to_mapping

        return {**to_mapping(self), "cube_size_m": CUBE_SIZE, "cone": "elliptic", "integrator": "implicitfast",
                "threads": 1, "hold_margin": self.hold_margin}


def motor_current_a(torque_nm: float, joint: int) -> float:
    """The motor current (A) that gives ``torque_nm`` at arm joint ``joint`` (0..4): torque / (k_t x gear).

    >>> [round(motor_current_a(t, j), 2) for j, t in enumerate(PhysicsConfig().arm_torque_nm)]
    [1.82, 1.82, 1.79, 0.55, 0.29]
    """
    return torque_nm / (MOTOR_TORQUE_CONSTANT_NM_A[joint] * GEAR_RATIO[joint])


def finger_kv(cfg: PhysicsConfig) -> float:
    """The finger's damping (N s/m): a finger pushing with its full force moves at its full speed.

    >>> finger_kv(PhysicsConfig())
    10.0
    """
    return cfg.finger_force_n / cfg.finger_speed_m_s


def servo_gains(inertia_kg_m2: float, cfg: PhysicsConfig) -> tuple[float, float]:
    """(kp N m/rad, kv N m s/rad) of a joint servo with this joint-space inertia: kp = I w^2, kv = 2 zeta I w.

    >>> servo_gains(0.25, PhysicsConfig(servo_bandwidth_rad_s=10.0, servo_damping_ratio=1.0))
    (25.0, 5.0)
    """
    w = cfg.servo_bandwidth_rad_s
    return inertia_kg_m2 * w * w, 2.0 * cfg.servo_damping_ratio * inertia_kg_m2 * w


def steps_per_row(row_dt_s: float, cfg: PhysicsConfig) -> int:
    """How many equal physics steps cut one CSV row: the fewest no longer than ``max_step_s``.

    >>> steps_per_row(0.01, PhysicsConfig()), steps_per_row(0.002, PhysicsConfig()), steps_per_row(0.001, PhysicsConfig())
    (5, 1, 1)
    """
    return max(1, math.ceil(row_dt_s / cfg.max_step_s - 1e-9))
