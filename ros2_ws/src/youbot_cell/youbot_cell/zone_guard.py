"""The controller's zone guard: without the permit, no command takes the robot into the lift zone or deeper in.

The reference waits outside the zone until the permit is given (:mod:`youbot_cell.cell_plan`),
but a tracking error, an overshoot or a late permit withdrawal could still carry the robot in.
So the controller checks each command before it goes out: it predicts the next configuration
with the plant's own NextState (:func:`youbot_core.servo.next_state`) and the measured state, and
if that is inside the zone and closer to its axis than now while the permit is off, it sends
zero speeds instead. Leaving the zone is always allowed; so is anything with the permit. A robot
hold (a cell E-stop, or the lift lost with the robot inside) zeroes every command.

>>> from youbot_cell.config import CellConfig
>>> from youbot_core.robot_plant import PlantConfig
>>> cfg, plant = CellConfig(lift_xy=[1.0, 0.0], zone_radius_m=0.3), PlantConfig()
>>> step = PlantStep(0.01, plant.max_speed)
>>> q = np.concatenate([[0.0, 0.0, 0.0], np.zeros(5), np.zeros(4)])  # base front 0.41 m from the wall
>>> forward = np.concatenate([np.zeros(5), np.full(4, 20.0)])  # all wheels forward: +x at 0.95 m/s
>>> guard_command(q, forward, cfg, step, permit=False, hold=False).reason
''
>>> near = q.copy(); near[1] = 0.41 - 0.005  # 5 mm short of the wall: the next tick crosses it
>>> guard_command(near, forward, cfg, step, permit=False, hold=False).reason
'zone guard: the command would enter the lift zone without the permit'
>>> guard_command(near, forward, cfg, step, permit=True, hold=False).reason
''
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_cell.config import CellConfig
from youbot_core.control import FeedbackResult
from youbot_core.controller import Controller
from youbot_core.se3 import SE3
from youbot_core.servo import PlantStep, next_state
from youbot_cell.cell_inputs import lift_zone, robot_outline
from youbot_cell.zone import clearance

ENTERS = "zone guard: the command would enter the lift zone without the permit"
HELD = "robot hold: the cell holds the robot"


@dataclass(frozen=True)
class Guarded:
    """The controls to send (NextState order, rad/s) and why they were zeroed ('' if they were not)."""

    controls: NDArray[np.float64]
    reason: str = ""


@dataclass(frozen=True)
class CellControl:
    """One controller tick in a cell: the controls to send, the integral to keep, why the command was
    zeroed ('' if it was not) and the law's own result (its X_err)."""

    controls: NDArray[np.float64]
    integral: NDArray[np.float64]
    reason: str
    feedback: FeedbackResult


class GuardedController:
    """The controller's tick in a cell, a stepper: :class:`youbot_core.controller.Controller`'s step,
    then the guard. A zeroed command does not integrate (the loop is open while it holds). The
    controller node of a cell and the batch cell both step one."""

    def __init__(self, controller: Controller, cfg: CellConfig, plant: PlantStep) -> None:
        self.controller, self.cfg, self.plant = controller, cfg, plant

    def step(self, config: NDArray[np.float64], xd: SE3, xd_next: SE3, *, permit: bool, hold: bool) -> CellControl:
        """One tick at the measured ``config`` (φ, x, y, θ1..θ5, w1..w4) on the previous tick's outputs."""
        fb = self.controller.propose(config, xd, xd_next)
        guarded = guard_command(config, fb.controls, self.cfg, self.plant, permit=permit, hold=hold)
        if not guarded.reason:
            self.controller.commit(fb)
        return CellControl(guarded.controls, self.controller.integral, guarded.reason, fb)


def guard_command(config: NDArray[np.float64], controls: NDArray[np.float64], cfg: CellConfig, plant: PlantStep, *,
                  permit: bool, hold: bool) -> Guarded:
    """The guarded command for the measured ``config`` (φ, x, y, θ1..θ5, w1..w4)."""
    if hold:
        return Guarded(np.zeros_like(controls), HELD)
    if permit:
        return Guarded(controls)
    zone, outline = lift_zone(cfg), robot_outline(cfg)
    after, _ = next_state(config, controls, plant)
    now_m, next_m = clearance(config, zone, outline).robot_m, clearance(after, zone, outline).robot_m
    if next_m <= 0.0 and next_m < now_m:
        return Guarded(np.zeros_like(controls), ENTERS)
    return Guarded(controls)
