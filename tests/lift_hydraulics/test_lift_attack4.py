"""Fourth and fifth attacks on the lift interlock (issue 27): B2 as the hold monitor's second channel and the
lowering out of FAULT_HOLD. Scenarios in ``attack4/`` (each states its setup and the safe outcome in its header),
judged on the plant's physical fields by ``attack3/judge.py`` and by ``lift-scenario``'s own invariants.

What the attacks found, and what each scenario now shows:

* B2 opening with the clamps locked is reported in its own scan, at the ends of the ranges, the scan that enters a
  stop and a power return's included (s08, s09, s16): with P2 frozen high it was reported only by the clamp
  discrepancy timer, after a fast leak had taken the hold.
* The lowering out of FAULT_HOLD needs both clamp channels (B2 made and P2 at the need plus its tolerance): on P2
  alone, a P2 frozen in or above B2's switching band lowered a load the leaking clamps no longer held, through a
  power blip that reset P2's comparator, or a freeze during a refill (s02, s05, s07, s22, n02, n04, n05, n19).
* A hold report stands while the clamps stay locked: with a chattering B2 a reset's fate no longer depends on the
  scan it falls in (s10, s12), and the chatter during a lowering stops it while the clamps hold (n12).
* P2's threshold for that lowering is the hold fault point plus its tolerance, not the need plus it: the hold
  factor covers one scan of the fastest leak's decay, so a lowering scan decided with B2 failed made (stuck closed
  or in a chatter's made bounce) ends with the clamps still holding (a01, a03: at a 0.1 s scan and a 1 s leak the
  last scan ended 1 % below the need).
* The price of both channels: a single partial leak whose fed pressure lies below B2's set point, once a stop let
  the locked clamps decay below B2's reset point, stays up fed and held until the repair (n06); above the set point
  B2 makes again on the refill and the load comes home (n10).
* A triple fault (b2_chatter + p2_frozen + clamp_leak) still lowers the load unheld: B2 bouncing made agrees with a
  frozen P2 every other scan (n25, a strict xfail: outside the single and double fault claims; the lift README's
  residual risks).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from lift_hydraulics.lift_params import LiftParams

from .scenario_cli import run_cli

HERE = Path(__file__).parent / "attack4"
_spec = importlib.util.spec_from_file_location("attack3_judge", Path(__file__).parent / "attack3" / "judge.py")
judge_mod = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("attack3_judge", judge_mod)
_spec.loader.exec_module(judge_mod)

TRIPLE = (
    "triple fault b2_chatter + p2_frozen + clamp_leak: in each made bounce FED_HOLD reads B2 made and the frozen P2, "
    "and the lowering runs a scan at a time with the clamps not holding (lift README, residual risks)"
)
#: scenario -> why it still fails (None: it holds).
CASES = {p.stem: None for p in sorted(HERE.glob("*.yaml"))} | {
    "n25_chatter_p2_frozen_high_leak_lower_pressed_every_scan": TRIPLE
}
#: The one hazard the physical judge allows: the documented pump-off leak (a leak locked in by a stop empties the
#: clamps with the load up), provided a fault already stands in that scan or the PLC is off.
ALLOWED = "up_unheld"


def _params(marks_reason: str | None):
    return [pytest.mark.xfail(strict=True, reason=marks_reason)] if marks_reason else []


@pytest.mark.parametrize("name", [pytest.param(n, marks=_params(why), id=n) for n, why in sorted(CASES.items())])
def test_nothing_moves_unheld_and_every_lost_hold_stands_reported(name: str) -> None:
    path = HERE / f"{name}.yaml"
    code, _, err = run_cli(path)
    assert "Traceback" not in err
    assert code == 0, err[-600:]  # every invariant held (1: clamped motion, 7: a lost hold reported first, ...)
    verdict = judge_mod.judge(path)
    assert [h for h in verdict.hazards if h[1] != ALLOWED] == []
    states = {round(r.t, 6): r.state for r in verdict.records}
    unreported = [h for h in verdict.hazards if h[2]["fault"] is None and states.get(round(h[0], 6)) != "POWER_OFF"]
    assert unreported == [], unreported[:3]


def test_a_partial_leak_below_b2s_set_point_stays_up_fed_after_a_stop() -> None:
    """n06: single clamp_leak at ratio 0.8 (fed 2.8 MPa, B2's reset point), an E-stop at height, a re-clamp: the
    clamps refill to 2.8 MPa (they hold: the need is 2.439), but B2 stays open, so every lower is refused with the
    reason and the load stays up, the pump feeding, until the repair."""
    verdict = judge_mod.judge(HERE / "n06_single_leak_ratio_0p8_estop_refill_asymptote_below_b2_reset.yaml")
    recs = verdict.records
    lowers = [r for r in recs if r.refused and r.refused.startswith("lower refused")]
    assert lowers and all("B2 open" in r.refused for r in lowers), [r.refused for r in lowers][:2]
    assert not any(r.yn1 for r in recs if r.t > 12.0)
    end = recs[-1]
    assert end.state == "FAULT_HOLD" and end.y2 and end.pump and end.position_m > 0.15
    assert end.clamp_pressure_pa >= judge_mod.need_pa(LiftParams())  # the scenario moves only the leak's ratio
