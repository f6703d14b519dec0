"""The design's figures, recomputed from the formulas; each difference from the design's text is recorded."""

from __future__ import annotations

import math

import pytest

from lift_hydraulics import design


def test_main_bore_rounds_up_to_standard_100_mm() -> None:
    # sqrt(4 * 23e3 / (pi * (4e6 - 0.4e6/1.33) * 0.93)) = sqrt(0.008512) = 0.0923 m
    bore = design.bore_diameter(23e3, 4e6, 0.4e6, 1.33, 0.93)
    assert bore == pytest.approx(0.092, abs=5e-4)
    assert design.next_standard_bore(bore) == 0.100


def test_rod_is_50_mm() -> None:
    assert design.rod_diameter(0.100, 1.33) == pytest.approx(0.050, abs=5e-4)


def test_flow_at_3_m_per_min_and_pipe_bore() -> None:
    # pi/4 * 0.1^2 * 0.05 = 3.927e-4 m^3/s; sqrt(4 * 3.927e-4 / (pi * 5)) = 0.0100 m
    q = design.flow_rate(design.piston_area(0.100), 3.0 / 60.0)
    assert q == pytest.approx(3.9e-4, rel=0.01)
    assert design.pipe_bore(q, 5.0) == pytest.approx(0.010, rel=0.01)


def test_clamp_bore_and_the_design_value_difference() -> None:
    # With the 0.4 MPa back pressure the formula gives 23.1 mm; the design's 22 mm is what
    # it gives without back pressure. The design built 20/10 mm clamps.
    with_back = design.bore_diameter(1.25e3, 3.5e6, 0.4e6, 1.33, 0.93)
    without_back = design.bore_diameter(1.25e3, 3.5e6, 0.0, 1.33, 0.93)
    assert with_back == pytest.approx(0.0231, abs=1e-4)
    assert without_back == pytest.approx(0.022, abs=2e-4)
    assert design.rod_diameter(0.020, 1.33) == pytest.approx(0.010, abs=1e-4)


def test_built_clamp_pushes_less_than_its_design_force() -> None:
    # 0.93 * (3.5e6 * 3.1416e-4 - 0.4e6 * 2.3562e-4) = 935 N < 1250 N
    assert design.cylinder_force(3.5e6, 0.4e6, 0.020, 0.010, 0.93) == pytest.approx(935, abs=1)


def test_wall_thickness_is_0_71_mm_not_the_designs_0_8_mm() -> None:
    # 4.5e6 * 0.1 / (2 * 315e6) = 0.714 mm; the design writes 0.8 mm (difference 0.086 mm).
    s = design.wall_thickness(4.5e6, 0.100, 315e6)
    assert s == pytest.approx(0.714e-3, abs=1e-6)
    design_written = 0.8e-3
    assert design_written - s == pytest.approx(0.086e-3, abs=1e-6)
    assert 4e-3 > design_written > s  # the 108x4 tube covers both


def test_thread_stresses_and_safety_factor() -> None:
    # The design's tau = 3.7 MPa comes from rounding 0.2 * 0.1056^3 to 0.00024; exactly it is 3.80 MPa,
    # so the equivalent is 7.67 MPa (design 7.5) and the safety factor 41 (design 42): still >> 2.5.
    sigma = design.thread_tensile_stress(23e3, 0.108, 0.002, 3.0, 2)
    tau = design.thread_shear_stress(23e3, 0.108, 0.002, 3.0, 0.12)
    assert sigma == pytest.approx(3.9e6, rel=0.015)
    assert tau == pytest.approx(3.80e6, rel=0.005)
    assert design.equivalent_stress(3.9e6, 3.7e6) == pytest.approx(7.5e6, rel=0.005)  # design's inputs
    assert design.equivalent_stress(sigma, tau) == pytest.approx(7.67e6, rel=0.005)
    assert design.safety_factor(315e6, 7.5e6) == pytest.approx(42, abs=0.5)
    assert design.safety_factor(315e6, design.equivalent_stress(sigma, tau)) == pytest.approx(41.1, abs=0.1)


@pytest.mark.parametrize(
    ("force", "cut_mpa", "crush_mpa"),
    [
        (design.cover_force_blind(0.100, 4.5e6), 20.83, 42.65),
        (design.cover_force_rod(0.100, 0.050, 4.5e6), 15.63, 31.99),
    ],
    ids=["blind", "rod"],
)
def test_semi_ring_cut_and_crush_stresses(force: float, cut_mpa: float, crush_mpa: float) -> None:
    assert force / design.semi_ring_cut_area(0.108, 0.005) / 1e6 == pytest.approx(cut_mpa, abs=0.01)
    assert force / design.semi_ring_crush_area(0.108, 0.005) / 1e6 == pytest.approx(crush_mpa, abs=0.01)


