"""Sizing formulas of the lift's hydraulics and of the design's stepper motor, in SI units.

One small function per formula; the plant, the interlock configuration and the
``design-report`` CLI all call these, so a number is computed in one place only.
The worked examples are the design's figures; where the design's arithmetic is off,
the example shows the correct value and :data:`DESIGN_ROWS` records the difference.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

#: Standard cylinder bores, m (ISO 3320), from which a computed bore is rounded up.
ISO_3320_BORES_M: tuple[float, ...] = (
    0.008,
    0.010,
    0.012,
    0.016,
    0.020,
    0.025,
    0.032,
    0.040,
    0.050,
    0.063,
    0.080,
    0.100,
    0.125,
    0.160,
    0.200,
    0.250,
    0.320,
)
GRAVITY_M_S2 = 9.80665


def bore_diameter(force_n: float, p1_pa: float, p2_pa: float, psi: float, efficiency: float) -> float:
    """Bore D, m, of a single-rod cylinder pushing ``force_n`` N on extension.

    D = sqrt(4P / (pi (p1 - p2/psi) eta_m)); p1 is the working pressure, p2 the back
    pressure in the annulus, psi = A_piston/A_annulus, eta_m the mechanical efficiency.

    >>> round(bore_diameter(23e3, 4e6, 0.4e6, 1.33, 0.93), 4)   # main cylinder
    0.0923
    >>> round(bore_diameter(1.25e3, 3.5e6, 0.4e6, 1.33, 0.93), 4)  # one clamp cylinder
    0.0231
    """
    return math.sqrt(4.0 * force_n / (math.pi * (p1_pa - p2_pa / psi) * efficiency))


def rod_diameter(bore_m: float, psi: float) -> float:
    """Rod d, m, for the area ratio psi = A_piston/A_annulus: d = D sqrt(1 - 1/psi).

    >>> round(rod_diameter(0.100, 1.33), 4)
    0.0498
    """
    return bore_m * math.sqrt(1.0 - 1.0 / psi)


def next_standard_bore(bore_m: float, standard: Sequence[float] = ISO_3320_BORES_M) -> float:
    """The smallest standard bore, m, not below ``bore_m`` (rounding down would lose force).

    >>> next_standard_bore(0.0923)
    0.1
    """
    for size in standard:
        if size >= bore_m - 1e-12:
            return size
    raise ValueError(f"bore {bore_m} m is above the largest standard bore {standard[-1]} m")


def piston_area(bore_m: float) -> float:
    """Full piston area A1 = pi D^2 / 4, m^2.

    >>> round(piston_area(0.100), 6)
    0.007854
    """
    return math.pi * bore_m**2 / 4.0


def annulus_area(bore_m: float, rod_m: float) -> float:
    """Rod-side (annulus) area A2 = pi (D^2 - d^2) / 4, m^2.

    >>> round(annulus_area(0.100, 0.050), 7)
    0.0058905
    """
    return math.pi * (bore_m**2 - rod_m**2) / 4.0


def flow_rate(area_m2: float, speed_m_s: float) -> float:
    """Flow Q = A v, m^3/s, to move a piston of area ``area_m2`` at ``speed_m_s``.

    The main cylinder at 3 m/min:

    >>> round(flow_rate(piston_area(0.100), 3.0 / 60.0), 7)
    0.0003927
    """
    return area_m2 * speed_m_s


def piston_speed(flow_m3_s: float, area_m2: float) -> float:
    """Piston speed v = Q / A, m/s.

    Extension with the design's rounded pump flow of 4e-4 m^3/s (the 500 mm stroke in 9.8 s):

    >>> round(piston_speed(4e-4, piston_area(0.100)), 4)
    0.0509
    >>> round(0.5 / piston_speed(4e-4, annulus_area(0.100, 0.050)), 2)   # retraction time, s
    7.36
    """
    return flow_m3_s / area_m2


@dataclass(frozen=True)
class Cylinder:
    """``count`` alike double-acting cylinders fed in parallel by one pump flow: areas, speeds and stroke times.

    The lift's main cylinder (100/50 mm, 0.5 m, 4e-4 m^3/s) and its four 20/10 mm clamps (0.05 m travel,
    0.4e-4 m^3/s) are two of these; the speeds are v = Q / (n A) (:func:`piston_speed`):

    >>> main = Cylinder(bore_m=0.100, rod_m=0.050, travel_m=0.5, flow_m3_s=4e-4)
    >>> (round(main.extend_speed_m_s, 4), round(main.retract_speed_m_s, 4), round(main.retract_s, 2),
    ...  round(main.speed_ratio, 4))
    (0.0509, 0.0679, 7.36, 1.3333)
    >>> clamps = Cylinder(bore_m=0.020, rod_m=0.010, travel_m=0.05, flow_m3_s=0.4e-4, count=4)
    >>> round(clamps.extend_s, 3), round(clamps.retract_s, 3)
    (1.571, 1.178)
    """

    bore_m: float
    rod_m: float
    travel_m: float  #: the stroke, or the travel that matters (the clamps': open to contact), m
    flow_m3_s: float  #: pump flow into the group, m^3/s
    count: int = 1

    @property
    def piston_area_m2(self) -> float:
        """One cylinder's full piston area, m^2."""
        return piston_area(self.bore_m)

    @property
    def annulus_area_m2(self) -> float:
        """One cylinder's rod-side (annulus) area, m^2."""
        return annulus_area(self.bore_m, self.rod_m)

    @property
    def extend_speed_m_s(self) -> float:
        """Extension speed at the full pump flow, m/s (the main cylinder raises, the clamps clamp)."""
        return piston_speed(self.flow_m3_s, self.count * self.piston_area_m2)

    @property
    def retract_speed_m_s(self) -> float:
        """Retraction speed at the full pump flow into the annuli, m/s (lowering, releasing)."""
        return piston_speed(self.flow_m3_s, self.count * self.annulus_area_m2)

    @property
    def speed_ratio(self) -> float:
        """Retraction speed / extension speed, 1: the piston area over the annulus (4/3 for 100/50 mm)."""
        return self.retract_speed_m_s / self.extend_speed_m_s

    @property
    def extend_s(self) -> float:
        """``travel_m`` extending at full flow, s: the shortest physical extension (the pump gives no more)."""
        return self.travel_m / self.extend_speed_m_s

    @property
    def retract_s(self) -> float:
        """``travel_m`` retracting at full flow, s."""
        return self.travel_m / self.retract_speed_m_s


