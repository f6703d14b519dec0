"""youbot_core: the KUKA youBot mobile-manipulation capstone, as a pure numpy library (no rclpy).

The public API uses the capstone's names in snake_case:

- :func:`next_state` (NextState), :func:`trajectory_generator` (TrajectoryGenerator),
  :func:`feedback_control` (FeedbackControl) and :func:`simulate` (the final program).
"""

from youbot_core.control import ControlConfig, FeedbackResult, feedback_control
from youbot_core.errors import ConfigError, InputError, UnreachableError, YoubotError
from youbot_core.next_state import next_state
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.simulate import SimResult, simulate
from youbot_core.trajectory import TrajectoryOptions, plan_trajectory, trajectory_generator

__all__ = [
    "ConfigError",
    "ControlConfig",
    "FeedbackResult",
    "InputError",
    "SimConfig",
    "SimResult",
    "TrajectoryOptions",
    "UnreachableError",
    "YoubotError",
    "feedback_control",
    "next_state",
    "plan_trajectory",
    "shipped_config",
    "simulate",
    "trajectory_generator",
]
