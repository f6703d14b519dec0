"""The lift's declared parameters: one frozen dataclass, filled from the ``lift_node`` section of a params YAML.

The emulator, the scenario runner and the ROS node all build :class:`LiftParams` through
:func:`youbot_core.declared_params.from_mapping`, so a bad value is reported the same way everywhere::

    >>> from youbot_core.declared_params import from_mapping
    >>> from_mapping(LiftParams, {"b2_on_delay_s": -0.1})
    Traceback (most recent call last):
    ...
    youbot_core.errors.ConfigError: parameter 'b2_on_delay_s' = -0.1 is out of range: must be >= 0.0 and <= 2.0
"""

from __future__ import annotations

from dataclasses import dataclass

from youbot_core.declared_params import param

from lift_hydraulics import design
from lift_hydraulics.lift_faults import FAULT_NAMES, parse_fault_list


@dataclass(frozen=True)
class LiftParams:
    """Everything the lift emulator, the interlock and the node are configured with (SI units)."""

    # Scan
    scan_dt_s: float = param(0.01, "PLC scan period of the emulator and of the timer scan source, s", gt=0.0, le=0.1)
    scan_source: str = param("clock", "what triggers a scan: 'clock' = one per /clock message, 'timer' = wall-rate timer",
                             choices=("clock", "timer"))
    # Main cylinder and its load (the as-built 100/50 x 500 mm cylinder)
    load_kg: float = param(250.0, "mass on the platform (motorcycle plus platform), kg", ge=0.0, le=10000.0)
    overload_kg: float = param(4000.0, "mass on the platform while the 'overload' fault is active, kg", gt=0.0,
                               le=100000.0)
    bore_m: float = param(design.MAIN_BORE_M, "main cylinder bore, m", gt=0.0, le=1.0)
    rod_m: float = param(design.MAIN_ROD_M, "main cylinder rod diameter, m", gt=0.0, le=1.0)
    stroke_m: float = param(0.5, "main cylinder stroke, m", gt=0.0, le=5.0)
    efficiency: float = param(design.ETA_M, "mechanical efficiency of the cylinders, 1", gt=0.0, le=1.0)
    back_pressure_pa: float = param(design.P_BACK_PA, "return-line back pressure in the annulus while raising, Pa",
                                    ge=0.0, le=10e6)
    supply_flow_m3_s: float = param(4e-4, "pump flow to the main cylinder, m^3/s", gt=0.0, le=0.01)
    relief_pressure_pa: float = param(4.5e6, "relief valve setting, Pa", gt=0.0, le=40e6)
    check_valve_drift_m_s: float = param(1e-6, "downward creep of the held load past the pilot check valve, m/s",
                                         ge=0.0, le=1e-3)
    a1_made_below_m: float = param(0.001, "position at or below which limit switch A1 is made, m", gt=0.0, le=0.05)
    # Clamp circuit (four 20/10 cylinders)
    clamp_bore_m: float = param(design.CLAMP_BORE_M, "clamp cylinder bore, m", gt=0.0, le=0.5)
    clamp_count: int = param(4, "number of clamp cylinders fed in parallel", ge=1, le=16)
    clamp_travel_m: float = param(0.05, "clamp travel from open to contact with the workpiece, m", gt=0.0, le=1.0)
    clamp_flow_m3_s: float = param(0.4e-4, "pump flow to the clamp circuit, m^3/s", gt=0.0, le=0.01)
    clamp_supply_pressure_pa: float = param(design.P_CLAMP_PA, "clamp circuit pressure (reducing valve), Pa", gt=0.0,
                                            le=40e6)
    clamp_tau_s: float = param(0.1, "time constant of the clamp pressure build-up and release, s", gt=0.0, le=5.0)
    clamp_hold_pressure_pa: float = param(1.0e6, "clamp pressure at which the clamps physically hold the load, Pa",
                                          gt=0.0, le=40e6)
    clamp_leak_pressure_ratio: float = param(0.5, "fed clamp pressure / supply pressure with the 'clamp_leak' fault, 1",
                                             gt=0.0, lt=1.0)
    clamp_leak_tau_s: float = param(5.0, "decay time constant of locked clamp pressure with 'clamp_leak', s", gt=0.0,
                                    le=1000.0)
    b2_set_pa: float = param(3.0e6, "pressure switch B2 makes at or above this clamp pressure, Pa", gt=0.0, le=40e6)
    b2_reset_pa: float = param(2.5e6, "pressure switch B2 opens at or below this clamp pressure (hysteresis), Pa",
                               gt=0.0, le=40e6)
    # Interlock
    b2_on_delay_s: float = param(0.1, "on-delay debounce of B2 in the logic, s", ge=0.0, le=2.0)
    raise_a1_timeout_s: float = param(1.0, "fault if A1 is still made this long after raising starts, s", gt=0.0,
                                      le=10.0)
    lower_timeout_factor: float = param(1.5, "fault if home is not reached within this many nominal lowering times, 1",
                                        gt=1.0, le=5.0)
    home_tolerance_s: float = param(0.05, "A1 counts as home only if the logic's estimate of lowering time left "
                                         "is at most this, s", ge=0.0, le=5.0)
    # Operator over ROS and the automatic sequence
    hold_to_run_window_s: float = param(0.5, "a raise/lower service call keeps the motion for this long, s", gt=0.0,
                                        le=5.0)
    auto_sequence: bool = param(True, "run clamp, raise, hold, lower, release automatically on sim time")
    seq_start_s: float = param(1.0, "sim time at which the automatic sequence clamps, s", ge=0.0, le=3600.0)
    working_height_m: float = param(0.40, "height at which the automatic sequence stops raising, m", gt=0.0, le=5.0)
    seq_hold_s: float = param(10.0, "time the automatic sequence holds at working height, s", ge=0.0, le=3600.0)
    # Fault injection (simulation)
    inject_faults: str = param("", "comma-separated active faults, e.g. 'overload,clamp_leak'; known: "
                               + ", ".join(FAULT_NAMES))
    fault_name: str = param("supply_pressure_loss", "fault toggled by the lift/fault SetBool service",
                            choices=FAULT_NAMES)

    def __post_init__(self) -> None:
        if not self.b2_reset_pa < self.b2_set_pa < self.clamp_supply_pressure_pa:
            raise ValueError(
                f"parameters b2_reset_pa = {self.b2_reset_pa}, b2_set_pa = {self.b2_set_pa}, clamp_supply_pressure_pa "
                f"= {self.clamp_supply_pressure_pa}: must satisfy b2_reset_pa < b2_set_pa < clamp_supply_pressure_pa"
            )
        if self.rod_m >= self.bore_m:
            raise ValueError(f"parameter rod_m = {self.rod_m} must be smaller than bore_m = {self.bore_m}")
        if self.working_height_m > self.stroke_m:
            raise ValueError(
                f"parameter working_height_m = {self.working_height_m} is out of range: must be <= stroke_m "
                f"= {self.stroke_m}"
            )
        parse_fault_list(self.inject_faults)  # raises FaultNameError (a ConfigError) naming the bad fault

    # Derived figures, each from the one formula in :mod:`design`.
    @property
    def piston_area_m2(self) -> float:
        return design.piston_area(self.bore_m)

    @property
    def annulus_area_m2(self) -> float:
        return design.annulus_area(self.bore_m, self.rod_m)

    @property
    def raise_speed_m_s(self) -> float:
        return design.piston_speed(self.supply_flow_m3_s, self.piston_area_m2)

    @property
    def lower_speed_m_s(self) -> float:
        return design.piston_speed(self.supply_flow_m3_s, self.annulus_area_m2)

    @property
    def nominal_raise_s(self) -> float:
        """Full-stroke extension time, s."""
        return self.stroke_m / self.raise_speed_m_s

    @property
    def nominal_lower_s(self) -> float:
        """Full-stroke retraction time, s."""
        return self.stroke_m / self.lower_speed_m_s

    @property
    def clamp_speed_m_s(self) -> float:
        return design.piston_speed(self.clamp_flow_m3_s, self.clamp_count * design.piston_area(self.clamp_bore_m))