def test_stepper_motor_figures() -> None:
    assert design.stepper_max_speed(24.0, 0.573e-3, 2.32, 4000) == pytest.approx(2.26, abs=0.005)
    assert design.stepper_step_time(24.0, 0.573e-3, 2.32) == pytest.approx(0.11e-3, abs=0.005e-3)
    assert design.stepper_power(24.0, 2.32) == pytest.approx(55.7, abs=0.05)


def test_built_main_cylinder_pushes_about_29_kN() -> None:
    # 0.93 * 4e6 * 7.854e-3 = 29.2 kN with a free return; 27.0 kN against 0.4 MPa back pressure.
    assert design.cylinder_force(4e6, 0.0, 0.100, 0.050, 0.93) == pytest.approx(29.2e3, rel=0.005)
    assert design.cylinder_force(4e6, 0.4e6, 0.100, 0.050, 0.93) == pytest.approx(27.0e3, rel=0.005)


def test_no_standard_bore_above_the_table() -> None:
    with pytest.raises(ValueError, match="above the largest standard bore"):
        design.next_standard_bore(0.5)


def test_stall_load_push_and_pull_force_at_the_relief() -> None:
    # push 0.93 (4.5e6 * 7.854e-3 - 0.4e6 * 5.8905e-3) = 30678 N, i.e. 3128 kg; pull 0.93 * 4.5e6 * 5.8905e-3 = 24652 N
    assert design.cylinder_force(4.5e6, 0.4e6, 0.1, 0.05, 0.93) == pytest.approx(30678, abs=1)
    assert design.stall_load(4.5e6, 0.4e6, 0.1, 0.05, 0.93) == pytest.approx(30678 / 9.80665, rel=1e-4)
    assert design.pull_force(4.5e6, 0.1, 0.05, 0.93) == pytest.approx(24652, abs=1)


def test_counterbalance_pilot_pressure_balances_the_valve() -> None:
    # at the pilot pressure p2 the valve is just open: p_load + R p2 = p_set, with p_load = (m g + p2 A2) / A1
    p2 = design.counterbalance_pilot_pressure(7e6, 3.0, 250.0, 0.1, 0.05)
    p_load = (250.0 * design.GRAVITY_M_S2 + p2 * design.annulus_area(0.1, 0.05)) / design.piston_area(0.1)
    assert p_load + 3.0 * p2 == pytest.approx(7e6)
    assert design.counterbalance_pilot_pressure(7e6, 3.0, 1e6, 0.1, 0.05) == 0.0  # the load alone would open it


def test_clamp_force_and_its_inverse() -> None:
    # mu p A n = 0.8 * 3.5e6 * pi * 0.01^2 * 4 = 3518.6 N; the inverse gives back the pressure
    assert design.clamp_force(3.5e6, 0.02, 4, 0.8) == pytest.approx(3518.6, abs=0.1)
    assert design.clamp_pressure_for(3518.58 / design.GRAVITY_M_S2, 0.02, 4, 0.8) == pytest.approx(3.5e6, rel=1e-5)


def test_lag_time_is_the_inverse_of_the_lag() -> None:
    import math
    t = design.lag_time(0.0, 3.5e6, 3.2e6, 0.1)
    assert 3.5e6 * (1 - math.exp(-t / 0.1)) == pytest.approx(3.2e6)
    with pytest.raises(ValueError, match="is not reached"):
        design.lag_time(0.0, 3.5e6, 3.5e6, 0.1)


def test_as_built_speeds_and_times() -> None:
    rows = {r.quantity: r.value for r in design.as_built_rows()}
    assert rows["raise time, full stroke"] == pytest.approx(0.5 / (4e-4 / design.piston_area(0.1)))
    assert rows["lower time, full stroke"] == pytest.approx(0.5 / (4e-4 / design.annulus_area(0.1, 0.05)))
    assert rows["clamp stroke time"] == pytest.approx(0.05 / (4e-5 / (4 * design.piston_area(0.02))))
    assert rows["clamp pipe bore"] == pytest.approx(math.sqrt(4 * 4e-5 / (math.pi * 5.0)))
