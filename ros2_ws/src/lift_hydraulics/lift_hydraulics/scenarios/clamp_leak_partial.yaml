# Hazard "partial clamp leak hidden until a stop exposes it": a seal leak that the pump still makes up
# for to 3.15 MPa (clamp_leak_pressure_ratio 0.9), between B2's reset and set points, begins with the
# load clamped at 0.3 m; the next demand is an E-stop there, which stops the pump.
# Expected: B2 and P2 stay made, but 0.2 s after P2 falls below the regulated 3.5 MPa less the
# 0.15 MPa margin (3.35 MPa, 2.8 s into the leak) "clamp pressure low while fed" latches, long before
# the E-stop, with the load up: FAULT_HOLD keeps Y2 and the pump feeding (fed, the clamps hold).
# The E-stop de-energises everything (its category): locked, the leak empties the clamps: B2 opening
# warns of the falling hold margin and "clamp hold margin gone" is reported at 2.68 MPa, before the
# hold is lost at 2.44 MPa (a residual risk of the E-stop, reported). After the repair the reset
# acknowledges the E-stop but not the hold fault (the load is up, unheld): FAULT; a clamp feeds the
# clamps again (FAULT_HOLD), the lift lowers home and settles in FAULT; a reset, a clamp, the release.
duration: 45.0
params: {clamp_leak_pressure_ratio: 0.9}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 9.0, cmd: stop}
  - {t: 10.0, fault: clamp_leak, active: true}
  - {t: 15.0, estop: true}
  - {t: 25.0, fault: clamp_leak, active: false}
  - {t: 26.0, estop: false}
  - {t: 27.0, cmd: reset}
  - {t: 28.0, cmd: clamp}
  - {t: 30.0, cmd: lower}
  - {t: 36.0, cmd: reset}
  - {t: 37.0, cmd: clamp}
  - {t: 42.0, cmd: release}
