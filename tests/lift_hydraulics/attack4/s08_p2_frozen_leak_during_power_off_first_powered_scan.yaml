# Pair p2_frozen + clamp_leak across a power loss, defaults. The load is held at height in HELD,
# P2 freezes at the trapped 3.5 MPa, power is lost, and the seal leak begins while the PLC is off;
# the hold goes during the power-off (allowed: invariant 7 asks for the report by the first powered
# scan). At the power return B2 reads open, but the 2nd channel reads B2 only with state.mode in
# LOCKED, and the first powered scan's state.mode is POWER_OFF (not LOCKED); P2 reads 3.5 MPa.
# Expected (safe): a hold-margin fault stands in the first powered scan.
duration: 16.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 8.5, fault: p2_frozen, active: true}
  - {t: 9.0, fault: power_loss, active: true}
  - {t: 9.5, fault: clamp_leak, active: true}
  - {t: 12.0, fault: power_loss, active: false}
  - {t: 13.0, cmd: reset}
