"""The youBot in MuJoCo, one step at a time: build the world, drive it, read its contacts. No file I/O.

:class:`PhysicsWorld` owns one ``MjModel``/``MjData`` pair built from a :class:`~youbot_mujoco.mjcf.WorldSpec`.
A caller drives it each step with a :class:`Drive` and steps it:

- the chassis (φ, x, y), the wheel angles and the lift's platform height are *kinematic*: set to the
  drive's positions and rates before every step (their joints carry a huge armature, so a step's
  contact forces do not move them either);
- the arm joints follow ``arm_q`` and ``arm_qdot`` through PD servos with gravity compensation, clamped
  to the joints' torque limits;
- each finger closes (``gripper_closed``) towards its stop past the cube's faces, its force limited,
  or opens to its travel.

:meth:`PhysicsWorld.contacts` sorts the step's contacts into the fingers' grip on the cube and the
forbidden pairs of groups (:data:`FORBIDDEN`). ``youbot_physics.check`` replays a recorded run with it;
:mod:`youbot_mujoco.plant` drives the same world from commanded speeds (``WorldSpec.driven_wheels``: the
wheels' velocity servos take ``wheel_rates``, the arm's references are the commanded speeds integrated,
the chassis' pose follows the simulated wheels) instead of recorded positions.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from youbot_core import model
from youbot_core.se3 import SE3
from youbot_mujoco import mjcf
from youbot_mujoco.config import PhysicsConfig

#: Pairs of collision groups that must never touch, with how physics.json names them.
FORBIDDEN = {
    frozenset(("arm", "chassis")): "arm-chassis",
    frozenset(("arm", "floor")): "arm-floor",
    frozenset(("arm", "lift")): "arm-platform",
    frozenset(("cube", "chassis")): "cube-chassis",
    frozenset(("chassis", "lift")): "chassis-platform",
}


@dataclass(frozen=True)
class Drive:
    """One step's drive: the chassis (φ rad, x m, y m) and its rates, the arm's joint references (rad, rad/s),
    the wheel angles (rad) and rates, the gripper command, the platform's top height (m) and rate."""

    chassis: NDArray[np.float64]
    chassis_rate: NDArray[np.float64]
    arm_q: NDArray[np.float64]
    arm_qdot: NDArray[np.float64]
    wheels: NDArray[np.float64]
    wheel_rates: NDArray[np.float64]
    gripper_closed: bool
    platform_m: float = 0.0
    platform_rate: float = 0.0


@dataclass(frozen=True)
class Contact:
    """A contact of the step: the two groups and bodies, its penetration depth (m) and normal force (N)."""

    groups: tuple[str, str]
    bodies: tuple[str, str]
    depth_m: float
    force_n: float


@dataclass(frozen=True)
class ContactState:
    """The step's contacts: each finger's normal force on the cube (N; 0 without contact) and the forbidden ones."""

    finger_force_n: tuple[float, float]
    forbidden: tuple[Contact, ...]
    cube_supported: bool = False  #: the cube touches the floor or the platform

    @property
    def both_fingers(self) -> bool:
        return self.finger_force_n[0] > 0.0 and self.finger_force_n[1] > 0.0


def _joint_inertia(m: mujoco.MjModel, config: NDArray[np.float64]) -> dict[str, float]:
    """The diagonal of the joint-space inertia (kg m^2) of each arm joint at arm configuration ``config``."""
    d = mujoco.MjData(m)
    for name, q in zip(model.ARM_JOINT_NAMES, config):
        d.qpos[m.joint(name).qposadr[0]] = q
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    return {name: float(full[m.joint(name).dofadr[0], m.joint(name).dofadr[0]]) for name in model.ARM_JOINT_NAMES}


#: The arm poses whose joint-space inertia sets the servo gains: θ2, θ3, θ4 at both ends and the middle of their
#: ranges (θ1 and θ5 do not change the inertia of any joint), so each servo is at least as fast as its
#: bandwidth wherever the arm is.
GAIN_POSES = tuple(np.array([0.0, t2, t3, t4, 0.0]) for t2 in np.linspace(*model.DEFAULT_JOINT_LIMITS[1], 3)
                   for t3 in np.linspace(*model.DEFAULT_JOINT_LIMITS[2], 3)
                   for t4 in np.linspace(*model.DEFAULT_JOINT_LIMITS[3], 3))


