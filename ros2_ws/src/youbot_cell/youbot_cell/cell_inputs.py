"""From what the two machines measure to the supervisor's inputs: the ``cell`` parameters, and one tick's readings.

The supervisor (:mod:`youbot_cell.supervisor`) decides on two measured facts, computed here:

- **robot inside**: some part of the robot (base footprint, or arm links grown by the link margin)
  is within the lift zone, from the robot's measured configuration (:func:`youbot_cell.zone.clearance`);
- **lift ready**: the clamps are confirmed (B2 made), the stroke transducer X1 reads the lift's
  working height within ``height_tolerance_m`` and is still (its rate within ``still_speed_m_s``),
  and the lift reports no latched fault and no E-stop.

Never the lift logic's beliefs (its state name, its sequence phase): only its sensors and its
fault and E-stop outputs. The parameters are :class:`youbot_cell.config.CellConfig` (the
``cell`` group); the working height is ``cell.working_height_m``.

>>> cfg = CellConfig(lift_xy=(1.5, 0.0), working_height_m=0.40)
>>> at_work = LiftReading(x1_m=0.40, x1_rate_m_s=0.0, b2=True)
>>> i = cell_inputs(cfg, np.zeros(12), at_work)
>>> i.lift_ready, i.robot_inside
(True, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_cell.config import CellConfig
from youbot_core.errors import InputError
from youbot_cell.supervisor import CellInputs
from youbot_cell.zone import LiftZone, RobotOutline, clearance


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


def lift_zone(cfg: CellConfig) -> LiftZone:
    """The cell's keep-out cylinder."""
    return LiftZone((float(cfg.lift_xy[0]), float(cfg.lift_xy[1])), cfg.zone_radius_m)


def robot_outline(cfg: CellConfig) -> RobotOutline:
    """What of the robot must stay out of the zone, with the cell's link margin."""
    return RobotOutline(cfg.link_margin_m)


def lift_ready(cfg: CellConfig, lift: LiftReading) -> bool:
    """Clamped (B2), still, at working height (X1), no fault, no E-stop.

    >>> cfg = CellConfig(working_height_m=0.40)
    >>> lift_ready(cfg, LiftReading(0.398, 0.0, True)), lift_ready(cfg, LiftReading(0.39, 0.0, True))
    (True, False)
    >>> lift_ready(cfg, LiftReading(0.40, 0.002, True)), lift_ready(cfg, LiftReading(0.40, 0.0, False))
    (False, False)
    """
    return (lift.b2 and not lift.fault and not lift.estop and abs(lift.x1_rate_m_s) <= cfg.still_speed_m_s
            and abs(lift.x1_m - cfg.working_height_m) <= cfg.height_tolerance_m)


def cell_inputs(cfg: CellConfig, robot_config: NDArray[np.float64], lift: LiftReading, *,
                lift_wants_motion: bool = False, estop: bool = False, reset: bool = False) -> CellInputs:
    """The supervisor's inputs for one tick: the two measured facts, the lift's request, the cell
    E-stop (or the lift's own) and the operator's reset."""
    inside = not clearance(robot_config, lift_zone(cfg), robot_outline(cfg)).outside
    return CellInputs(lift_ready=lift_ready(cfg, lift), robot_inside=inside,
                      lift_wants_motion=lift_wants_motion, estop=estop or lift.estop, reset=reset)
