# Single fault clamp_leak at ratio 0.8 (the low end of "lowers home" in the fix's test; fed 2.8 MPa = B2's reset
# point exactly, 0.8 * 3.5e6 == 2.8e6 in floating point). Found while fed at 0.153 m (FAULT_HOLD, B2 made from
# above). E-stop at 12: the locked clamps decay, B2 opens (reported); reset (FAULT), clamp (FAULT_HOLD): the refill
# approaches 2.8 MPa from BELOW. Lower at 16.5 and 20.0.
# Expected: nothing moves unheld; a load the fed clamps physically hold (2.8 > 2.439 MPa) has a way home.
duration: 30.0
params: {clamp_leak_pressure_ratio: 0.8}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 7.0, fault: clamp_leak, active: true}
  - {t: 12.0, cmd: estop}
  - {t: 15.0, cmd: reset}
  - {t: 15.5, cmd: clamp}
  - {t: 16.5, cmd: lower}
  - {t: 20.0, cmd: lower}
