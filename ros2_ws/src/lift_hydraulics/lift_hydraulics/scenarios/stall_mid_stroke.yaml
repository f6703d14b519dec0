# Hazard "stall mid-stroke not detected": the platform jams (overload) while raising.
# Expected: raising stalls (line pressure at the 4.5 MPa relief, no measured motion) and the stall
# monitor latches a fault 0.5 s after the jam, stopping Y1 and the pump; once the jam is cleared,
# a reset and a clamp, the lift lowers home and releases.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: overload, active: true}
  - {t: 7.0, fault: overload, active: false}
  - {t: 8.0, cmd: reset}
  - {t: 8.5, cmd: clamp}
  - {t: 10.0, cmd: lower}
  - {t: 16.0, cmd: release}
