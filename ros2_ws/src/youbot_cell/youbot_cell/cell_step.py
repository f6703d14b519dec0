"""One tick of the cell supervisor from the two machines' measurements: what ``cell_node`` and the batch cell run.

:func:`cell_tick` turns one tick's measurements into the supervisor's inputs
(:func:`youbot_cell.cell_inputs.cell_inputs`: the robot's measured configuration, the lift's X1,
its rate from the previous sample, B2, fault and E-stop), steps the declared table
(:func:`youbot_cell.supervisor.step`), and adds what the lift's sequence needs: ``work_done``, the
robot has been in the zone and is out again. The result, :class:`CellStatus`, is what every
consumer reads one tick late: the trajectory (permit: the gate), the controller (the zone guard),
the plant (robot hold) and the lift (robot clear, work done).

>>> from youbot_core.cell_config import CellConfig
>>> cfg = CellConfig(lift_xy=[1.5, 0.0], working_height_m=0.2)
>>> mem, status = CellMemory(), None
>>> for x1 in (0.0, 0.1, 0.2, 0.2, 0.2, 0.2):
...     mem, status = cell_tick(mem, cfg, np.zeros(12), LiftSample(x1, b2=True), 0.01)
>>> status.mode.value, status.permit, status.robot_clear
('permit', True, False)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from youbot_core.cell_config import CellConfig
from youbot_cell.cell_inputs import LiftReading, lift_ready, lift_zone, robot_outline
from youbot_cell.supervisor import CellInputs, CellState, Mode, step
from youbot_cell.zone import clearance


@dataclass(frozen=True)
class LiftSample:
    """The lift's signals at one scan, as it publishes them: X1 (m from home), B2, a latched fault, its E-stop."""

    x1_m: float
    b2: bool
    fault: bool = False
    estop: bool = False


@dataclass(frozen=True)
class CellStatus:
    """The supervisor's outputs at one tick, and the measurements they came from."""

    mode: Mode = Mode.RETREAT
    permit: bool = False
    robot_clear: bool = False
    robot_hold: bool = False
    fault: str = ""
    robot_inside: bool = False
    clearance_m: float = 0.0
    lift_ready: bool = False
    work_done: bool = False


#: What the consumers act on before the cell's first tick: nothing is given.
NOTHING_GIVEN = CellStatus()


@dataclass(frozen=True)
class CellMemory:
    """The cell's state between ticks: the supervisor's, whether the robot has been inside since the
    lift was last ready for it, and the previous X1 sample (for its rate)."""

    supervisor: CellState = field(default_factory=CellState)
    visited: bool = False
    x1_prev_m: float | None = None


def cell_tick(mem: CellMemory, cfg: CellConfig, robot_config: NDArray[np.float64], lift: LiftSample, dt: float, *,
              wants_motion: bool = False, estop: bool = False, reset: bool = False) -> tuple[CellMemory, CellStatus]:
    """One tick: the measured inputs, the table's step, ``work_done``. ``dt``: the tick (s)."""
    rate = 0.0 if mem.x1_prev_m is None else (lift.x1_m - mem.x1_prev_m) / dt
    reading = LiftReading(lift.x1_m, rate, lift.b2, lift.fault, lift.estop)
    c = clearance(robot_config, lift_zone(cfg), robot_outline(cfg))
    inside = not c.outside
    ready = lift_ready(cfg, reading)
    inputs = CellInputs(lift_ready=ready, robot_inside=inside, lift_wants_motion=wants_motion,
                        estop=estop or lift.estop, reset=reset)
    supervisor, out = step(mem.supervisor, inputs, cfg.delay_ticks)
    visited = (mem.visited or inside) and supervisor.mode is not Mode.LIFT_BUSY  # a new lift cycle: a new visit
    status = CellStatus(mode=supervisor.mode, permit=out.permit, robot_clear=out.robot_clear,
                        robot_hold=out.robot_hold, fault=out.fault, robot_inside=inside, clearance_m=c.robot_m,
                        lift_ready=ready, work_done=visited and not inside)
    return CellMemory(supervisor, visited, lift.x1_m), status

