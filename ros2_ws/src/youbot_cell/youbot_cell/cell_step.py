"""One tick of the cell supervisor from the two machines' measurements: what ``cell_node`` and the batch cell run.

:func:`cell_tick` turns one tick's measurements into the supervisor's inputs
(:func:`youbot_cell.cell_inputs.cell_inputs`: the robot's measured configuration, the lift's X1,
its rate from the previous sample, B2, fault and E-stop), steps the declared table
(:func:`youbot_cell.supervisor.step`), and adds what the lift's sequence needs: ``work_done``, the
robot has placed its load in the zone (its gripper opened there) and is out again. A visit without a
place is no work done: a pick close to the lift may take the robot into the zone and out again
before it carries the cube there. The result, :class:`CellStatus`, is what every
consumer reads one tick late: the trajectory (permit: the gate), the controller (the zone guard),
the plant (robot hold) and the lift (robot clear, work done).

>>> from youbot_cell.config import CellConfig
>>> cfg = CellConfig(lift_xy=[1.5, 0.0], working_height_m=0.2)
>>> mem, status = CellMemory(), None
>>> for x1 in (0.0, 0.1, 0.2, 0.2, 0.2, 0.2):
...     mem, status = cell_tick(mem, cfg, np.zeros(12), LiftSample(x1, b2=True), 0.01, gripper=0.0)
>>> status.mode.value, status.outputs.permit, status.outputs.robot_clear
('permit', True, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from youbot_cell.config import CellConfig
from youbot_core.errors import InputError
from youbot_ros.topics import CELL_STATUS_FIELDS, LIFT_CELL_IO_FIELDS
from youbot_cell.cell_inputs import LiftReading, lift_ready, lift_zone, robot_outline
from youbot_cell.supervisor import OUTPUTS, CellInputs, CellState, Mode, Outputs, step
from youbot_cell.zone import clearance


@dataclass(frozen=True)
class LiftSample:
    """The lift's signals at one scan, as it publishes them: X1 (m from home), B2, whether a safety
    function has stopped it (a latched fault, E-stop or power return), and its E-stop input pressed."""

    x1_m: float
    b2: bool
    fault: bool = False
    estop: bool = False


@dataclass(frozen=True)
class LiftIO:
    """One scan's ``lift/cell_io`` (:data:`youbot_ros.topics.LIFT_CELL_IO_FIELDS`): the sample, the
    lift's motion request, whether its sequence is over, the platform's position after the scan (m)."""

    sample: LiftSample
    wants_motion: bool
    sequence_over: bool
    platform_m: float

    @classmethod
    def from_values(cls, values: Sequence[float]) -> "LiftIO":
        """From the message's values; InputError on a wrong length or a non-finite position.

        >>> LiftIO.from_values([0.2, 1, 0, 0, 1, 0, 0.2]).sample
        LiftSample(x1_m=0.2, b2=True, fault=False, estop=False)
        """
        if len(values) != len(LIFT_CELL_IO_FIELDS) or not all(math.isfinite(v) for v in values):
            raise InputError(f"lift/cell_io carries the {len(LIFT_CELL_IO_FIELDS)} finite values "
                             f"{', '.join(LIFT_CELL_IO_FIELDS)}, got {list(values)!r}")
        x1, b2, fault, estop, wants, over, platform = values
        return cls(LiftSample(float(x1), bool(b2), bool(fault), bool(estop)), bool(wants), bool(over), float(platform))


@dataclass(frozen=True)
class CellStatus:
    """The supervisor's mode at one tick, and the measurements it came from; what the mode gives (permit,
    robot clear, robot hold, fault) is the table's :data:`~youbot_cell.supervisor.OUTPUTS` row, :attr:`outputs`."""

    mode: Mode
    robot_inside: bool
    clearance_m: float
    lift_ready: bool
    work_done: bool
    estop: bool  #: the cell E-stop is pressed (the lift takes it as its own)
    reset: bool  #: the operator's reset this tick (the lift resets on it too)

    @property
    def outputs(self) -> Outputs:
        """What the mode gives, from the declared table (one source: a status cannot disagree with its mode)."""
        return OUTPUTS[self.mode]

    def values(self) -> list[float]:
        """The fields of :data:`youbot_ros.topics.CELL_STATUS_FIELDS`, as ``cell/status`` carries them (the
        mode's outputs too, for a reader without the table)."""
        named = {**vars(self.outputs), **vars(self), "mode": MODES.index(self.mode)}
        return [float(named[name]) for name in CELL_STATUS_FIELDS]

    @classmethod
    def from_values(cls, values: Sequence[float]) -> "CellStatus":
        """The inverse of :meth:`values`; InputError on a wrong length, an unknown mode, or outputs that are
        not the mode's.

        >>> from dataclasses import replace
        >>> s = replace(NOTHING_GIVEN, mode=Mode.PERMIT, clearance_m=0.25)
        >>> CellStatus.from_values(s.values()) == s, s.outputs.permit
        (True, True)
        """
        if len(values) != len(CELL_STATUS_FIELDS):
            raise InputError(f"a cell status has the {len(CELL_STATUS_FIELDS)} values {', '.join(CELL_STATUS_FIELDS)}, "
                             f"got {len(values)}")
        named = dict(zip(CELL_STATUS_FIELDS, values))
        mode = named.pop("mode")
        if mode not in range(len(MODES)):
            raise InputError(f"a cell status's mode must be an index 0..{len(MODES) - 1}, got {mode!r}")
        status = cls(mode=MODES[int(mode)], clearance_m=float(named.pop("clearance_m")),
                     **{k: bool(named.pop(k)) for k in ("robot_inside", "lift_ready", "work_done", "estop", "reset")})
        given = {k: bool(v) for k, v in named.items()}
        if given != {k: getattr(status.outputs, k) for k in given}:
            raise InputError(f"a cell status in mode {status.mode.value!r} gives {vars(status.outputs)}, got {given}")
        return status


