# Single clamp_leak at the top of its declared range (0.9285714, fed 3.25 MPa, above B2's set point). E-stop
# path as n06. Expected: the refill makes B2 and the lowering home runs held.
duration: 30.0
params: {clamp_leak_pressure_ratio: 0.9285714}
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
