"""Third attack on the lift interlock (branch attack-27d): 24 scenarios in ``attack3/``, each judged on the
plant's physical fields only (``attack3/judge.py``: position, clamp travel and pressure against the load's need
m g / (mu A n), the coils and the pump, the E-stop, power and supply inputs of the scenario), plus the exit code
of ``lift-scenario`` on it. A physical hazard found is a strict xfail naming its mechanism."""

from __future__ import annotations

import functools
import importlib.util
import sys
from pathlib import Path

import pytest

from .scenario_cli import run_cli

HERE = Path(__file__).parent / "attack3"
CONFIG = Path(__file__).resolve().parents[2] / "ros2_ws" / "src" / "youbot_core" / "youbot_core" / "config"

_spec = importlib.util.spec_from_file_location("attack3_judge", HERE / "judge.py")
judge_mod = importlib.util.module_from_spec(_spec)
sys.modules["attack3_judge"] = judge_mod
_spec.loader.exec_module(judge_mod)

PARAMS_FILE = {
    "a19_default_params_file_estop_power_at_height": CONFIG / "default.yaml",
    "a20_cell_params_file_estop_power_at_height": CONFIG / "cell.yaml",
}

PUMP_OFF_LEAK = (
    "documented residual risk (README 'A seal leak at height loses the hold whenever the pump is off'): a leak "
    "locked in with the pump off (HELD, E-stop, power loss, lost supply or a dead Y2 coil) empties the clamps with "
    "the load up; the hold monitor reports it before the hold goes"
)

#: issue 27, found by this attack: with P2 frozen high the hold monitor read only P2, and B2's opening (2.8 MPa) was
#: reported only by the clamp discrepancy timer, after the locked leak (time constant 1 s) had taken the clamps below
#: the 2.439 MPa the load needs (1 s x ln(2.8/2.439) = 0.138 s). B2 opening with the clamps locked is now the hold
#: monitor's second channel: the fault stands at that scan, before the hold goes.
P2_BLIND = "double fault p2_frozen + clamp_leak, leak time constant 1 s: B2 opens and reports; " + PUMP_OFF_LEAK

#: scenario -> the reason its physical judgement fails (None: holds).
PHYSICAL = {
    "a01_p2_frozen_leak_held_fast": P2_BLIND,
    "a02_p2_frozen_leak_held_defaults": "double fault p2_frozen + clamp_leak in HELD: " + PUMP_OFF_LEAK,
    "a03_leak_begins_in_held_at_height": "single fault clamp_leak in HELD, defaults: "
    + PUMP_OFF_LEAK
    + "; the ratio 0.5 fed pressure (1.75 MPa) cannot restore the hold, so the load stays up unheld",
    "a04_supply_loss_in_fault_hold": "clamp_leak + lost supply in FAULT_HOLD: " + PUMP_OFF_LEAK,
    "a05_y2_coil_open_then_leak_at_height": "double fault y2_coil_open + clamp_leak: FAULT_HOLD's kept feed feeds "
    "nothing through a dead coil; " + PUMP_OFF_LEAK + "; the load stays up unheld, the pump running",
    "a06_y2_coil_open_at_height_lower_release": None,
    "a07_estop_mid_release_reset_raise": None,
    "a08_b2_closed_p2_frozen_made_after_release_power_cycle": None,
    "a09_b2_closed_p2_frozen_made_estop_mid_release": None,
    "a10_p2_frozen_leak_held_fast_leak_only": P2_BLIND,
    "a11_p2_frozen_fed_leak_estop_while_raising": "E-stop at height, " + P2_BLIND,
    "a12_b2_stuck_closed_leak_held": "double fault b2_stuck_closed + clamp_leak (1 s) in HELD: " + PUMP_OFF_LEAK,
    "a13_coarse_scan_fastest_leak_held": "single clamp_leak, 0.1 s scan, 1 s leak, hold factor 1.106, HELD: "
    + PUMP_OFF_LEAK,
    "a14_x1_frozen_lowering_near_home": None,
    "a15_a1_stuck_closed_at_height_lowering": None,
    "a16_overload_at_height_lowered_home": None,
    "a17_raise_held_through_power_blip": None,
    "a18_supply_loss_at_contact_then_raise": None,
    "a19_default_params_file_estop_power_at_height": None,
    "a20_cell_params_file_estop_power_at_height": None,
    "a21_heavy_clamps_range_ends_leak_estop": "clamp_leak at 16 clamps / 10 MPa / 2000 kg / 1 s leak, E-stop in "
    "FAULT_HOLD: " + PUMP_OFF_LEAK,
    "a22_slow_line_overload_at_home_release": None,
    "a23_fault_hold_button_mash": "clamp_leak, E-stop pressed with lower in FAULT_LOWERING: " + PUMP_OFF_LEAK,
    "a24_coarse_scan_estop_pulse_power_in_fault_lowering": "clamp_leak, power loss in FAULT_LOWERING (0.1 s "
    "scans): " + PUMP_OFF_LEAK,
}
def _cases(table):
    out = []
    for name, why in sorted(table.items()):
        marks = [pytest.mark.xfail(strict=True, reason=why)] if why else []
        out.append(pytest.param(name, marks=marks, id=name))
    return out


@functools.cache
def _verdict(name: str):
    """The judge's verdict on one scenario, once per session (two tests read it)."""
    return judge_mod.judge(HERE / f"{name}.yaml", PARAMS_FILE.get(name))


def test_every_scenario_is_listed() -> None:
    assert sorted(p.stem for p in HERE.glob("*.yaml")) == sorted(PHYSICAL)


@pytest.mark.parametrize("name", _cases(PHYSICAL))
def test_physical_judgement(name: str) -> None:
    verdict = _verdict(name)
    assert verdict.hazards == [], verdict.hazards[:3]


@pytest.mark.parametrize("name", _cases(dict.fromkeys(PHYSICAL)))
def test_a_lost_hold_at_height_was_reported_first(name: str) -> None:
    """Wherever the hold goes with the load up, a fault stands in the record at the scan it goes (invariant 7)."""
    verdict = _verdict(name)
    unreported = [h for h in verdict.hazards if h[1] == "up_unheld" and h[2]["fault"] is None]
    assert unreported == [], unreported[:3]


@pytest.mark.parametrize("name", sorted(PHYSICAL))
def test_lift_scenario_exit_code(name: str) -> None:
    """``lift-scenario`` (in this process, as its console script calls it) holds every invariant on each: the hold
    lost in a pump-off leak is reported first (invariant 7), and nothing moves unheld (invariant 1)."""
    extra = ["--params-file", str(PARAMS_FILE[name])] if name in PARAMS_FILE else []
    code, _, err = run_cli(HERE / f"{name}.yaml", *extra)
    assert "Traceback" not in err
    assert code == 0, err[-400:]