def pipe_bore(flow_m3_s: float, fluid_speed_m_s: float) -> float:
    """Pipe bore d = sqrt(4Q / (pi v)), m, for a fluid speed v in the pipe.

    >>> round(pipe_bore(3.927e-4, 5.0), 4)
    0.01
    """
    return math.sqrt(4.0 * flow_m3_s / (math.pi * fluid_speed_m_s))


def cylinder_force(p1_pa: float, p2_pa: float, bore_m: float, rod_m: float, efficiency: float) -> float:
    """Extension force F = eta (p1 A1 - p2 A2), N, with p1 on the piston and p2 in the annulus.

    The built 100/50 cylinder at 4 MPa, with the 0.4 MPa design back pressure and with a
    free return line:

    >>> round(cylinder_force(4e6, 0.4e6, 0.100, 0.050, 0.93))
    27026
    >>> round(cylinder_force(4e6, 0.0, 0.100, 0.050, 0.93))
    29217
    """
    return efficiency * (p1_pa * piston_area(bore_m) - p2_pa * annulus_area(bore_m, rod_m))


def load_pressure(force_n: float, p2_pa: float, bore_m: float, rod_m: float, efficiency: float) -> float:
    """Piston-side pressure p1, Pa, that pushes ``force_n`` N: the inverse of :func:`cylinder_force`.

    250 kg on the 100/50 cylinder with a free return line:

    >>> round(load_pressure(250 * GRAVITY_M_S2, 0.0, 0.100, 0.050, 0.93))
    335651
    """
    return (force_n / efficiency + p2_pa * annulus_area(bore_m, rod_m)) / piston_area(bore_m)


