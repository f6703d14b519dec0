"""The supervisor's inputs from measured signals: the robot inside the zone (base or arm), the lift ready."""

from __future__ import annotations

import numpy as np
import pytest

from youbot_core.declared_params import ConfigError, from_mapping
from youbot_core.errors import InputError
from youbot_cell.config import CellConfig
from youbot_cell.cell_inputs import LiftReading, cell_inputs, lift_ready, lift_zone, robot_outline
from youbot_cell.supervisor import CellState, Mode, step
from youbot_cell.zone import clearance

WORK = 0.40  # the lift's working height (cell.working_height_m), m of stroke
CFG = CellConfig(lift_xy=(1.5, 0.0), zone_radius_m=0.45, link_margin_m=0.05, working_height_m=WORK)
AT_WORK = LiftReading(x1_m=WORK, x1_rate_m_s=0.0, b2=True)


def robot_at(x: float, thetas=(0.0, 0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    """The robot at (x, 0) facing +x (toward the lift), arm joints ``thetas``, wheels at 0."""
    return np.concatenate([[0.0, x, 0.0], thetas, np.zeros(4)])


def test_far_away_the_robot_is_outside_and_driving_in_it_is_inside() -> None:
    assert not cell_inputs(CFG, robot_at(0.0), AT_WORK).robot_inside
    assert cell_inputs(CFG, robot_at(1.5 - 0.29 - 0.45 + 0.01), AT_WORK).robot_inside  # the bumper over the wall


def test_the_arm_reaching_in_counts_while_the_base_is_outside() -> None:
    x = 1.5 - 0.29 - 0.45 - 0.02  # the base's front 2 cm short of the wall
    folded, reaching = robot_at(x), robot_at(x, (0.0, -0.8, 0.0, 0.0, 0.0))  # θ2 = −0.8: leans forward
    c_folded, c_reaching = clearance(folded, lift_zone(CFG), robot_outline(CFG)), clearance(reaching, lift_zone(CFG), robot_outline(CFG))
    assert c_folded.base_m > 0 and c_reaching.base_m > 0
    assert not cell_inputs(CFG, folded, AT_WORK).robot_inside
    assert c_reaching.arm_m < 0 and cell_inputs(CFG, reaching, AT_WORK).robot_inside


@pytest.mark.parametrize("reading, why", [
    (LiftReading(WORK, 0.0, b2=False), "B2 open: the clamps are not confirmed"),
    (LiftReading(WORK - 0.01, 0.0, b2=True), "X1 1 cm below working height"),
    (LiftReading(WORK, 0.01, b2=True), "X1 moving at 10 mm/s"),
    (LiftReading(WORK, 0.0, b2=True, fault=True), "a latched lift fault"),
    (LiftReading(WORK, 0.0, b2=True, estop=True), "the lift's E-stop"),
])
def test_the_lift_is_ready_only_clamped_still_at_working_height_without_fault_or_estop(reading, why) -> None:
    assert lift_ready(CFG, AT_WORK)
    assert not lift_ready(CFG, reading), why


def test_the_lifts_estop_is_the_cells() -> None:
    assert cell_inputs(CFG, robot_at(0.0), LiftReading(WORK, 0.0, True, estop=True)).estop


def test_bad_parameters_and_readings_are_refused_by_name() -> None:
    with pytest.raises(ConfigError, match="zone_radius_m"):
        from_mapping(CellConfig, {"zone_radius_m": -1.0})
    with pytest.raises(InputError, match="cell.lift_xy"):
        CellConfig(lift_xy=(1.0, float("nan")))
    with pytest.raises(InputError, match="finite X1"):
        LiftReading(float("inf"), 0.0, True)


def test_a_robot_driving_to_the_platform_is_permitted_once_the_lift_is_locked_at_work() -> None:
    """The measured layer and the supervisor together: the robot waits outside while the lift rises."""
    s, modes = CellState(), []
    for tick in range(12):
        x1 = min(WORK, 0.1 * tick)  # rising 0.1 m per tick, at work from tick 4
        lift = LiftReading(x1, 0.0 if tick >= 5 else 0.1, b2=True)
        robot = robot_at(0.0 if tick < 9 else 1.0)  # the robot drives in at tick 9
        s, out = step(s, cell_inputs(CFG, robot, lift), CFG.delay_ticks)
        modes.append(s.mode)
    assert modes[:2] == [Mode.RETREAT, Mode.LIFT_BUSY]
    assert Mode.PERMIT in modes[5:9] and modes[-1] is Mode.ROBOT_IN
