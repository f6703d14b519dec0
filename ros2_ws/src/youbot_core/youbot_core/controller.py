"""The task-space controller as a stepper that owns its state: the law and the integral of X_err.

The controller node wraps one, and the batch cell steps one (behind the cell's zone guard), so
both run FeedbackControl through the same object: :func:`youbot_core.servo.control_step` (the
compiled kernel or its numpy reference), with the integral carried from tick to tick. A step may
be proposed and then committed or not: a command that a guard zeroes does not integrate (the loop
is open while the robot is held).

>>> from youbot_core.control import ControlConfig, ControlLaw
>>> from youbot_core.model import end_effector_pose
>>> from youbot_core.robot_plant import PlantConfig
>>> ctl = Controller(ControlLaw.from_config(ControlConfig(kp=1.0, ki=0.5), PlantConfig()))
>>> q = np.zeros(12)
>>> x = end_effector_pose(q); x_ahead = x.copy(); x_ahead[0, 3] += 0.01  # the reference 1 cm ahead in x
>>> fb = ctl.propose(q, x_ahead, x_ahead)
>>> bool(np.all(ctl.integral == 0)), ctl.commit(fb) is None, bool(np.any(ctl.integral != 0))
(True, True, True)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from youbot_core import servo
from youbot_core.control import ControlLaw, FeedbackResult
from youbot_core.se3 import SE3


class Controller:
    """FeedbackControl with its integral ∫X_err (6,), one :meth:`step` per servo tick."""

    def __init__(self, law: ControlLaw) -> None:
        self.law = law
        self.integral: NDArray[np.float64] = np.zeros(6)

    def propose(self, config: NDArray[np.float64], xd: SE3, xd_next: SE3) -> FeedbackResult:
        """The law's result at ``config`` (φ, x, y, θ1..θ5, …) for the reference pair, state unchanged."""
        return servo.control_step(self.law, config, xd, xd_next, self.integral)

    def commit(self, result: FeedbackResult) -> None:
        """Keep ``result``'s integral: its command went out."""
        self.integral = result.integral

    def step(self, config: NDArray[np.float64], xd: SE3, xd_next: SE3) -> FeedbackResult:
        """:meth:`propose`, then :meth:`commit`."""
        result = self.propose(config, xd, xd_next)
        self.commit(result)
        return result