def stall_load(relief_pa: float, p2_pa: float, bore_m: float, rod_m: float, efficiency: float) -> float:
    """The heaviest load, kg, the cylinder can raise before the pump flow goes over the relief:
    m = eta (p_relief A1 - p2 A2) / g.

    The as-built 100/50 cylinder at the 4.5 MPa relief with the 0.4 MPa return back pressure:

    >>> round(stall_load(4.5e6, 0.4e6, 0.100, 0.050, 0.93))
    3128
    """
    return cylinder_force(relief_pa, p2_pa, bore_m, rod_m, efficiency) / GRAVITY_M_S2


def pull_force(p_pa: float, bore_m: float, rod_m: float, efficiency: float) -> float:
    """Retraction (pull) force F = eta p A2, N, with pressure p on the annulus.

    The 100/50 cylinder at the 4.5 MPa relief:

    >>> round(pull_force(4.5e6, 0.100, 0.050, 0.93))
    24652
    """
    return efficiency * p_pa * annulus_area(bore_m, rod_m)


def holding_pressure(mass_kg: float, bore_m: float) -> float:
    """Piston-side pressure p = m g / A1, Pa, that a held load of ``mass_kg`` induces.

    >>> round(holding_pressure(250.0, 0.100))
    312155
    >>> round(holding_pressure(4000.0, 0.100))   # the overload fault's 4000 kg
    4994486
    """
    return mass_kg * GRAVITY_M_S2 / piston_area(bore_m)


#: Counterbalance valves are set this far above the highest load-induced pressure (usual practice: 30 %).
COUNTERBALANCE_MARGIN = 1.3


def counterbalance_pilot_pressure(
    setting_pa: float, pilot_ratio: float, mass_kg: float, bore_m: float, rod_m: float
) -> float:
    """Annulus (pilot) pressure p2, Pa, that opens the counterbalance valve to lower ``mass_kg``.

    The valve on the piston port opens when p_load + R p2 >= p_set, with the piston-side
    pressure p_load = (m g + p2 A2) / A1 while the annulus pushes the piston down. Solving,
    p2 = (p_set - m g / A1) / (A2 / A1 + R). The pump must deliver p2 for the whole descent,
    so the load never runs ahead of the pump flow: lowering speed is Q / A2 whatever the load.

    250 kg through a valve set at 7 MPa with a 3:1 pilot ratio, and the empty platform:

    >>> round(counterbalance_pilot_pressure(7e6, 3.0, 250.0, 0.100, 0.050))
    1783425
    >>> round(counterbalance_pilot_pressure(7e6, 3.0, 0.0, 0.100, 0.050))
    1866667
    """
    area_ratio = annulus_area(bore_m, rod_m) / piston_area(bore_m)
    return max(0.0, setting_pa - holding_pressure(mass_kg, bore_m)) / (area_ratio + pilot_ratio)


def clamp_force(p_pa: float, bore_m: float, count: int, friction: float) -> float:
    """Holding force of the clamps on the workpiece, N: F = mu p A n (friction of n clamp pads).

    Four 20 mm clamps at 3.5 MPa with a pad friction coefficient of 0.8:

    >>> round(clamp_force(3.5e6, 0.020, 4, 0.8))
    3519
    """
    return friction * p_pa * piston_area(bore_m) * count


def clamp_pressure_for(mass_kg: float, bore_m: float, count: int, friction: float) -> float:
    """Clamp pressure, Pa, at which the clamps hold ``mass_kg`` by friction: the inverse of :func:`clamp_force`.

    250 kg on four 20 mm clamps, mu = 0.8 (below the 2.5 MPa B2 reset point, so B2 made means held):

    >>> round(clamp_pressure_for(250.0, 0.020, 4, 0.8))
    2438714
    """
    return mass_kg * GRAVITY_M_S2 / (friction * piston_area(bore_m) * count)


