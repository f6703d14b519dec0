"""The README's fault table: one test per row (its scenario detects the fault with the named monitor, reaches the
safe stop it names, in the time it states), and the README carries exactly the generated table."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

import lift_hydraulics
from lift_hydraulics import fault_table
from lift_hydraulics.fault_table import ROWS, FaultRow, measure
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams

README = Path(lift_hydraulics.__file__).parents[1] / "README.md"
P = LiftParams()

#: The longest time to detect the design allows for each row, from the parameters.
LONGEST_S: dict[str, float] = {
    "supply_pressure_loss": P.scan_dt_s + 1e-9,  # B1 reads the scan the supply was lost in
    "power_loss": 0.0,
    "b2_chatter": 0.011,
    "b2_stuck_open": P.clamps.extend_s + P.clamp_build_s + P.clamp_discrepancy_s + 0.05,
    "b2_stuck_closed": 0.0,
    "b2_stuck_closed_while_clamping": 0.0,
    "b2_stuck_closed_at_contact": P.release_s,
    "a1_stuck_closed": 0.05 + P.home_discrepancy_s,
    "a1_stuck_closed_x1_frozen": P.stall_time_s - 0.4 + 0.011,  # the first raise ran 0.4 s unmeasured
    "a1_stuck_open": 0.102 / P.main.retract_speed_m_s + P.home_discrepancy_s + 0.05,
    "x1_frozen": P.stall_time_s + 0.011,
    "p2_frozen": P.clamps.extend_s + P.clamp_build_s + P.clamp_discrepancy_s + 0.05,
    "overload": P.stall_time_s + 0.011,
    "stall_mid_stroke": P.stall_time_s + 0.011,
    # the fed sag from 3.5 to 3.35 MPa (towards 1.75 MPa, tau = 5 s) plus the feed time
    "clamp_leak": P.clamp_leak_tau_s * __import__("math").log(1.75 / 1.60) + P.clamp_feed_time_s + 0.011,
    "clamp_leak_partial": P.clamp_leak_tau_s * __import__("math").log(0.35 / 0.20) + P.clamp_feed_time_s + 0.011,
    "y2_coil_open": 2.0 * (P.clamps.extend_s + P.clamp_build_s + P.b2_on_delay_s) + 0.011,
}


@functools.lru_cache(maxsize=None)
def measured(row: FaultRow) -> fault_table.Measured:
    return measure(row)


def test_every_fault_kind_has_a_row_and_every_row_an_expectation() -> None:
    assert {row.fault for row in ROWS} == set(Fault)
    assert {row.scenario for row in ROWS} == set(LONGEST_S)


@pytest.mark.parametrize("row", ROWS, ids=[r.scenario for r in ROWS])
def test_fault_table_row(row: FaultRow) -> None:
    m = measured(row)
    monitor, longest_s = row.monitor, LONGEST_S[row.scenario]
    r = m.record
    if r.state == "FAULT_HOLD":  # a clamp-pressure fault found with the load up while fed: the feed is kept
        assert r.y2 and r.pump and not (r.y1 or r.yn1 or r.yn2), "the holding fault feeds the clamps, nothing else"
        assert r.position_m > P.a1_made_below_m and row.fault is Fault.CLAMP_LEAK
    else:
        assert not (r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump), "the safe stop drives nothing"
    assert r.position_m <= P.release_safe_height_m or r.clamped, "above home the clamps hold"
    assert 0.0 <= m.time_to_detect_s <= longest_s
    if monitor is None:
        assert r.state == "POWER_OFF"
    else:
        assert r.state in ("FAULT", "FAULT_HOLD")
        scenario_monitor = r.monitor
        assert scenario_monitor == monitor.value


REGENERATE = ("regenerate with (in the package's directory): lift-verify detection --part 1/2 --json "
              "results/detection_1of2.json; the same with 2/2; lift-verify table --detection results/detection_*.json")


def _detection_rows() -> list[dict]:
    import json

    return [row for path in sorted((README.parent / "results").glob("detection_*.json"))
            for row in json.loads(path.read_text())]


def test_readme_fault_table_is_the_measured_table() -> None:
    text = README.read_text()
    table = fault_table.markdown([measured(row) for row in ROWS], detection=_detection_rows())
    assert table in text, REGENERATE


def test_the_recorded_worst_times_to_detect_are_current_and_within_their_bounds() -> None:
    """results/detection_*.json were measured by the shipped code, on every configuration of the sweep (each swept
    parameter at each end of its range), every measured fault in every phase; no demand stood unreported longer
    than its bound (rule 9 would have failed the run); one run is measured again here and matches. A sweep stopped
    part-way keeps whole configurations, and the line under the README's table names the ones not measured."""
    from lift_hydraulics import detection_sweep
    from lift_hydraulics.sequence import Phase

    rows = _detection_rows()
    assert {row["code"] for row in rows} == {detection_sweep.fingerprint()}, \
        REGENERATE
    configs = detection_sweep.configurations()
    runs = {(row["config"], row["fault"], row["phase"]) for row in rows}
    recorded = {row["config"] for row in rows}  # each configuration measured is measured whole
    assert "defaults" in recorded and recorded <= set(configs)
    assert runs == {(c, f.value, phase.value) for c in recorded for f in detection_sweep.MEASURED
                    for phase, _ in detection_sweep.PHASES}
    assert len(runs) == len(rows)
    # the README says over which configurations (the generated line under the table)
    assert fault_table.coverage_text(rows).startswith(f"The last column is measured over {len(recorded)} of the "
                                                      f"sweep's {len(configs)} configurations")
    assert all(row["worst_s"] <= row["bound_s"] + 1e-9 for row in rows)
    again = detection_sweep.row_of(detection_sweep.drive(configs["defaults"], Fault.B2_STUCK_OPEN, Phase.CLAMP, 0.5,
                                                         "defaults"))
    recorded = next(r for r in rows if (r["config"], r["fault"], r["phase"]) == ("defaults", "b2_stuck_open", "clamp"))
    assert again == recorded
    worst = fault_table.detection_sweep_worst(rows)
    assert set(worst) == {f.value for f in detection_sweep.MEASURED}
