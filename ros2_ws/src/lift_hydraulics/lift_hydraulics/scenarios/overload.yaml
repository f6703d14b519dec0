# Overload: 4000 kg on the platform (above the 3128 kg stall load) before raising.
# Expected: raising stalls at the 4.5 MPa relief pressure with the load still at home, and the
# stall monitor latches a fault 0.5 s after raise; after the load is removed and a reset, the
# release at home is accepted (both home channels agree) and the clamps open.
duration: 9.0
events:
  - {t: 0.0, fault: overload, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: overload, active: false}
  - {t: 6.0, cmd: reset}
  - {t: 7.0, cmd: release}