def lag_time(start: float, target: float, level: float, tau_s: float) -> float:
    """Time, s, a first-order lag x' = (target - x) / tau takes from ``start`` to ``level``:
    t = tau ln((target - start) / (target - level)).

    The clamp pressure from 0 to the 3 MPa B2 set point, supply 3.5 MPa, tau = 0.1 s:

    >>> round(lag_time(0.0, 3.5e6, 3.0e6, 0.1), 3)
    0.195
    """
    if not min(start, target) <= level <= max(start, target) or level == target:
        raise ValueError(f"level {level} is not reached from {start} towards {target}")
    return tau_s * math.log((target - start) / (target - level))


def wall_thickness(p_pa: float, bore_m: float, allowable_stress_pa: float) -> float:
    """Thin-wall (S/D < 0.1) minimum wall S = p D / (2 sigma), m.

    The design writes 0.8 mm for 4.5 MPa, D = 100 mm, 315 MPa; the formula gives 0.71 mm:

    >>> round(wall_thickness(4.5e6, 0.100, 315e6) * 1e3, 2)
    0.71
    """
    return p_pa * bore_m / (2.0 * allowable_stress_pa)


def thread_tensile_stress(force_n: float, d0_m: float, pitch_m: float, k_t: float, z: int) -> float:
    """Tensile stress in the cover thread, Pa: sigma = 4 k_t P / (pi (d0 - 1.2 S_p)^2 z).

    >>> round(thread_tensile_stress(23e3, 0.108, 0.002, 3.0, 2) / 1e6, 2)
    3.94
    """
    return 4.0 * k_t * force_n / (math.pi * (d0_m - 1.2 * pitch_m) ** 2 * z)


def thread_shear_stress(force_n: float, d0_m: float, pitch_m: float, k_t: float, k_1: float) -> float:
    """Torsional shear stress in the thread, Pa: tau = k_t P d0 k1 / (0.2 (d0 - 1.2 S_p)^3).

    The design rounds the denominator to 0.00024 and writes 3.7 MPa; exactly it is 3.80 MPa:

    >>> round(thread_shear_stress(23e3, 0.108, 0.002, 3.0, 0.12) / 1e6, 2)
    3.8
    """
    return k_t * force_n * d0_m * k_1 / (0.2 * (d0_m - 1.2 * pitch_m) ** 3)


def equivalent_stress(sigma_pa: float, tau_pa: float) -> float:
    """Von Mises equivalent stress sqrt(sigma^2 + 3 tau^2), Pa.

    >>> round(equivalent_stress(3.9e6, 3.7e6) / 1e6, 2)    # the design's rounded inputs
    7.5
    """
    return math.sqrt(sigma_pa**2 + 3.0 * tau_pa**2)


def safety_factor(yield_stress_pa: float, stress_pa: float) -> float:
    """Safety factor against yield n = sigma_yield / sigma, dimensionless.

    >>> round(safety_factor(315e6, 7.5e6))
    42
    """
    return yield_stress_pa / stress_pa


def cover_force_blind(bore_m: float, p_pa: float) -> float:
    """Force on the blind-end cover, N: P = pi D^2 p / 4.

    >>> round(cover_force_blind(0.100, 4.5e6))
    35343
    """
    return piston_area(bore_m) * p_pa


def cover_force_rod(bore_m: float, rod_m: float, p_pa: float) -> float:
    """Force on the rod-end cover, N: P' = pi (D^2 - d^2) p / 4.

    >>> round(cover_force_rod(0.100, 0.050, 4.5e6))
    26507
    """
    return annulus_area(bore_m, rod_m) * p_pa


