"""From what the two machines measure to the supervisor's inputs: the ``cell`` parameters, and one tick's readings.

The supervisor (:mod:`youbot_cell.supervisor`) decides on two measured facts, computed here:

- **robot inside**: some part of the robot (base footprint, or arm links grown by the link margin)
  is within the lift zone, from the robot's measured configuration (:func:`youbot_cell.zone.clearance`);
- **lift ready**: the clamps are confirmed (B2 made), the stroke transducer X1 reads the lift's
  working height within ``height_tolerance_m`` and is still (its rate within ``still_speed_m_s``),
  and the lift reports no latched fault and no E-stop.

Never the lift logic's beliefs (its state name, its sequence phase): only its sensors and its
fault and E-stop outputs. The working height itself is the lift's own parameter
(``lift_node.working_height_m``, stroke from home), not repeated here.

>>> cfg = CellConfig(lift_xy=(1.5, 0.0))
>>> at_work = LiftReading(x1_m=0.40, x1_rate_m_s=0.0, b2=True)
>>> i = cell_inputs(cfg, 0.40, np.zeros(12), at_work)
>>> i.lift_ready, i.robot_inside
(True, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.declared_params import param
from youbot_core.errors import InputError
from youbot_cell.supervisor import CellInputs
from youbot_cell.zone import LiftZone, RobotOutline, clearance


@dataclass(frozen=True)
class CellConfig:
    """The ``cell`` parameters: where the lift stands, its keep-out zone, and the readiness tolerances."""

    lift_xy: tuple = param([1.5, 0.0], "the lift's axis on the floor (x, y) in {s}, m", length=2)
    zone_radius_m: float = param(0.45, "radius of the lift zone, the vertical cylinder the platform, clamps and "
                                 "workpiece can sweep, m", gt=0.0, le=5.0)
    platform_height_at_home_m: float = param(0.05, "height of the platform's top above the floor with the lift at "
                                             "home, m", ge=0.0, le=2.0)
    link_margin_m: float = param(0.05, "margin around the arm's links (their width, the gripper, a held cube), m",
                                 ge=0.0, le=0.5)
    height_tolerance_m: float = param(0.005, "X1 within this of the working height counts as at working height, m",
                                      gt=0.0, le=0.1)
    still_speed_m_s: float = param(0.001, "|X1's rate| at or below this counts as stationary, m/s", gt=0.0, le=0.1)
    delay_ticks: int = param(1, "ticks by which the robot's and the lift's nodes act on the supervisor's outputs "
                             "late (at least their real delay)", ge=1, le=100)

    def __post_init__(self) -> None:
        if len(self.lift_xy) != 2 or not all(math.isfinite(float(v)) for v in self.lift_xy):
            raise InputError(f"parameter 'cell.lift_xy' must be two finite coordinates (m), got {self.lift_xy!r}")

    @property
    def zone(self) -> LiftZone:
        return LiftZone((float(self.lift_xy[0]), float(self.lift_xy[1])), self.zone_radius_m)

    @property
    def outline(self) -> RobotOutline:
        return RobotOutline(self.link_margin_m)

    def platform_height_m(self, x1_m: float) -> float:
        """The platform top's height above the floor with the lift at stroke position ``x1_m``, m.

        >>> CellConfig(platform_height_at_home_m=0.05).platform_height_m(0.2)
        0.25
        """
        return self.platform_height_at_home_m + x1_m


@dataclass(frozen=True)
class LiftReading:
    """The lift's measured signals at one tick: X1 (stroke transducer, m from home) and its rate (m/s),
    B2 (the clamp pressure switch), whether its interlock has latched a fault, and its E-stop."""

    x1_m: float
    x1_rate_m_s: float
    b2: bool
    fault: bool = False
    estop: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.x1_m) and math.isfinite(self.x1_rate_m_s)):
            raise InputError(f"a lift reading needs finite X1 and rate, got {self.x1_m!r} m and {self.x1_rate_m_s!r} m/s")


def lift_ready(cfg: CellConfig, working_height_m: float, lift: LiftReading) -> bool:
    """Clamped (B2), still, at working height (X1), no fault, no E-stop.

    >>> cfg = CellConfig()
    >>> lift_ready(cfg, 0.40, LiftReading(0.398, 0.0, True)), lift_ready(cfg, 0.40, LiftReading(0.39, 0.0, True))
    (True, False)
    >>> lift_ready(cfg, 0.40, LiftReading(0.40, 0.002, True)), lift_ready(cfg, 0.40, LiftReading(0.40, 0.0, False))
    (False, False)
    """
    return (lift.b2 and not lift.fault and not lift.estop and abs(lift.x1_rate_m_s) <= cfg.still_speed_m_s
            and abs(lift.x1_m - working_height_m) <= cfg.height_tolerance_m)


def cell_inputs(cfg: CellConfig, working_height_m: float, robot_config: NDArray[np.float64], lift: LiftReading, *,
                lift_wants_motion: bool = False, estop: bool = False, reset: bool = False) -> CellInputs:
    """The supervisor's inputs for one tick: the two measured facts, the lift's request, the cell
    E-stop (or the lift's own) and the operator's reset."""
    inside = not clearance(robot_config, cfg.zone, cfg.outline).outside
    return CellInputs(lift_ready=lift_ready(cfg, working_height_m, lift), robot_inside=inside,
                      lift_wants_motion=lift_wants_motion, estop=estop or lift.estop, reset=reset)