#: The supervisor's modes in the order ``cell/status`` numbers them.
MODES: tuple[Mode, ...] = tuple(Mode)

#: What the consumers act on before the cell's first tick: nothing is given.
NOTHING_GIVEN = CellStatus(mode=Mode.RETREAT, robot_inside=False, clearance_m=0.0, lift_ready=False, work_done=False,
                           estop=False, reset=False)


#: The measured gripper (0 open, 1 closed) is open below this, closed at or above it.
GRIPPER_CLOSED = 0.5


@dataclass(frozen=True)
class CellMemory:
    """The cell's state between ticks: the supervisor's, whether the robot has placed its load in the zone
    since the lift was last ready for it (its gripper opened while it was inside), the gripper as last
    measured, and the previous X1 sample (for its rate)."""

    supervisor: CellState = field(default_factory=CellState)
    placed: bool = False
    gripper_prev: float | None = None
    x1_prev_m: float | None = None


def cell_tick(mem: CellMemory, cfg: CellConfig, robot_config: NDArray[np.float64], lift: LiftSample, dt: float, *,
              gripper: float, wants_motion: bool = False, estop: bool = False,
              reset: bool = False) -> tuple[CellMemory, CellStatus]:
    """One tick: the measured inputs, the table's step, ``work_done``. ``dt``: the tick (s); ``gripper``:
    the robot's measured gripper (0 open, 1 closed)."""
    rate = 0.0 if mem.x1_prev_m is None else (lift.x1_m - mem.x1_prev_m) / dt
    reading = LiftReading(lift.x1_m, rate, lift.b2, lift.fault, lift.estop)
    c = clearance(robot_config, lift_zone(cfg), robot_outline(cfg))
    inside = not c.outside
    ready = lift_ready(cfg, reading)
    inputs = CellInputs(lift_ready=ready, robot_inside=inside, lift_wants_motion=wants_motion,
                        estop=estop or lift.estop, reset=reset)
    supervisor, _ = step(mem.supervisor, inputs, cfg.delay_ticks)
    opened = mem.gripper_prev is not None and mem.gripper_prev >= GRIPPER_CLOSED > gripper
    placed = (mem.placed or (inside and opened)) and supervisor.mode is not Mode.LIFT_BUSY  # a new lift cycle
    status = CellStatus(mode=supervisor.mode, robot_inside=inside, clearance_m=c.robot_m, lift_ready=ready,
                        work_done=placed and not inside, estop=estop, reset=reset)
    return CellMemory(supervisor, placed, float(gripper), lift.x1_m), status