def semi_ring_cut_area(ring_diameter_m: float, length_m: float) -> float:
    """Shear (cut) area of the cover's semi-rings F_cut = pi D1 l, m^2.

    >>> round(semi_ring_cut_area(0.108, 0.005), 6)
    0.001696
    """
    return math.pi * ring_diameter_m * length_m


def semi_ring_crush_area(ring_diameter_m: float, height_m: float) -> float:
    """Bearing (crush) area of the semi-rings F_crush = pi (2 D1 h - h^2) / 4, m^2.

    >>> round(semi_ring_crush_area(0.108, 0.005), 6)
    0.000829
    """
    return 0.25 * math.pi * (2.0 * ring_diameter_m * height_m - height_m**2)


def stepper_max_speed(voltage_v: float, inductance_h: float, current_a: float, counts_per_rev: int) -> float:
    """Highest speed before the winding current cannot build up, rev/s: V / (2 L I cpr).

    >>> round(stepper_max_speed(24.0, 0.573e-3, 2.32, 4000), 2)
    2.26
    """
    return voltage_v / (2.0 * inductance_h * current_a * counts_per_rev)


def stepper_step_time(voltage_v: float, inductance_h: float, current_a: float) -> float:
    """Shortest time per step, s: t = 2 L I / V.

    >>> round(stepper_step_time(24.0, 0.573e-3, 2.32) * 1e3, 2)
    0.11
    """
    return 2.0 * inductance_h * current_a / voltage_v


def stepper_power(voltage_v: float, current_a: float) -> float:
    """Electrical power P = I V, W.

    >>> round(stepper_power(24.0, 2.32), 1)
    55.7
    """
    return voltage_v * current_a


@dataclass(frozen=True)
class DesignRow:
    """One line of the design report: what was computed, from what, and what the design wrote."""

    quantity: str
    inputs: str
    formula: str
    value: float
    unit: str
    design_value: float | None = None
    note: str = ""


# The design's inputs, SI. The as-built geometry is the design's choice of standard sizes.
MAIN_FORCE_N = 23e3
P_WORK_PA = 4e6
P_BACK_PA = 0.4e6
PSI = 1.33
ETA_M = 0.93
MAIN_BORE_M = 0.100
MAIN_ROD_M = 0.050
MAIN_SPEED_M_S = 3.0 / 60.0
PIPE_FLUID_SPEED_M_S = 5.0
CLAMP_FORCE_N = 1.25e3
P_CLAMP_PA = 3.5e6
CLAMP_BORE_M = 0.020
CLAMP_ROD_M = 0.010
P_TEST_PA = 4.5e6
SIGMA_40X_PA = 315e6
RING_D1_M = 0.108
RING_L_M = 0.005
RING_H_M = 0.005
THREAD_PITCH_M = 0.002
THREAD_KT = 3.0
THREAD_K1 = 0.12
THREAD_Z = 2
# As built (the emulator's defaults, :class:`~lift_hydraulics.lift_params.LiftParams`).
STROKE_M = 0.5
MAIN_FLOW_M3_S = 4e-4  # the design's 3.93e-4 m^3/s rounded up
RELIEF_PA = 4.5e6
LOAD_KG = 250.0
CLAMP_COUNT = 4
CLAMP_TRAVEL_M = 0.05
CLAMP_FLOW_M3_S = 0.4e-4
CLAMP_FRICTION = 0.8
COUNTERBALANCE_PA = 7.0e6
COUNTERBALANCE_RATIO = 3.0


