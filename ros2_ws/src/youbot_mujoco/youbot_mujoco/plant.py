"""The physics as a plant (``plant.engine: mujoco``): MuJoCo stepped in lockstep instead of the kinematic NextState.

:func:`plant_session` is what the plant node and the batch build their plant with: the kinematic
:class:`youbot_core.plant_session.PlantSession` for ``plant.engine: kinematic`` (the default), a
:class:`MujocoSession` for ``mujoco``. Both offer the same interface (``advance``, ``state``, ``encoders``,
``joint_speeds``, the safe-stop latch, ``result``), so neither caller branches on the engine again.
:func:`simulate` is ``youbot-sim``'s closed loop for either engine.

A :class:`MujocoSession` tick of ``dt`` is cut into equal physics steps of at most
``PhysicsConfig.max_step_s`` (one thread, a fixed step: a run repeats bit for bit):

- **the arm**: each joint's servo (``youbot_mujoco.mjcf``: kp on the position, kv on the speed, gravity
  compensation, the sum clamped to the youBot's joint torque) tracks the commanded speed and the
  commanded speed integrated from the joint's start, so a joint that lags catches up on its position;
- **the wheels**: velocity servos (kv over the wheel's load, a quarter of the robot's mass at the wheel's
  radius, clamped to ``PhysicsConfig.wheel_torque_nm``) on the commanded wheel speeds;
- **the chassis** rolls on the simulated wheels without slip: after each physics step its (φ, x, y) moves by
  the mecanum odometry of the wheels' turning in that step (:func:`youbot_core.mecanum.odometry_step`). The
  rollers' contact with the floor is not simulated (the chassis is kinematic on its wheels);
- **the gripper**: the fingers close (gripper command >= 0.5) with their force limit or open to their
  travel; **the cube** is a free body, held only by the fingers' contact and friction.

What the session reports: the configuration is the simulated one (the wheel angles are MuJoCo's, so the
odometry node, unchanged, integrates the simulated wheels), ``joint_speeds`` are the simulated joint speeds;
the cube counts as attached while both fingers touch it with the gripper closed, as grasped once it was
attached off its support, and as released when the gripper opens after a grasp. What the kinematic plant
has and this one has not: fault injection (refused at construction) and the missed-grasp safe stop (a
gripper closing on nothing just closes).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from youbot_core.control import ControlLaw
from youbot_core.controller import Controller
from youbot_core.cube import CubeState
from youbot_core.errors import ConfigError
from youbot_core.mecanum import body_twist, odometry_step, wheel_speeds
from youbot_core.model import CONTROLS_LEN, N_ARM
from youbot_core.odometry import WheelOdometry
from youbot_core.plant_faults import PlantFaults
from youbot_core.plant_session import PlantSession, Tick
from youbot_core.robot_plant import PlantConfig, PlantState
from youbot_core.se3 import planar_pose, quaternion_to_rotation, rotation_to_quaternion, row_to_se3, yaw_of
from youbot_core.sim_config import SimConfig
from youbot_core.simulate import PROGRESS_EVERY, SimResult
from youbot_core.task import Task
from youbot_mujoco.config import PhysicsConfig, steps_per_row

#: ``plant.engine``'s values.
KINEMATIC, MUJOCO = "kinematic", "mujoco"


class MujocoSession(PlantSession):
    """One run of the MuJoCo plant, from the task's start (see the module docstring)."""

    def __init__(self, task: Task, plant: PlantConfig, dt: float, *, gripper: float = 0.0,
                 faults: PlantFaults = PlantFaults(), safe_stop_bad_commands: int = 10,
                 physics: PhysicsConfig | None = None) -> None:
        if faults.active:
            raise ConfigError("plant_faults.* inject faults into the kinematic plant only: with plant.engine: "
                              "mujoco every fault rate must be 0")
        super().__init__(task, plant, dt, gripper=gripper, faults=faults,
                         safe_stop_bad_commands=safe_stop_bad_commands)
        from youbot_mujoco.engine import PhysicsWorld
        from youbot_mujoco.mjcf import WorldSpec

        self.physics = physics or PhysicsConfig()
        self.substeps = steps_per_row(self.dt, self.physics)
        self.world = PhysicsWorld(WorldSpec(task.tsc_initial(), None, self.physics, self.dt / self.substeps,
                                            driven_wheels=True))
        start = self.state.config
        self.world.place(start, self.state.gripper >= 0.5)
        #: The arm servos' position references (rad): the commanded speeds integrated from the start.
        self.arm_ref = start[3 : 3 + N_ARM].copy()
        self.chassis = start[:3].copy()

    def advance(self, controls: NDArray[np.float64], gripper: float) -> Tick:
        """One tick of ``controls`` (NextState order, rad/s, clipped to the limits) and a gripper command."""
        from youbot_mujoco.engine import Drive

        commanded = np.zeros(CONTROLS_LEN) if self.safe_stop is not None else np.asarray(controls, dtype=float)
        applied = np.clip(commanded, -self.max_speed, self.max_speed)
        saturated = bool(np.any(applied != commanded))
        closed = (self.state.gripper if self.safe_stop is not None else float(gripper)) >= 0.5
        world, h = self.world, self.dt / self.substeps
        arm_rate, wheel_rate = applied[:N_ARM], applied[N_ARM:]
        touching = [False, False]
        supported = False
        for _ in range(self.substeps):
            self.arm_ref = self.arm_ref + arm_rate * h
            wheels_before = world.wheels()
            # The chassis' rate is its wheels' (so contacts see the fingers move with it), its pose theirs after.
            rate = (odometry_step(self.chassis, world.joint_speeds()[N_ARM:] * h) - self.chassis) / h
            world.step(Drive(self.chassis, rate, self.arm_ref, arm_rate, wheels_before, wheel_rate, closed))
            # The chassis rolls on the wheels as they turned in this step (no slip), ready for the next one.
            self.chassis = odometry_step(self.chassis, world.wheels() - wheels_before)
            contacts = world.contacts()
            touching = [touching[i] or contacts.finger_force_n[i] > 0.0 for i in range(2)]
            supported = supported or contacts.cube_supported
        self.joint_speeds = world.joint_speeds()
        config = np.concatenate([self.chassis, world.arm_q(), world.wheels()])
        self.state = PlantState(config, self.state.gripper, self.state.cube, saturated)
        self.steps += 1
        self.saturations += int(saturated)
        self.contact_event(1.0 if closed else 0.0, all(touching), supported)
        return Tick(saturated, None)

    def contact_event(self, gripper: float, both_fingers: bool, supported: bool) -> None:
        """The cube's state after a tick, from the simulation: where it is, and whether the fingers hold it."""
        cube = self.state.cube
        attached = gripper >= 0.5 and both_fingers
        grasped = cube.grasped_ever or (attached and not supported)
        released = grasped and gripper < 0.5
        self.state = PlantState(self.state.config, gripper,
                                CubeState(self.world.cube_pose(), attached, None, grasped, released),
                                self.state.speed_saturated)

    def result(self, rejected_inputs: dict | None = None) -> dict:
        return {**super().result(rejected_inputs), "engine": MUJOCO}


