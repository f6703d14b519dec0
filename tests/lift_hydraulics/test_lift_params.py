"""The lift's declared parameters: every range end on its own, the cross-checks of interdependent parameters
(each naming every parameter involved), and the params sections generated from the one declaration."""

from __future__ import annotations

from pathlib import Path

import pytest
from youbot_core.declared_params import fields_of, from_mapping, node_params, read_params_file
from youbot_core.errors import ConfigError

from youbot_core.sim_config import shipped_config

import lift_hydraulics
from lift_hydraulics import design
from lift_hydraulics.lift_params import LiftParams, params_section

CONFIGS = Path(shipped_config("default")).parent


def _ends(name: str) -> list[float]:
    meta = fields_of(LiftParams)[name][1].metadata
    ends = []
    for key, nudge in (("ge", 0.0), ("gt", 1e-6), ("le", 0.0), ("lt", -1e-6)):
        if meta.get(key) is not None:
            ends.append(meta[key] + nudge * max(1.0, abs(meta[key])))
    return ends


NUMERIC = [n for n, (t, _) in fields_of(LiftParams).items() if str(t) in ("float", "int", "<class 'float'>",
                                                                             "<class 'int'>")]


@pytest.mark.parametrize("name", NUMERIC)
def test_every_range_end_is_accepted_or_refused_by_a_named_cross_check(name: str) -> None:
    """Alone at either end of its declared range a parameter builds, or a cross-check refuses it by name."""
    for end in _ends(name):
        value = int(round(end)) if name == "clamp_count" else end
        try:
            from_mapping(LiftParams, {name: value})
        except ConfigError as exc:
            assert str(exc).startswith("parameter") and name in str(exc), (name, value, str(exc))


