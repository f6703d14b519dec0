# "A leak beginning later": clamp_leak (ratio 0.5) at height is found while fed (FAULT_HOLD, fed 1.75 MPa,
# lowering refused). The seal is "repaired" (fault cleared at 12.0): FAULT_HOLD refills 1.75 -> 3.5 MPa. P2
# freezes at 12.07 in B2's band on the way up (~3.0 MPa: comparator still open, B2 not yet made at 3.2), and the
# leak returns at 12.08 before B2 makes: the pressure decays back towards 1.75 MPa with B2 open. Lower at 17.0.
# Expected (safe): the lowering refused (physically 2.22 MPa < need 2.439 MPa at 17.0, falling to 1.75).
duration: 24.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 7.0, fault: clamp_leak, active: true}
  - {t: 12.0, fault: clamp_leak, active: false}
  - {t: 12.07, fault: p2_frozen, active: true}
  - {t: 12.08, fault: clamp_leak, active: true}
  - {t: 17.0, cmd: lower}