def plant_session(task: Task, plant: PlantConfig, dt: float, **kwargs) -> PlantSession:
    """The plant ``plant.engine`` names, from the task's start (keywords: :class:`PlantSession`'s)."""
    return (MujocoSession if plant.engine == MUJOCO else PlantSession)(task, plant, dt, **kwargs)


def simulate(cfg: SimConfig, progress: Callable[[int], None] | None = None, *,
             max_ticks: int | None = None) -> SimResult:
    """``youbot-sim``'s closed loop on ``cfg.plant.engine``: the kinematic one is
    :func:`youbot_core.simulate.simulate`'s (compiled); on MuJoCo, :func:`simulate_stepped`. ``max_ticks``: stop
    after that many ticks."""
    if cfg.plant.engine != MUJOCO:
        from youbot_core.simulate import run_closed_loop

        return run_closed_loop(cfg, [cfg.control.kp], [cfg.control.ki], progress=progress,
                               max_ticks=max_ticks).member(0)
    return simulate_stepped(cfg, progress, max_ticks=max_ticks)


def as_received(chassis: NDArray[np.float64]) -> NDArray[np.float64]:
    """The odometry's (φ, x, y) as the controller node reads it from ``/odom``: φ through the message's quaternion
    (``youbot_ros.convert``'s ``odometry_msg`` and ``parse_odometry``). On MuJoCo the last bit of φ matters: the
    grasp's contacts grow an ulp of difference into millimetres, so the batch takes the graph's path exactly.

    >>> as_received(np.array([3.5, 1.0, 2.0])).round(12).tolist()  # φ comes back wrapped into (-π, π]
    [-2.78318530718, 1.0, 2.0]
    """
    pose = planar_pose(float(chassis[1]), float(chassis[2]), float(chassis[0]))
    phi = yaw_of(quaternion_to_rotation(rotation_to_quaternion(pose[:3, :3])))  # yaw_of reads the rotation only
    return np.array([phi, pose[0, 3], pose[1, 3]])


