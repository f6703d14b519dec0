# Overload: 4000 kg on the platform.
# Expected: raising stalls at the relief pressure 4.5 MPa with the load still at home, A1 stays
# made and the raise watchdog latches a fault at 4 s; after the load is removed and a reset, the
# release is refused until the logic's height estimate is lowered away (lower), then accepted.
duration: 11.0
events:
  - {t: 0.0, fault: overload, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: overload, active: false}
  - {t: 6.0, cmd: reset}
  - {t: 7.0, cmd: release}
  - {t: 8.0, cmd: lower}
  - {t: 10.0, cmd: release}