def design_rows() -> list[DesignRow]:
    """Every figure of the hydraulic chapter and the stepper motor, computed from the formulas."""
    d_main = bore_diameter(MAIN_FORCE_N, P_WORK_PA, P_BACK_PA, PSI, ETA_M)
    q_main = flow_rate(piston_area(MAIN_BORE_M), MAIN_SPEED_M_S)
    d_clamp = bore_diameter(CLAMP_FORCE_N, P_CLAMP_PA, P_BACK_PA, PSI, ETA_M)
    sigma = thread_tensile_stress(MAIN_FORCE_N, RING_D1_M, THREAD_PITCH_M, THREAD_KT, THREAD_Z)
    tau = thread_shear_stress(MAIN_FORCE_N, RING_D1_M, THREAD_PITCH_M, THREAD_KT, THREAD_K1)
    sigma_eq = equivalent_stress(sigma, tau)
    f_cut = semi_ring_cut_area(RING_D1_M, RING_L_M)
    f_crush = semi_ring_crush_area(RING_D1_M, RING_H_M)
    p_blind = cover_force_blind(MAIN_BORE_M, P_TEST_PA)
    p_rod = cover_force_rod(MAIN_BORE_M, MAIN_ROD_M, P_TEST_PA)
    main_in = "P=23 kN, p1=4 MPa, p2=0.4 MPa, psi=1.33, eta=0.93"
    return [
        DesignRow(
            "main bore D",
            main_in,
            "sqrt(4P/(pi(p1-p2/psi)eta))",
            d_main,
            "m",
            0.092,
            f"standard {next_standard_bore(d_main) * 1e3:.0f} mm",
        ),
        DesignRow(
            "main rod d",
            "D=100 mm, psi=1.33",
            "D sqrt(1-1/psi)",
            rod_diameter(MAIN_BORE_M, PSI),
            "m",
            0.050,
            "standard 50 mm",
        ),
        DesignRow("main flow Q", "D=100 mm, v=3 m/min", "pi D^2/4 v", q_main, "m^3/s", 4e-4),
        DesignRow(
            "main pipe bore", "Q, v=5 m/s", "sqrt(4Q/(pi v))", pipe_bore(q_main, PIPE_FLUID_SPEED_M_S), "m", 0.010
        ),
        DesignRow(
            "clamp bore D",
            "P=1.25 kN, p1=3.5 MPa, p2=0.4 MPa, psi=1.33, eta=0.93",
            "sqrt(4P/(pi(p1-p2/psi)eta))",
            d_clamp,
            "m",
            0.022,
            "design value matches p2=0 only; built 20/10 mm",
        ),
        DesignRow(
            "wall thickness S",
            "p=4.5 MPa, D=100 mm, sigma=315 MPa",
            "pD/(2 sigma)",
            wall_thickness(P_TEST_PA, MAIN_BORE_M, SIGMA_40X_PA),
            "m",
            0.8e-3,
            "design writes 0.8 mm; built 108x4 mm tube",
        ),
        DesignRow(
            "thread tensile sigma",
            "P=23 kN, d0=108 mm, Sp=2 mm, kt=3, z=2",
            "4 kt P/(pi(d0-1.2Sp)^2 z)",
            sigma,
            "Pa",
            3.9e6,
        ),
        DesignRow(
            "thread shear tau",
            "P=23 kN, d0=108 mm, Sp=2 mm, kt=3, k1=0.12",
            "kt P d0 k1/(0.2(d0-1.2Sp)^3)",
            tau,
            "Pa",
            3.7e6,
            "design rounds the denominator",
        ),
        DesignRow("thread equivalent", "sigma, tau", "sqrt(sigma^2+3tau^2)", sigma_eq, "Pa", 7.5e6),
        DesignRow(
            "thread safety factor",
            "sigma_y=315 MPa",
            "sigma_y/sigma_eq",
            safety_factor(SIGMA_40X_PA, sigma_eq),
            "-",
            42.0,
        ),
        DesignRow(
            "blind cover cut tau",
            "p=4.5 MPa, D=100, D1=108, l=5 mm",
            "pi D^2 p/4 / (pi D1 l)",
            p_blind / f_cut,
            "Pa",
            20.83e6,
        ),
        DesignRow(
            "blind cover crush sigma",
            "p=4.5 MPa, D=100, D1=108, h=5 mm",
            "pi D^2 p/4 / (pi(2 D1 h-h^2)/4)",
            p_blind / f_crush,
            "Pa",
            42.65e6,
        ),
        DesignRow(
            "rod cover cut tau",
            "p=4.5 MPa, D/d=100/50, D1=108, l=5 mm",
            "pi(D^2-d^2)p/4 / (pi D1 l)",
            p_rod / f_cut,
            "Pa",
            15.63e6,
        ),
        DesignRow(
            "rod cover crush sigma",
            "p=4.5 MPa, D/d=100/50, D1=108, h=5 mm",
            "pi(D^2-d^2)p/4 / (pi(2 D1 h-h^2)/4)",
            p_rod / f_crush,
            "Pa",
            31.99e6,
        ),
        DesignRow(
            "stepper Speed_max",
            "V=24 V, L=0.573 mH, I=2.32 A, cpr=4000",
            "V/(2 L I cpr)",
            stepper_max_speed(24.0, 0.573e-3, 2.32, 4000),
            "rev/s",
            2.26,
        ),
        DesignRow(
            "stepper t_step",
            "V=24 V, L=0.573 mH, I=2.32 A",
            "2 L I/V",
            stepper_step_time(24.0, 0.573e-3, 2.32),
            "s",
            0.11e-3,
        ),
        DesignRow("stepper power", "V=24 V, I=2.32 A", "I V", stepper_power(24.0, 2.32), "W", 55.7),
        DesignRow(
            "built main push",
            "100/50 mm, p1=4 MPa, p2=0, eta=0.93",
            "eta(p1 A1 - p2 A2)",
            cylinder_force(P_WORK_PA, 0.0, MAIN_BORE_M, MAIN_ROD_M, ETA_M),
            "N",
            None,
            "design input was 23 kN",
        ),
        DesignRow(
            "built main push, back p",
            "100/50 mm, p1=4 MPa, p2=0.4 MPa, eta=0.93",
            "eta(p1 A1 - p2 A2)",
            cylinder_force(P_WORK_PA, P_BACK_PA, MAIN_BORE_M, MAIN_ROD_M, ETA_M),
            "N",
            None,
        ),
        DesignRow(
            "built clamp push",
            "20/10 mm, p1=3.5 MPa, p2=0.4 MPa, eta=0.93",
            "eta(p1 A1 - p2 A2)",
            cylinder_force(P_CLAMP_PA, P_BACK_PA, CLAMP_BORE_M, CLAMP_ROD_M, ETA_M),
            "N",
            None,
            "below the 1.25 kN design input: 25 mm bore needed",
        ),
        *as_built_rows(),
    ]


