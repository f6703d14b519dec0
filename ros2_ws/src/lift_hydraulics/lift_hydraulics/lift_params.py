"""The lift's declared parameters: one frozen dataclass, filled from the ``lift_node`` section of a params YAML.

The emulator, the scenario runner and the ROS node all build :class:`LiftParams` through
:func:`youbot_core.declared_params.from_mapping`, so a bad value is reported the same way everywhere::

    >>> from youbot_core.declared_params import from_mapping
    >>> from_mapping(LiftParams, {"b2_on_delay_s": -0.1})
    Traceback (most recent call last):
    ...
    youbot_core.errors.ConfigError: parameter 'b2_on_delay_s' = -0.1 is out of range: must be >= 0.0 and <= 1.0

Every range is safe across its whole span on its own; where the safe value of one parameter
depends on another (a discrepancy time against a travel speed, a switch point against the load),
``__post_init__`` checks them together and the message names both::

    >>> from_mapping(LiftParams, {"load_kg": 300.0})
    Traceback (most recent call last):
    ...
    youbot_core.errors.ConfigError: parameters b2_reset_pa = 2800000.0, load_kg = 300.0, clamp_friction = 0.8,
    clamp_count = 4, clamp_bore_m = 0.02, clamp_hold_factor = 1.1: the load needs 2.926 MPa of clamp pressure and the
    hold monitor latches at 3.219 MPa (clamp_hold_factor x that); B2's reset point must lie above it, so B2 made means
    the load is held with margin: lower load_kg or raise b2_reset_pa to at least 3219103 Pa
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from lift_hydraulics import design
from lift_hydraulics.lift_faults import FAULT_NAMES, parse_fault_list
from youbot_core.declared_params import param

#: The stall monitor's least travel must exceed the held load's creep over the stall time by this factor, so
#: that creep alone never looks like motion.
STALL_DRIFT_MARGIN = 2.0


@dataclass(frozen=True)
class LiftParams:
    """Everything the lift emulator, the interlock and the node are configured with (SI units)."""

    # Scan
    scan_dt_s: float = param(0.01, "PLC scan period of the emulator and of the timer scan source, s", ge=0.001, le=0.1)
    scan_source: str = param(
        "clock",
        "what triggers a scan: 'clock' = one per /clock message, 'timer' = wall-rate timer",
        choices=("clock", "timer"),
    )
    # Main cylinder and its load (the as-built 100/50 x 500 mm cylinder)
    load_kg: float = param(
        design.LOAD_KG, "mass of the clamped workpiece (motorcycle plus platform), kg", ge=0.0, le=10000.0
    )
    overload_kg: float = param(
        4000.0,
        "mass on the platform while the 'overload' fault is active (an extra load "
        "resting on the platform, not held by the clamps), kg",
        gt=0.0,
        le=100000.0,
    )
    bore_m: float = param(design.MAIN_BORE_M, "main cylinder bore, m", gt=0.0, le=1.0)
    rod_m: float = param(design.MAIN_ROD_M, "main cylinder rod diameter, m", gt=0.0, le=1.0)
    stroke_m: float = param(design.STROKE_M, "main cylinder stroke, m", gt=0.0, le=5.0)
    efficiency: float = param(design.ETA_M, "mechanical efficiency of the cylinders, 1", gt=0.0, le=1.0)
    back_pressure_pa: float = param(
        design.P_BACK_PA, "return-line back pressure in the annulus while raising, Pa", ge=0.0, le=10e6
    )
    supply_flow_m3_s: float = param(design.MAIN_FLOW_M3_S, "pump flow to the main cylinder, m^3/s", gt=0.0, le=0.01)
    relief_pressure_pa: float = param(design.RELIEF_PA, "relief valve setting, Pa", gt=0.0, le=40e6)
    line_tau_s: float = param(0.05, "time constant of the main-line pressure build-up and decay, s", gt=0.0, le=0.5)
    counterbalance_setting_pa: float = param(
        design.COUNTERBALANCE_PA, "counterbalance valve setting on the piston port, Pa", gt=0.0, le=40e6
    )
    counterbalance_pilot_ratio: float = param(
        design.COUNTERBALANCE_RATIO, "counterbalance valve pilot ratio, 1", ge=1.0, le=20.0
    )
    check_valve_drift_m_s: float = param(
        1e-6, "downward creep of the held load past the closed counterbalance valve, m/s", ge=0.0, le=1e-4
    )
    # Sensors of the main cylinder: limit switch A1 and the stroke transducer (second, diverse home channel)
    a1_made_below_m: float = param(0.001, "position at or below which limit switch A1 is made, m", gt=0.0, le=0.01)
    x1_tolerance_m: float = param(
        0.0005,
        "accuracy of the stroke transducer X1: around A1's switch point the two "
        "home channels may disagree by this much, m",
        gt=0.0,
        le=0.005,
    )
    top_band_m: float = param(0.005, "raising stops when X1 reads this close to the full stroke, m", gt=0.0, le=0.05)
    release_safe_height_m: float = param(
        0.01,
        "highest platform position at which the workpiece rests on its supports, so releasing the clamps is safe, m",
        gt=0.0,
        le=0.05,
    )
    # Clamp circuit (four 20/10 cylinders, valve Y2 clamp / YN2 release, pilot-operated checks)
    clamp_bore_m: float = param(design.CLAMP_BORE_M, "clamp cylinder bore, m", gt=0.0, le=0.5)
    clamp_rod_m: float = param(design.CLAMP_ROD_M, "clamp cylinder rod diameter, m", gt=0.0, le=0.5)
    clamp_count: int = param(design.CLAMP_COUNT, "number of clamp cylinders fed in parallel", ge=1, le=16)
    clamp_friction: float = param(
        design.CLAMP_FRICTION, "friction coefficient of the clamp pads on the workpiece, 1", gt=0.0, le=1.5
    )
    clamp_travel_m: float = param(
        design.CLAMP_TRAVEL_M, "clamp travel from open to contact with the workpiece, m", gt=0.0, le=1.0
    )
    # at least a tenth of the design's flow (a clamp stroke of 16 s): slower is another machine, whose clamp
    # watchdog would be counted in hours
    clamp_flow_m3_s: float = param(design.CLAMP_FLOW_M3_S, "pump flow to the clamp circuit, m^3/s", ge=4e-6, le=0.01)
    clamp_supply_pressure_pa: float = param(
        design.P_CLAMP_PA, "clamp circuit pressure (reducing valve), Pa", gt=0.0, le=40e6
    )
    clamp_tau_s: float = param(0.1, "time constant of the clamp pressure build-up and release, s", gt=0.0, le=1.0)
    clamp_leak_pressure_ratio: float = param(
        0.5, "fed clamp pressure / supply pressure with the 'clamp_leak' fault, 1", gt=0.0, lt=1.0
    )
    clamp_leak_tau_s: float = param(
        5.0,
        "time constant at which clamp pressure sags with 'clamp_leak' (a seal "
        "leak; a burst line is outside the model), s",
        ge=1.0,
        le=1000.0,
    )
    b2_set_pa: float = param(3.2e6, "pressure switch B2 makes at or above this clamp pressure, Pa", gt=0.0, le=40e6)
    b2_reset_pa: float = param(
        2.8e6, "pressure switch B2 opens at or below this clamp pressure (hysteresis), Pa", gt=0.0, le=40e6
    )
    p2_tolerance_pa: float = param(
        0.1e6,
        "accuracy of the clamp pressure transducer P2 and of B2's switch points: "
        "around them the two clamp channels may disagree by this much, Pa",
        gt=0.0,
        le=0.5e6,
    )
    clamp_feed_margin_pa: float = param(
        0.15e6,
        "while Y2 feeds the confirmed clamps, P2 more than this below the "
        "regulated clamp pressure (clamp_supply_pressure_pa) for clamp_feed_time_s "
        "latches a fault: a leak the pump still makes up for, Pa",
        gt=0.0,
        le=1.0e6,
    )
    clamp_feed_time_s: float = param(
        0.2,
        "how long P2 may stay below the regulated clamp pressure less "
        "clamp_feed_margin_pa while Y2 feeds the confirmed clamps, s",
        gt=0.0,
        le=2.0,
    )
    clamp_hold_factor: float = param(
        1.1,
        "with the clamp valve centred and the pump off, P2 below the hold pressure "
        "of load_kg times this latches a fault (B2 opening at its reset point warns "
        "first), 1",
        gt=1.0,
        le=2.0,
    )
    # Interlock
    b2_on_delay_s: float = param(
        0.1, "on-delay of the clamp confirmation (B2 and the clamp pressure transducer both made), s", ge=0.0, le=1.0
    )
    clamp_discrepancy_s: float = param(
        0.2, "B2 and the clamp pressure transducer may disagree this long before a fault latches, s", gt=0.0, le=0.5
    )
    home_discrepancy_s: float = param(
        0.2,
        "A1 and the stroke transducer may disagree about 'home' this long before a fault latches, s",
        gt=0.0,
        le=0.5,
    )
    clamp_timeout_factor: float = param(
        2.0,
        "fault if the clamps are not confirmed (or released) within this many nominal clamp (release) times, 1",
        ge=1.2,
        le=3.0,
    )
    stall_time_s: float = param(
        0.5,
        "fault if raising or lowering shows less than stall_min_travel_m of measured motion for this long, s",
        gt=0.0,
        le=2.0,
    )
    stall_min_travel_m: float = param(
        0.002, "measured travel that counts as motion for the stall check, m", gt=0.0, le=0.05
    )
    lower_timeout_factor: float = param(
        1.5, "fault if home is not reached within this many nominal full-stroke lowering times, 1", ge=1.2, le=3.0
    )
    # Operator over ROS and the automatic sequence
    hold_to_run_window_s: float = param(
        0.5, "a raise/lower service call keeps the motion for this long, s", gt=0.0, le=1.0
    )
    auto_sequence: bool = param(True, "run clamp, raise, hold, lower, release automatically on sim time")
    seq_start_s: float = param(1.0, "sim time at which the automatic sequence clamps, s", ge=0.0, le=3600.0)
    working_height_m: float = param(0.40, "height at which the automatic sequence stops raising, m", gt=0.0, le=5.0)
    seq_hold_s: float = param(10.0, "time the automatic sequence holds at working height, s", ge=0.0, le=3600.0)
    # Fault injection (simulation)
    inject_faults: str = param(
        "", "comma-separated active faults, e.g. 'overload,clamp_leak'; known: " + ", ".join(FAULT_NAMES)
    )
    fault_name: str = param(
        "supply_pressure_loss", "fault toggled by the lift/fault SetBool service", choices=FAULT_NAMES
    )

    def __post_init__(self) -> None:
        for check in (
            self._check_geometry,
            self._check_b2,
            self._check_clamp_monitors,
            self._check_home,
            self._check_counterbalance,
            self._check_stall,
        ):
            check()
        parse_fault_list(self.inject_faults)  # raises FaultNameError (a ConfigError) naming the bad fault

    # --- cross-checks of interdependent parameters, each message names every parameter involved ---------------
    def _named(self, *names: str) -> str:
        return "parameters " + ", ".join(f"{n} = {getattr(self, n)!r}" for n in names)

    _SPEED = ("supply_flow_m3_s", "bore_m", "rod_m")  # the main cylinder's speeds come from these
    _CLAMPS = ("clamp_friction", "clamp_count", "clamp_bore_m")  # the clamp force from these

    def _check_geometry(self) -> None:
        if self.rod_m >= self.bore_m:
            raise ValueError(f"parameter rod_m = {self.rod_m} must be smaller than bore_m = {self.bore_m}")
        # The lowering runs faster than the raise by the piston over the annulus; the count of unmeasured raise
        # time (interlock) is undone at that ratio, so a rod whose area vanishes beside the bore (ratio 1 in floating
        # point) leaves nothing to undo it with.
        if self.main.speed_ratio <= 1.0:
            raise ValueError(
                f"{self._named('rod_m', 'bore_m')}: the rod's area vanishes beside the bore's (the lowering would "
                "run no faster than the raise, and nothing could undo an unmeasured raise): rod_m must be a real rod"
            )
        if self.clamp_rod_m >= self.clamp_bore_m:
            raise ValueError(
                f"parameter clamp_rod_m = {self.clamp_rod_m} must be smaller than clamp_bore_m = {self.clamp_bore_m}"
            )
        if self.working_height_m > self.stroke_m:
            raise ValueError(
                f"parameter working_height_m = {self.working_height_m} is out of range: must be <= stroke_m "
                f"= {self.stroke_m}"
            )
        if self.top_band_m + self.a1_made_below_m + self.x1_tolerance_m >= self.stroke_m:
            raise ValueError(
                f"{self._named('top_band_m', 'a1_made_below_m', 'x1_tolerance_m', 'stroke_m')}: the top "
                "band reaches down to home"
            )

    def _check_b2(self) -> None:
        if not self.b2_reset_pa < self.b2_set_pa < self.clamp_supply_pressure_pa:
            raise ValueError(
                f"parameters b2_reset_pa = {self.b2_reset_pa}, b2_set_pa = {self.b2_set_pa}, clamp_supply_pressure_pa "
                f"= {self.clamp_supply_pressure_pa}: must satisfy b2_reset_pa < b2_set_pa < clamp_supply_pressure_pa"
            )
        # B2 opening at its reset point warns that the hold margin is falling; the hold monitor latches a fault
        # at the hold pressure times clamp_hold_factor: that must lie below B2's reset point.
        need = self.clamp_hold_pressure_pa
        if self.b2_reset_pa < self.clamp_hold_fault_pa:
            least = math.ceil(self.clamp_hold_fault_pa)
            raise ValueError(
                f"{self._named('b2_reset_pa', 'load_kg', *self._CLAMPS, 'clamp_hold_factor')}: the load needs "
                f"{need / 1e6:.3f} MPa of clamp pressure and the hold monitor latches at {least / 1e6:.3f} MPa "
                f"(clamp_hold_factor x that); B2's reset point must lie above it, so B2 made means the load is held "
                f"with margin: lower load_kg or raise b2_reset_pa to at least {least} Pa"
            )
        # The monitor reads P2 once a scan: one scan into the fastest leak the pressure it found just above the
        # fault point may have fallen by exp(-dt / tau); the clamps must still hold there.
        least_factor = math.exp(self.scan_dt_s / self.clamp_leak_tau_s)
        if self.clamp_hold_factor < least_factor:
            raise ValueError(
                f"{self._named('clamp_hold_factor', 'scan_dt_s', 'clamp_leak_tau_s')}: one scan into the leak the "
                f"clamp pressure falls by a factor exp(scan_dt_s / clamp_leak_tau_s) = {least_factor:.4f}; the hold "
                f"monitor must latch before the hold is gone: clamp_hold_factor must be at least {least_factor:.4f}"
            )

    def _check_clamp_monitors(self) -> None:
        supply, tolerance = self.clamp_supply_pressure_pa, self.p2_tolerance_pa
        if self.clamp_feed_margin_pa <= tolerance:
            raise ValueError(
                f"{self._named('clamp_feed_margin_pa', 'p2_tolerance_pa')}: a healthy circuit may read up to "
                "p2_tolerance_pa below the regulated pressure; clamp_feed_margin_pa must be larger"
            )
        fed_pa = self.clamp_leak_pressure_ratio * supply
        if fed_pa + tolerance >= self.clamp_feed_min_pa:
            most = (self.clamp_feed_min_pa - tolerance) / supply
            raise ValueError(
                self._named(
                    "clamp_leak_pressure_ratio", "clamp_supply_pressure_pa", "clamp_feed_margin_pa", "p2_tolerance_pa"
                )
                + ": "
                f"a leak the pump holds at {fed_pa / 1e6:.3f} MPa is within P2's tolerance of the "
                f"{self.clamp_feed_min_pa / 1e6:.3f} MPa the fed clamps must show, so no monitor could see it before "
                f"a stop exposed it: clamp_leak_pressure_ratio must be below {most:.4f}"
            )
        # The clamps count as confirmed from B2's set point on; the pressure may still be rising to the feed
        # monitor's point then, at the clamp lag.
        rise_s = (
            design.lag_time(self.b2_set_pa, supply, self.clamp_feed_min_pa, self.clamp_tau_s)
            if self.b2_set_pa < self.clamp_feed_min_pa
            else 0.0
        )
        if self.clamp_feed_time_s <= rise_s + self.scan_dt_s:
            raise ValueError(
                self._named(
                    "clamp_feed_time_s",
                    "clamp_feed_margin_pa",
                    "b2_set_pa",
                    "clamp_supply_pressure_pa",
                    "clamp_tau_s",
                    "scan_dt_s",
                )
                + ": "
                f"confirmed at B2's set point, healthy clamps need {rise_s:.3f} s more to reach "
                f"{self.clamp_feed_min_pa / 1e6:.3f} MPa; clamp_feed_time_s must be > {rise_s + self.scan_dt_s:.3f} s "
                "(that plus one scan)"
            )

    def _check_home(self) -> None:
        if self.a1_made_below_m + self.x1_tolerance_m > self.release_safe_height_m:
            raise ValueError(
                f"{self._named('a1_made_below_m', 'x1_tolerance_m', 'release_safe_height_m')}: home (A1's switch "
                "point plus the transducer's tolerance) must not be above the height at which a release is safe"
            )
        # Passing A1's switch point, the channels may disagree while the lift crosses the transducer's tolerance
        # band on either side of it; at the slower speed that must fit in the discrepancy time.
        speed = min(self.main.extend_speed_m_s, self.main.retract_speed_m_s)
        gap_s = 2.0 * self.x1_tolerance_m / speed
        least = gap_s + self.scan_dt_s
        if self.home_discrepancy_s <= least:
            raise ValueError(
                f"{self._named('home_discrepancy_s', 'x1_tolerance_m', *self._SPEED, 'scan_dt_s')}: passing A1's "
                f"switch point at {speed:.4f} m/s the two home channels may disagree for {gap_s:.3f} s; "
                f"home_discrepancy_s must be > {least:.3f} s (that plus one scan)"
            )

    def _check_counterbalance(self) -> None:
        worst_kg = max(self.load_kg, self.overload_kg)
        least = design.COUNTERBALANCE_MARGIN * design.holding_pressure(worst_kg, self.bore_m)
        if self.counterbalance_setting_pa < least:
            raise ValueError(
                f"{self._named('counterbalance_setting_pa', 'overload_kg', 'load_kg', 'bore_m')}: the valve must be "
                f"set at least {design.COUNTERBALANCE_MARGIN:g} x the holding pressure of {worst_kg:g} kg, "
                f"{least:.0f} Pa, or the load would open it and descend"
            )
        empty = design.counterbalance_pilot_pressure(
            self.counterbalance_setting_pa, self.counterbalance_pilot_ratio, 0.0, self.bore_m, self.rod_m
        )
        if empty >= self.relief_pressure_pa:
            names: tuple[str, ...] = (
                "counterbalance_setting_pa",
                "counterbalance_pilot_ratio",
                "relief_pressure_pa",
                "bore_m",
                "rod_m",
            )
            raise ValueError(
                f"{self._named(*names)}: the empty platform needs {empty:.0f} Pa of pilot pressure to lower, at or "
                "above the relief: it could never be lowered"
            )

    def _check_stall(self) -> None:
        least = self.stall_detect_floor_s
        if self.stall_time_s <= least:
            names: tuple[str, ...] = (
                "stall_time_s",
                "stall_min_travel_m",
                "line_tau_s",
                "relief_pressure_pa",
                *self._SPEED,
                "load_kg",
                "back_pressure_pa",
                "efficiency",
                "counterbalance_setting_pa",
                "counterbalance_pilot_ratio",
                "scan_dt_s",
            )
            raise ValueError(
                f"{self._named(*names)}: a healthy start needs {least:.3f} s for the line pressure to reach the load "
                "and the cylinder to travel stall_min_travel_m at the slower speed (plus two scans); stall_time_s "
                "must be longer"
            )
        drift_m = STALL_DRIFT_MARGIN * self.check_valve_drift_m_s * self.stall_time_s
        if self.stall_min_travel_m <= drift_m:
            raise ValueError(
                f"{self._named('stall_min_travel_m', 'check_valve_drift_m_s', 'stall_time_s')}: the held load may "
                f"creep {drift_m / STALL_DRIFT_MARGIN * 1e3:.4g} mm in stall_time_s, which a stalled motion would "
                f"show as travel; stall_min_travel_m must be more than {STALL_DRIFT_MARGIN:g} x that "
                f"({drift_m:.4g} m)"
            )
        floor, ceiling = self.stall_undo_floor_s, self.stall_undo_ceiling_s
        if not floor <= self.stall_time_s <= ceiling:
            names = (
                "stall_time_s",
                "line_tau_s",
                "relief_pressure_pa",
                "counterbalance_setting_pa",
                "counterbalance_pilot_ratio",
                "lower_timeout_factor",
                "stroke_m",
                *self._SPEED,
            )
            span = f"between {floor:.3f} and {ceiling:.3f} s" if floor <= ceiling else "(no value fits)"
            raise ValueError(
                f"{self._named(*names)}: a raise that stalls at home (an overload) must be undone by a lowering "
                f"there, whose YN1 time past the {self.lower_lag_s:.3f} s line lag, at the lower/raise speed ratio, "
                "has to cover stall_time_s before the stall monitor or the lower watchdog stops it; else the "
                f"load can never be released: stall_time_s must be {span}"
            )

    # --- derived figures, each from the one formula in :mod:`design` --------------------------------------------
    @cached_property
    def main(self) -> design.Cylinder:
        """The main cylinder on its pump flow: it extends to raise, retracts to lower (the counterbalance
        valve meters nothing out, so the lowering speed under any load it holds is the pump flow into the
        annulus)."""
        return design.Cylinder(
            bore_m=self.bore_m, rod_m=self.rod_m, travel_m=self.stroke_m, flow_m3_s=self.supply_flow_m3_s
        )

    @cached_property
    def clamps(self) -> design.Cylinder:
        """The clamp cylinders fed in parallel: they extend to clamp (``travel_m``: open to contact with the
        workpiece) and retract to release."""
        return design.Cylinder(
            bore_m=self.clamp_bore_m,
            rod_m=self.clamp_rod_m,
            travel_m=self.clamp_travel_m,
            flow_m3_s=self.clamp_flow_m3_s,
            count=self.clamp_count,
        )

    @property
    def clamp_build_s(self) -> float:
        """From contact to the B2 set point with the clamp pressure lag, s."""
        return design.lag_time(0.0, self.clamp_supply_pressure_pa, self.b2_set_pa, self.clamp_tau_s)

    @property
    def clamp_vent_s(self) -> float:
        """From full clamp pressure to the B2 reset point while venting, s."""
        return design.lag_time(self.clamp_supply_pressure_pa, 0.0, self.b2_reset_pa, self.clamp_tau_s)

    @property
    def clamp_retract_pressure_pa(self) -> float:
        """Clamp-side pressure below which the release side (at supply pressure on the annulus) retracts the
        clamps, Pa: p_supply A_annulus / A_piston."""
        return (
            self.clamp_supply_pressure_pa
            * design.annulus_area(self.clamp_bore_m, self.clamp_rod_m)
            / design.piston_area(self.clamp_bore_m)
        )

    @property
    def release_s(self) -> float:
        """A full release, s: vent from full pressure to the retract point, then the release stroke."""
        vent = design.lag_time(self.clamp_supply_pressure_pa, 0.0, self.clamp_retract_pressure_pa, self.clamp_tau_s)
        return vent + self.clamps.retract_s

    @property
    def clamp_timeout_s(self) -> float:
        """The clamp watchdog, s: ``clamp_timeout_factor`` nominal clamp times (stroke, build-up to B2's set point,
        on-delay): 3.83 s at the defaults."""
        return self.clamp_timeout_factor * (self.clamps.extend_s + self.clamp_build_s + self.b2_on_delay_s)

    @property
    def release_timeout_s(self) -> float:
        """The release watchdog, s: ``clamp_timeout_factor`` full releases."""
        return self.clamp_timeout_factor * self.release_s

    @property
    def clamp_hold_pressure_pa(self) -> float:
        """Clamp pressure at which the clamps hold the workpiece (``load_kg``) by friction, Pa."""
        return design.clamp_pressure_for(self.load_kg, self.clamp_bore_m, self.clamp_count, self.clamp_friction)

    @property
    def clamp_hold_fault_pa(self) -> float:
        """Clamp pressure below which the hold monitor latches a fault (valve centred, pump off), Pa: the hold
        pressure times ``clamp_hold_factor`` (2.68 MPa at the defaults)."""
        return self.clamp_hold_factor * self.clamp_hold_pressure_pa

    @property
    def clamp_feed_min_pa(self) -> float:
        """Least P2 of fed, confirmed clamps, Pa: the regulated pressure less ``clamp_feed_margin_pa`` (3.35 MPa)."""
        return self.clamp_supply_pressure_pa - self.clamp_feed_margin_pa

    @property
    def raise_pressure_pa(self) -> float:
        """Line pressure that raises ``load_kg``, Pa."""
        return design.load_pressure(
            self.load_kg * design.GRAVITY_M_S2, self.back_pressure_pa, self.bore_m, self.rod_m, self.efficiency
        )

    def lower_pressure_pa(self, mass_kg: float) -> float:
        """Line (pilot) pressure that lowers ``mass_kg`` through the counterbalance valve, Pa."""
        return design.counterbalance_pilot_pressure(
            self.counterbalance_setting_pa, self.counterbalance_pilot_ratio, mass_kg, self.bore_m, self.rod_m
        )

    @property
    def stall_detect_floor_s(self) -> float:
        """The least stall time a healthy start needs, s: line pressure up to the load, then stall_min_travel_m."""
        rises = [
            p for p in (self.raise_pressure_pa, self.lower_pressure_pa(self.load_kg)) if p < self.relief_pressure_pa
        ]
        rise_s = max(design.lag_time(0.0, self.relief_pressure_pa, p, self.line_tau_s) for p in rises) if rises else 0.0
        travel_s = self.stall_min_travel_m / min(self.main.extend_speed_m_s, self.main.retract_speed_m_s)
        # A raise may start with up to one progress step of unmeasured Y1 time left over from the last one (the
        # raise's stall timer runs across raises: interlock.InterlockState.unmeasured_ns).
        carried_s = self.stall_min_travel_m / self.main.extend_speed_m_s
        return rise_s + travel_s + carried_s + 2.0 * self.scan_dt_s

    @property
    def stall_undo_floor_s(self) -> float:
        """The least ``stall_time_s`` with which an overloaded lift can still be released at home, s.

        A raise that stalls at home leaves up to S = ``stall_time_s`` of unmeasured Y1 time, and only a lowering
        undoes it: its YN1 time with the pump delivering, past the line lag L (:attr:`lower_lag_s`), counts at the
        lower/raise speed ratio r (:mod:`interlock`). Nothing moves at home, so the stall monitor stops that
        lowering after S, and (S − L) r ≥ S needs S ≥ L r / (r − 1). At the defaults (L = 0.027 s, r = 4/3)
        0.107 s, below 0.5 s; with ``line_tau_s`` at the top of its range (L = 0.268 s) 1.07 s
        (``tests/lift_hydraulics/test_lift_params.py``).
        """
        ratio = self.main.speed_ratio
        if ratio <= 1.0:  # no rod to speak of: the lowering never gains on the raise (refused by _check_geometry)
            return math.inf
        return self.lower_lag_s * ratio / (ratio - 1.0)

    @property
    def stall_undo_ceiling_s(self) -> float:
        """The greatest ``stall_time_s`` with which an overloaded lift can still be released at home, s: above
        it the lower watchdog (``lower_timeout_factor`` full-stroke lowering times, T) stops the lowering first,
        and (T − L) r ≥ S must hold. Only a short stroke brings it near the range (0.5 m: 14.7 s)."""
        return (self.lower_timeout_factor * self.main.retract_s - self.lower_lag_s) * self.main.speed_ratio

    @property
    def lower_lag_s(self) -> float:
        """The longest a lowering waits before the load moves, s: the line rising to the pilot pressure the
        counterbalance valve needs with the platform empty (the highest)."""
        return design.lag_time(0.0, self.relief_pressure_pa, self.lower_pressure_pa(0.0), self.line_tau_s)


def params_section(params: LiftParams | None = None, *, indent: str = "    ") -> str:
    """The ``lift_node:`` section of a ROS 2 params file: every parameter with its value and description.

    >>> print(params_section(indent="  ").splitlines()[3])
      scan_source: "clock"  # what triggers a scan: 'clock' = one per /clock message, 'timer' = wall-rate timer
    """
    import yaml

    from youbot_core.declared_params import fields_of, to_mapping

    values = to_mapping(params or LiftParams())
    lines = ["lift_node:", f"{indent[: len(indent) // 2]}ros__parameters:"]
    for name, (_, fld) in fields_of(LiftParams).items():
        value = values[name]
        text = f'"{value}"' if isinstance(value, str) else yaml.safe_dump(value).removesuffix("\n...\n").strip()
        lines.append(f"{indent}{name}: {text}  # {fld.metadata['doc']}")
    return "\n".join(lines)