@pytest.mark.parametrize(("values", "message"), [
    ({"home_discrepancy_s": 0.02},
     "parameters home_discrepancy_s = 0.02, x1_tolerance_m = 0.0005, supply_flow_m3_s = 0.0004, bore_m = 0.1, "
     "rod_m = 0.05, scan_dt_s = 0.01: passing A1's switch point at 0.0509 m/s the two home channels may disagree for "
     "0.020 s; home_discrepancy_s must be > 0.030 s (that plus one scan)"),
    ({"x1_tolerance_m": 0.005, "a1_made_below_m": 0.008},
     "parameters a1_made_below_m = 0.008, x1_tolerance_m = 0.005, release_safe_height_m = 0.01: home (A1's switch "
     "point plus the transducer's tolerance) must not be above the height at which a release is safe"),
    ({"overload_kg": 6000.0},
     "parameters counterbalance_setting_pa = 7000000.0, overload_kg = 6000.0, load_kg = 250.0, bore_m = 0.1: the "
     "valve must be set at least 1.3 x the holding pressure of 6000 kg, 9739247 Pa, or the load would open it and "
     "descend"),
    ({"stall_time_s": 0.05},
     "parameters stall_time_s = 0.05, stall_min_travel_m = 0.002, line_tau_s = 0.05, relief_pressure_pa = 4500000.0"),
    ({"b2_reset_pa": 2.0e6},
     "parameters b2_reset_pa = 2000000.0, load_kg = 250.0, clamp_friction = 0.8, clamp_count = 4"),
    ({"b2_set_pa": 2.0e6}, "parameters b2_reset_pa = 2800000.0, b2_set_pa = 2000000.0, clamp_supply_pressure_pa"),
    ({"rod_m": 0.1}, "parameter rod_m = 0.1 must be smaller than bore_m = 0.1"),
])
def test_interdependent_parameters_are_checked_together(values: dict, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(LiftParams, values)
    assert str(info.value).startswith(message)


def test_b2s_reset_point_lies_above_the_hold_pressure_by_the_hold_factor() -> None:
    # need = m g / (mu n A) = 250 * 9.80665 / (0.8 * 4 * 3.1416e-4) = 2.4387 MPa; x 1.1 = 2.6826 MPa < 2.8 MPa;
    # the heaviest load whose need x 1.1 is still 2.8 MPa: 2.8e6 / 1.1 * 0.8 * 4 * 3.1416e-4 / 9.80665 = 260.9 kg
    p = LiftParams()
    need = 250.0 * design.GRAVITY_M_S2 / (0.8 * 4 * design.piston_area(0.02))
    assert p.clamp_hold_pressure_pa == pytest.approx(need) and p.clamp_hold_fault_pa == pytest.approx(1.1 * need)
    heaviest = 2.8e6 / 1.1 * 0.8 * 4 * design.piston_area(0.02) / design.GRAVITY_M_S2
    assert heaviest == pytest.approx(260.9, abs=0.05)
    from_mapping(LiftParams, {"load_kg": 260.9})
    with pytest.raises(ConfigError) as info:
        from_mapping(LiftParams, {"load_kg": 261.0})
    assert str(info.value) == (
        "parameters b2_reset_pa = 2800000.0, load_kg = 261.0, clamp_friction = 0.8, clamp_count = 4, clamp_bore_m = "
        "0.02, clamp_hold_factor = 1.1: the load needs 2.546 MPa of clamp pressure and the hold monitor latches at "
        "2.801 MPa (clamp_hold_factor x that); B2's reset point must lie above it, so B2 made means the load is held "
        "with margin: lower load_kg or raise b2_reset_pa to at least 2800619 Pa")


def test_the_hold_factor_covers_one_scan_into_the_fastest_leak() -> None:
    """The hold monitor reads P2 once a scan: just above the fault point, one scan later the leak (tau >= 1 s) has
    taken the pressure down by exp(-dt / tau): with dt = 0.1 s and tau = 1 s, 1.1052 > 1.1."""
    from_mapping(LiftParams, {"scan_dt_s": 0.1, "clamp_leak_tau_s": 1.0, "clamp_hold_factor": 1.106})
    with pytest.raises(ConfigError) as info:
        from_mapping(LiftParams, {"scan_dt_s": 0.1, "clamp_leak_tau_s": 1.0})
    assert str(info.value) == (
        "parameters clamp_hold_factor = 1.1, scan_dt_s = 0.1, clamp_leak_tau_s = 1.0: one scan into the leak the clamp "
        "pressure falls by a factor exp(scan_dt_s / clamp_leak_tau_s) = 1.1052; the hold monitor must latch before "
        "the hold is gone: clamp_hold_factor must be at least 1.1052")


@pytest.mark.parametrize(("values", "message"), [
    ({"clamp_leak_pressure_ratio": 0.95},
     "parameters clamp_leak_pressure_ratio = 0.95, clamp_supply_pressure_pa = 3500000.0, clamp_feed_margin_pa = "
     "150000.0, p2_tolerance_pa = 100000.0: a leak the pump holds at 3.325 MPa is within P2's tolerance of the 3.350 "
     "MPa the fed clamps must show, so no monitor could see it before a stop exposed it: clamp_leak_pressure_ratio "
     "must be below 0.9286"),
    ({"clamp_feed_margin_pa": 0.1e6},
     "parameters clamp_feed_margin_pa = 100000.0, p2_tolerance_pa = 100000.0: a healthy circuit may read up to "
     "p2_tolerance_pa below the regulated pressure; clamp_feed_margin_pa must be larger"),
    ({"clamp_tau_s": 1.0},
     "parameters clamp_feed_time_s = 0.2, clamp_feed_margin_pa = 150000.0, b2_set_pa = 3200000.0, "
     "clamp_supply_pressure_pa = 3500000.0, clamp_tau_s = 1.0, scan_dt_s = 0.01: confirmed at B2's set point, healthy "
     "clamps need 0.693 s more to reach 3.350 MPa; clamp_feed_time_s must be > 0.703 s (that plus one scan)"),
    ({"stall_min_travel_m": 1e-5, "check_valve_drift_m_s": 1e-4},
     "parameters stall_min_travel_m = 1e-05, check_valve_drift_m_s = 0.0001, stall_time_s = 0.5: the held load may "
     "creep 0.05 mm in stall_time_s, which a stalled motion would show as travel; stall_min_travel_m must be more "
     "than 2 x that (0.0001 m)"),
])
def test_the_clamp_and_stall_monitors_cross_checks(values: dict, message: str) -> None:
    """Issue 27: every leak of the declared ratio range is one the fed-pressure monitor can see (the audit's 0.9
    passes: 3.15 + 0.1 < 3.35 MPa); the monitor's margin is above P2's accuracy; its time covers a healthy build-up
    after the confirmation; the stall monitor's least travel is above twice the creep over the stall time (the
    audit's 1e-5 m against 1e-4 m/s: 0.05 mm in 0.5 s)."""
    from_mapping(LiftParams, {"clamp_leak_pressure_ratio": 0.9})
    with pytest.raises(ConfigError) as info:
        from_mapping(LiftParams, values)
    assert str(info.value) == message


def test_lift_section_yaml_is_the_generated_section() -> None:
    shipped = (Path(lift_hydraulics.__file__).parent / "config/lift_section.yaml").read_text()
    assert shipped.split("\n", 2)[2] == params_section(indent="    ") + "\n"


@pytest.mark.parametrize("config", sorted(p.name for p in CONFIGS.glob("*.yaml")))
def test_shipped_params_files_build_the_lift_parameters(config: str) -> None:
    section = node_params(read_params_file(CONFIGS / config), "lift_node")
    params = from_mapping(LiftParams, {k: v for k, v in section.items() if "." not in k})
    assert params.auto_sequence


def test_default_params_file_lists_every_lift_parameter_as_generated() -> None:
    section = node_params(read_params_file(CONFIGS / "default.yaml"), "lift_node")
    assert {k for k in section if "." not in k} == set(fields_of(LiftParams))
    params = from_mapping(LiftParams, {k: v for k, v in section.items() if "." not in k})
    assert params_section(params) in (CONFIGS / "default.yaml").read_text()


def test_the_explored_ends_move_to_the_nearest_valid_value_as_the_lift_readme_says() -> None:
    """The exploration's short stroke (0.03 m) makes the lower watchdog short: at the high end of the timing
    ranges it stops a lowering at home after T = 3.0 x 0.03 m / 0.0679 m/s = 1.325 s, so the 2.0 s top of
    ``stall_time_s`` falls to (T - L) 4/3 = 1.73 s; at the low end the stall time rises to its floors; the feed time
    covers the build-up after the confirmation at the high end of clamp_tau_s (1 s: 0.69 s)."""
    from lift_hydraulics.verification import configurations

    configs = configurations()
    high, low = configs["high"], configs["low"]
    watchdog = 3.0 * 0.03 / high.main.retract_speed_m_s
    assert high.stall_time_s == pytest.approx((watchdog - high.lower_lag_s) * 4.0 / 3.0, abs=2e-3)
    assert high.stall_time_s < (watchdog - high.lower_lag_s) * 4.0 / 3.0
    assert round(high.stall_time_s, 2) == 1.73  # the figure in the lift README
    assert (high.clamp_tau_s, high.clamp_feed_time_s) == (1.0, 2.0)
    assert low.stall_time_s == pytest.approx(max(low.stall_detect_floor_s, low.stall_undo_floor_s), abs=1e-3)
    assert low.stall_time_s > max(low.stall_detect_floor_s, low.stall_undo_floor_s)
    assert configs["default"].stall_time_s == LiftParams().stall_time_s
    # the non-timing ends: no drift and a leak ratio, stall travel and load near 0 with a 0.05 s scan; the top of
    # the drift, the leak ratio the feed monitor still sees, the stall travel the stall time still allows; a load
    # within 1.5 % of the stall load (3128 kg) on clamps that hold it
    lo, hi, heavy = configs["physical_low"], configs["physical_high"], configs["heavy"]
    assert (lo.check_valve_drift_m_s, lo.load_kg, lo.scan_dt_s) == (0.0, 0.0, 0.05)
    assert hi.check_valve_drift_m_s == 1e-4 and hi.clamp_leak_pressure_ratio == pytest.approx(0.9286, abs=2e-4)
    assert 3080.0 < heavy.load_kg < 3128.0 and heavy.overload_kg > 3128.0


def test_the_stall_time_window_at_the_defaults_as_the_docstrings_say() -> None:
    """S >= L r / (r - 1) and S <= (T - L) r with L the empty-platform lowering lag, r = A1 / A2 = 4/3 and
    T = 1.5 x 0.5 m / 0.0679 m/s: 0.107 s and 14.7 s around the default 0.5 s."""
    p = LiftParams()
    r = design.piston_area(0.1) / design.annulus_area(0.1, 0.05)
    assert r == pytest.approx(4.0 / 3.0) and p.main.speed_ratio == pytest.approx(r)
    lag = design.lag_time(0.0, 4.5e6, p.lower_pressure_pa(0.0), 0.05)
    assert p.stall_undo_floor_s == pytest.approx(4.0 * lag) and round(p.stall_undo_floor_s, 3) == 0.107
    assert p.stall_undo_ceiling_s == pytest.approx((1.5 * 0.5 / p.main.retract_speed_m_s - lag) * r)
    assert round(p.stall_undo_ceiling_s, 1) == 14.7
    assert p.stall_undo_floor_s < p.stall_time_s < p.stall_undo_ceiling_s
