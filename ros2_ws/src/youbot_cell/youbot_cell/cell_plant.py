"""The plant's tick in a workcell, as the plant node of a cell and the batch cell both run it.

Besides the robot's own tick (:class:`youbot_core.plant_session.PlantSession`), a cell's plant
holds the robot on the supervisor's robot hold whatever it is commanded (:meth:`CellPlant.hold`),
rests a released cube on the lift's platform and lets it ride the platform's motion
(:func:`platform_support`), ends the run once the reference has finished, the lift's sequence is
over and the robot is out of the zone (:func:`run_over`), and says why the run ended in its result
(:func:`cell_result`).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import NDArray

from youbot_cell.config import CellConfig
from youbot_core.model import CONTROLS_LEN
from youbot_core.plant_session import PlantSession
from youbot_cell.cell_step import CellStatus, LiftIO, LiftSample

#: The lift's signals before its first scan reaches the plant (realtime): at home, its sequence not over.
AT_HOME = LiftIO(LiftSample(0.0, False), wants_motion=False, sequence_over=False, platform_m=0.0)


def platform_support(cell: CellConfig, position_m: float) -> Callable[[float, float], float]:
    """The surface height under a floor point with the platform at ``position_m`` (m of stroke): the
    platform's top over the platform, else the floor.

    >>> support = platform_support(CellConfig(lift_xy=[1.5, 0.0], platform_height_at_home_m=0.05), 0.1)
    >>> round(support(1.5, 0.1), 6), support(0.0, 0.0)
    (0.15, 0.0)
    """
    top = cell.platform_height_m(position_m)

    def support(x: float, y: float) -> float:
        return top if cell.on_platform(x, y) else 0.0
    return support


def run_over(row: int, last_row: int, lift: LiftIO, given: CellStatus) -> bool:
    """The cell run is over at a tick: the reference has finished, the lift's sequence is over, and
    the robot was out of the zone at the previous tick."""
    return row >= last_row and lift.sequence_over and not given.robot_inside


def cell_result(result: dict, ended: str) -> dict:
    """The plant's result of a cell run (``/plant/result``, ``result.json``): the robot's, with why the run
    ended. A run the cell did not finish (``cell.max_run_s`` came first: the lift's sequence not over, or
    the robot still in the zone) is not a success, however well the cube was placed.

    >>> cell_result({"success": True}, "max_run_s"), cell_result({"success": True}, "done")
    ({'success': False, 'ended': 'max_run_s'}, {'success': True, 'ended': 'done'})
    """
    return {**result, "success": bool(result["success"]) and ended == "done", "ended": ended}


class CellPlant:
    """The plant hold and the platform, around a :class:`PlantSession`: what a cell adds to the plant's tick."""

    def __init__(self, session: PlantSession, cell: CellConfig) -> None:
        self.session, self.cell = session, cell

    def hold(self, given: CellStatus, lift: LiftIO, controls: NDArray[np.float64],
             gripper: float) -> tuple[NDArray[np.float64], float]:
        """Tick k's (controls, gripper) on the previous tick's ``given`` outputs and the lift's scan of t_k:
        zero speeds and the gripper as it is on robot hold, else the command. The cube rests on the
        platform where the scan left it (the session settles it there within its tick)."""
        self.session.support = platform_support(self.cell, lift.platform_m)
        if given.outputs.robot_hold:
            return np.zeros(CONTROLS_LEN), self.session.state.gripper
        return controls, gripper

    def result(self, ended: str, rejected_inputs: dict | None = None) -> dict:
        """The session's result with why the run ended, the cube settled on the platform as it is now."""
        self.session.support_moved()
        return cell_result(self.session.result(rejected_inputs=rejected_inputs), ended)