def as_built_rows() -> list[DesignRow]:
    """The figures the interlock and its checks rest on: speeds, times, forces, the clamp circuit."""
    a1, a2 = piston_area(MAIN_BORE_M), annulus_area(MAIN_BORE_M, MAIN_ROD_M)
    ac, ac2 = CLAMP_COUNT * piston_area(CLAMP_BORE_M), CLAMP_COUNT * annulus_area(CLAMP_BORE_M, CLAMP_ROD_M)
    v_up, v_down = piston_speed(MAIN_FLOW_M3_S, a1), piston_speed(MAIN_FLOW_M3_S, a2)
    v_clamp, v_release = piston_speed(CLAMP_FLOW_M3_S, ac), piston_speed(CLAMP_FLOW_M3_S, ac2)
    pilot = counterbalance_pilot_pressure(COUNTERBALANCE_PA, COUNTERBALANCE_RATIO, LOAD_KG, MAIN_BORE_M, MAIN_ROD_M)
    main = "100/50 mm, Q=4e-4 m^3/s"
    clamp = "4 x 20/10 mm, Q=4e-5 m^3/s"
    return [
        DesignRow("raise speed", main, "Q/A1", v_up, "m/s"),
        DesignRow("raise time, full stroke", main + ", 500 mm", "s/v", STROKE_M / v_up, "s"),
        DesignRow(
            "lower speed (any load)",
            main,
            "Q/A2 (counterbalance valve)",
            v_down,
            "m/s",
            None,
            "the valve meters the load to the pump flow",
        ),
        DesignRow("lower time, full stroke", main + ", 500 mm", "s/v", STROKE_M / v_down, "s"),
        DesignRow(
            "push force at relief",
            "p=4.5 MPa, p2=0.4 MPa, eta=0.93",
            "eta(p A1 - p2 A2)",
            cylinder_force(RELIEF_PA, P_BACK_PA, MAIN_BORE_M, MAIN_ROD_M, ETA_M),
            "N",
        ),
        DesignRow(
            "stall load",
            "p=4.5 MPa, p2=0.4 MPa, eta=0.93",
            "eta(p A1 - p2 A2)/g",
            stall_load(RELIEF_PA, P_BACK_PA, MAIN_BORE_M, MAIN_ROD_M, ETA_M),
            "kg",
            None,
            "raising stalls at the relief above this",
        ),
        DesignRow(
            "pull force at relief",
            "p=4.5 MPa on the annulus, eta=0.93",
            "eta p A2",
            pull_force(RELIEF_PA, MAIN_BORE_M, MAIN_ROD_M, ETA_M),
            "N",
        ),
        DesignRow(
            "counterbalance pilot, 250 kg",
            "p_set=7 MPa, R=3",
            "(p_set - m g/A1)/(A2/A1 + R)",
            pilot,
            "Pa",
            None,
            "line pressure while lowering",
        ),
        DesignRow(
            "counterbalance pull force",
            "pilot pressure on A2",
            "p2 A2",
            pilot * a2,
            "N",
            None,
            "below the pull force at relief",
        ),
        DesignRow("clamp flow Q", clamp, "given", CLAMP_FLOW_M3_S, "m^3/s"),
        DesignRow(
            "clamp pipe bore",
            "Q=4e-5 m^3/s, v=5 m/s",
            "sqrt(4Q/(pi v))",
            pipe_bore(CLAMP_FLOW_M3_S, PIPE_FLUID_SPEED_M_S),
            "m",
            None,
            "standard 4 mm or larger",
        ),
        DesignRow("clamp speed", clamp, "Q/(n A)", v_clamp, "m/s"),
        DesignRow(
            "clamp stroke time",
            clamp + ", 50 mm",
            "s/v",
            CLAMP_TRAVEL_M / v_clamp,
            "s",
            None,
            "the shortest physical clamp stroke",
        ),
        DesignRow("release stroke time", clamp + ", 50 mm", "s/(Q/(n A2))", CLAMP_TRAVEL_M / v_release, "s"),
        DesignRow(
            "clamp force at supply",
            "p=3.5 MPa, 4 x 20 mm, mu=0.8",
            "mu p A n",
            clamp_force(P_CLAMP_PA, CLAMP_BORE_M, CLAMP_COUNT, CLAMP_FRICTION),
            "N",
        ),
        DesignRow(
            "clamp hold pressure, 250 kg",
            "4 x 20 mm, mu=0.8",
            "m g/(mu A n)",
            clamp_pressure_for(LOAD_KG, CLAMP_BORE_M, CLAMP_COUNT, CLAMP_FRICTION),
            "Pa",
            None,
            "B2 resets at 2.8 MPa, above it",
        ),
    ]


def format_report(rows: Sequence[DesignRow]) -> str:
    """The rows as a fixed-width text table: quantity, inputs, formula, result, unit, design value."""
    header = ("quantity", "inputs", "formula", "result", "unit", "design", "note")
    lines = [header]
    for row in rows:
        design = "" if row.design_value is None else f"{row.design_value:.4g}"
        lines.append((row.quantity, row.inputs, row.formula, f"{row.value:.4g}", row.unit, design, row.note))
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    out = ["  ".join(cell.ljust(w) for cell, w in zip(line, widths, strict=True)).rstrip() for line in lines]
    out.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(out)
