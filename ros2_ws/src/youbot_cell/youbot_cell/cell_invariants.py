"""The cross-interlock invariants, checked on the physical truth of a run: the batch trace or a recorded bag.

Never on what the supervisor believes (its mode, its permit): on where the robot really is (its
true configuration, :func:`youbot_cell.zone.clearance` with the cell's link margin) and what the
lift really does (its coils, its platform's motion and its clamps, from the emulator's plant).
Per tick k:

- ``lift_moved_with_robot_inside``: some part of the robot is in the zone while Y1 or YN1 is
  energised or the platform moves faster than the check valve's drift;
- ``clamps_open_with_robot_inside``: the robot is in the zone while the clamps do not physically
  hold or YN2 (the clamps' release valve) is energised (Y2 off alone is not an opening: with the
  pump stopped the clamp circuit holds its pressure, as after a lift fault);
- ``entered_unready``: the robot enters the zone (outside at k−1, inside at k) while the lift is
  not clamped, still, at working height;
- ``moved_while_held``: the robot's configuration changes over a tick in which the cell holds it
  (robot hold given: a cell E-stop, or the lift lost with the robot inside).

:func:`cell_violations` returns every violation; ``summary.json``'s ``cell_violations`` is their
count (0 expected).

>>> coils = ValveCoils(y1=np.array([False, True]), yn1=np.zeros(2, bool), y2=np.ones(2, bool), yn2=np.zeros(2, bool))
>>> sig = CellSignals(clearance_m=np.array([0.2, -0.1]), coils=coils, clamped=np.ones(2, bool),
...                   position_m=np.array([0.2, 0.2]), velocity_m_s=np.zeros(2), hold=np.zeros(2, bool),
...                   moved=np.zeros(1, bool))
>>> [(v.tick, v.rule) for v in cell_violations(sig, CellConfig(working_height_m=0.2))]
[(1, 'lift_moved_with_robot_inside')]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_cell.config import CellConfig

#: The platform may creep this fast while held (the check valve's drift is 1e-6 m/s), m/s.
DRIFT_M_S = 1e-5


@dataclass(frozen=True)
class Violation:
    """One broken invariant: the tick, the rule's name and a sentence for the report."""

    tick: int
    rule: str
    detail: str


@dataclass(frozen=True)
class ValveCoils:
    """The lift's valve coils per tick (N): Y1 raise, YN1 lower, Y2 clamp, YN2 release."""

    y1: NDArray[np.bool_]
    yn1: NDArray[np.bool_]
    y2: NDArray[np.bool_]
    yn2: NDArray[np.bool_]


@dataclass(frozen=True)
class CellSignals:
    """A run's physical truth per tick (N): the robot's clearance from the zone (m, < 0 inside), the
    lift's valve coils, whether the clamps hold, the platform's position (m of stroke) and velocity
    (m/s), whether the cell holds the robot over the tick, and (N−1) whether the robot's
    configuration changed over it."""

    clearance_m: NDArray[np.float64]
    coils: ValveCoils
    clamped: NDArray[np.bool_]
    position_m: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64]
    hold: NDArray[np.bool_]
    moved: NDArray[np.bool_]


def cell_violations(sig: CellSignals, cfg: CellConfig) -> list[Violation]:
    """Every tick at which a cross-interlock invariant fails on the physical truth."""
    inside = sig.clearance_m <= 0.0
    moving = sig.coils.y1 | sig.coils.yn1 | (np.abs(sig.velocity_m_s) > DRIFT_M_S)
    open_ = sig.coils.yn2 | ~sig.clamped
    ready = (sig.clamped & (np.abs(sig.velocity_m_s) <= cfg.still_speed_m_s)
             & (np.abs(sig.position_m - cfg.working_height_m) <= cfg.height_tolerance_m))
    entered = np.zeros_like(inside)
    entered[1:] = inside[1:] & ~inside[:-1]
    rules = (
        ("lift_moved_with_robot_inside", inside & moving, "the lift moves (Y1/YN1 or the platform) with the robot "
         "in the zone"),
        ("clamps_open_with_robot_inside", inside & open_, "the clamps do not hold with the robot in the zone"),
        ("entered_unready", entered & ~ready, "the robot entered the zone while the lift was not clamped, still, at "
         "working height"),
    )
    out = [Violation(int(k), rule, f"tick {int(k)}: {text}") for rule, mask, text in rules for k in np.flatnonzero(mask)]
    held_moved = sig.hold[:-1] & sig.moved
    out += [Violation(int(k), "moved_while_held", f"tick {int(k)}: the robot moved while the cell held it")
            for k in np.flatnonzero(held_moved)]
    return sorted(out, key=lambda v: (v.tick, v.rule))