def refuse_workcell(engine: str) -> None:
    """ConfigError if a workcell is to run on ``engine`` (``plant.engine``): MuJoCo runs the robot's task only."""
    if engine == MUJOCO:
        raise ConfigError("plant.engine: mujoco runs the robot's task only: a workcell (cell.enabled: true) needs "
                          "plant.engine: kinematic")


def check_engine(cfg: SimConfig) -> None:
    """ConfigError if ``cfg`` asks MuJoCo for what it does not run: a layer on top of the robot (a workcell)."""
    if cfg.layer_on() is not None:
        refuse_workcell(cfg.plant.engine)


def simulate_stepped(cfg: SimConfig, progress: Callable[[int], None] | None = None, *,
                     max_ticks: int | None = None, rows: NDArray[np.float64] | None = None,
                     on_tick: Callable[[PlantSession], None] | None = None) -> SimResult:
    """The closed loop tick by tick, as the graph's nodes act, each through the stepper its node wraps: the
    odometry (:class:`WheelOdometry` on the plant's wheel encoders), the controller (:class:`Controller` on the
    odometry and the joint encoders, the reference rows k and k+1), the plant (:func:`plant_session`, the wheel
    speeds through the chassis twist the controller publishes and the plant turns back into wheel speeds).
    ``max_ticks`` stops after that many ticks (short runs); ``rows`` replaces the plan's reference rows (a
    scripted scenario: the gripper opened mid-carry); ``on_tick(session)`` is called at every tick, the start
    included."""
    check_engine(cfg)
    plan = cfg.plan()
    rows = plan.rows if rows is None else np.asarray(rows, dtype=float)
    rows = rows if max_ticks is None else rows[: max_ticks + 1]
    session = plant_session(cfg.task, cfg.plant, plan.dt, gripper=float(rows[0, 12]))
    controller = Controller(ControlLaw.from_config(cfg.control, cfg.plant))
    odometry = WheelOdometry(cfg.task.initial_config[:3])
    n = len(rows)
    configs, gripper = np.empty((n, 12)), np.empty(n)
    xerr, limited, saturated = np.empty((n - 1, 6)), np.zeros((n - 1, N_ARM), dtype=bool), np.zeros(n - 1, dtype=bool)
    configs[0], gripper[0] = session.state.config, session.state.gripper
    if on_tick is not None:
        on_tick(session)
    for k in range(n - 1):
        encoders = session.encoders
        measured = np.concatenate([as_received(odometry.update(encoders[3 + N_ARM :])), encoders[3:]])
        fb = controller.step(measured, row_to_se3(rows[k]), row_to_se3(rows[k + 1]))
        controls = np.concatenate([fb.controls[:N_ARM], wheel_speeds(body_twist(fb.controls[N_ARM:]))])
        tick = session.advance(controls, float(rows[k + 1, 12]))
        xerr[k], saturated[k] = fb.xerr, tick.saturated
        limited[k, list(fb.limited_joints)] = True
        configs[k + 1], gripper[k + 1] = session.state.config, session.state.gripper
        if on_tick is not None:
            on_tick(session)
        if progress is not None and (k + 1) % PROGRESS_EVERY == 0:
            progress(PROGRESS_EVERY)
    return SimResult(cfg, plan, configs, gripper, xerr, limited, saturated, session.state, session.result())