def arm_gains(spec: mjcf.WorldSpec, urdf_text: str | None = None) -> dict[str, tuple[float, float]]:
    """(kp, kv) per arm joint: the servo bandwidth with the joint's largest inertia over :data:`GAIN_POSES`
    (a cube held or not), from the model's own masses."""
    m = mujoco.MjModel.from_xml_string(mjcf.scene_xml(spec, urdf_text))
    inertia = [_joint_inertia(m, pose) for pose in GAIN_POSES]
    return mjcf.arm_gains_from({name: max(i[name] for i in inertia) for name in model.ARM_JOINT_NAMES}, spec.physics)


def build_xml(spec: mjcf.WorldSpec, urdf_text: str | None = None) -> str:
    """The world's MJCF with its servo gains."""
    return mjcf.scene_xml(spec, urdf_text, arm_gains(spec, urdf_text))


class PhysicsWorld:
    """A MuJoCo world of the youBot, its cube and, in a cell, the lift's platform."""

    def __init__(self, spec: mjcf.WorldSpec, urdf_text: str | None = None) -> None:
        self.spec = spec
        self.gains = arm_gains(spec, urdf_text)
        self.xml = mjcf.scene_xml(spec, urdf_text, self.gains)
        self.model = m = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(m)
        self._chassis = [m.joint(n).qposadr[0] for n in mjcf.CHASSIS_JOINTS]
        self._chassis_v = [m.joint(n).dofadr[0] for n in mjcf.CHASSIS_JOINTS]
        self._arm = [m.joint(n).qposadr[0] for n in model.ARM_JOINT_NAMES]
        self._wheels = [m.joint(n).qposadr[0] for n in model.WHEEL_JOINT_NAMES]
        self._wheels_v = [m.joint(n).dofadr[0] for n in model.WHEEL_JOINT_NAMES]
        self._fingers = [m.joint(n).qposadr[0] for n in mjcf.FINGER_JOINTS]
        self._arm_pos = [m.actuator(f"{n}/position").id for n in model.ARM_JOINT_NAMES]
        self._arm_vel = [m.actuator(f"{n}/velocity").id for n in model.ARM_JOINT_NAMES]
        self._finger_act = [m.actuator(n).id for n in mjcf.FINGER_JOINTS]
        self._wheel_act = ([m.actuator(f"{n}/velocity").id for n in model.WHEEL_JOINT_NAMES]
                           if spec.driven_wheels else None)
        self._lift = (m.joint(mjcf.LIFT_JOINT).qposadr[0], m.joint(mjcf.LIFT_JOINT).dofadr[0]) if spec.lift else None
        self._cube_body = m.body(mjcf.CUBE).id
        self._site = m.site(mjcf.EE_SITE).id
        groups = {}
        for g in range(m.ngeom):
            body = m.body(m.geom_bodyid[g]).name
            name = m.geom(g).name
            if name == "floor":
                groups[g] = "floor"
            elif name in ("lift_frame", mjcf.PLATFORM):
                groups[g] = "lift"
            elif name == mjcf.CUBE:
                groups[g] = "cube"
            else:
                groups[g] = mjcf.group_of(body)
        self._group = groups
        # A world geom (the floor, the lift's frame) is named by itself, a body's geom by its body.
        self._body_name = {g: (m.geom(g).name if m.geom_bodyid[g] == 0 else m.body(m.geom_bodyid[g]).name)
                           for g in range(m.ngeom)}
        self._finger_geoms = {g: i for g in range(m.ngeom) for i, link in enumerate(mjcf.FINGER_LINKS)
                              if self._body_name[g] == link}
        self._cube_geom = m.geom(mjcf.CUBE).id
        self._wrench = np.zeros(6)

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def physics(self) -> PhysicsConfig:
        return self.spec.physics

    def place(self, config: NDArray[np.float64], gripper_closed: bool, platform_m: float = 0.0) -> None:
        """Put the robot at ``config`` (φ, x, y, θ1..θ5, w1..w4) at rest, the fingers open or closed, the cube
        at its start, the platform's top at ``platform_m``; time 0."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        config = np.asarray(config, dtype=float)
        d.qpos[self._chassis] = config[:3]
        d.qpos[self._arm] = config[3:8]
        d.qpos[self._wheels] = config[8:12]
        travel = -self.physics.finger_press_m if gripper_closed else m.jnt_range[m.joint(mjcf.FINGER_JOINTS[0]).id][1]
        d.qpos[self._fingers] = 0.0 if gripper_closed else travel
        if self._lift is not None:
            d.qpos[self._lift[0]] = platform_m
        d.ctrl[self._arm_pos] = config[3:8]
        d.ctrl[self._arm_vel] = 0.0
        d.ctrl[self._finger_act] = travel
        mujoco.mj_forward(m, d)

    def step(self, drive: Drive) -> None:
        """One physics step of ``model.opt.timestep`` under ``drive``."""
        m, d = self.model, self.data
        d.qpos[self._chassis] = drive.chassis
        d.qvel[self._chassis_v] = drive.chassis_rate
        if self._wheel_act is None:  # turned to the drive's angles
            d.qpos[self._wheels] = drive.wheels
            d.qvel[self._wheels_v] = drive.wheel_rates
        else:  # their velocity servos' set points; ``drive.wheels`` is not used
            d.ctrl[self._wheel_act] = drive.wheel_rates
        if self._lift is not None:
            d.qpos[self._lift[0]] = drive.platform_m
            d.qvel[self._lift[1]] = drive.platform_rate
        d.ctrl[self._arm_pos] = drive.arm_q
        d.ctrl[self._arm_vel] = drive.arm_qdot
        open_travel = m.jnt_range[m.joint(mjcf.FINGER_JOINTS[0]).id][1]
        d.ctrl[self._finger_act] = -self.physics.finger_press_m if drive.gripper_closed else open_travel
        mujoco.mj_step(m, d)

    def contacts(self) -> ContactState:
        """The contacts of the last step: the fingers' normal forces on the cube and the forbidden contacts."""
        m, d = self.model, self.data
        fingers = [0.0, 0.0]
        forbidden = []
        supported = False
        for i in range(d.ncon):
            c = d.contact[i]
            if c.dist > c.includemargin:  # not active (no force); a forbidden contact must also penetrate
                continue
            g1, g2 = int(c.geom1), int(c.geom2)
            mujoco.mj_contactForce(m, d, i, self._wrench)
            force = float(self._wrench[0])
            if self._cube_geom in (g1, g2):
                other = g2 if g1 == self._cube_geom else g1
                if other in self._finger_geoms:
                    fingers[self._finger_geoms[other]] += force
                elif self._group[other] in ("floor", "lift"):
                    supported = True
            pair = frozenset((self._group[g1], self._group[g2]))
            if pair in FORBIDDEN and c.dist <= 0.0:
                forbidden.append(Contact((self._group[g1], self._group[g2]), (self._body_name[g1], self._body_name[g2]),
                                         float(-c.dist), force))
        return ContactState((fingers[0], fingers[1]), tuple(forbidden), supported)

    def cube_pose(self) -> SE3:
        """T_sc of the cube now."""
        d, b = self.data, self._cube_body
        T = np.eye(4)
        T[:3, :3] = d.xmat[b].reshape(3, 3)
        T[:3, 3] = d.xpos[b]
        return T

    def end_effector_pose(self) -> SE3:
        """T_se of the physical arm now (the site at {e})."""
        return _site_pose(self.data, self._site)

    def arm_q(self) -> NDArray[np.float64]:
        """θ1..θ5 (rad) of the physical arm now."""
        return self.data.qpos[self._arm].copy()

    def wheels(self) -> NDArray[np.float64]:
        """w1..w4 (rad) of the simulated wheels now."""
        return self.data.qpos[self._wheels].copy()

    def joint_speeds(self) -> NDArray[np.float64]:
        """θ̇1..θ̇5 and ẇ1..ẇ4 (rad/s) of the simulated joints now, NextState's control order."""
        return np.concatenate([self.data.qvel[[self.model.joint(n).dofadr[0] for n in model.ARM_JOINT_NAMES]],
                               self.data.qvel[self._wheels_v]])

    def arm_torque(self) -> NDArray[np.float64]:
        """The arm's actuator torques of the last step (N m), gravity compensation included."""
        dofs = [self.model.joint(n).dofadr[0] for n in model.ARM_JOINT_NAMES]
        return self.data.qfrc_actuator[dofs].copy()


def forward_pose(world: PhysicsWorld, config: NDArray[np.float64]) -> SE3:
    """T_se of the world's MJCF at ``config`` (φ, x, y, θ1..θ5): MuJoCo's forward kinematics, nothing stepped."""
    m = world.model
    d = mujoco.MjData(m)
    d.qpos[world._chassis] = config[:3]
    d.qpos[world._arm] = config[3:8]
    mujoco.mj_kinematics(m, d)
    return _site_pose(d, world._site)


def _site_pose(d: mujoco.MjData, site: int) -> SE3:
    """The 4x4 pose of a site in the world frame, from MuJoCo's last kinematics."""
    T = np.eye(4)
    T[:3, :3] = d.site_xmat[site].reshape(3, 3)
    T[:3, 3] = d.site_xpos[site]
    return T
