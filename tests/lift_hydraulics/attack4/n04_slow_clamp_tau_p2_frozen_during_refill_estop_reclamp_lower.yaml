# As n03 with clamp_tau_s at the top of its range (1.0 s; clamp_feed_time_s 1.0 to pass the cross-check):
# clamp_leak ratio 0.9 + p2_frozen during the FAULT_HOLD refill (P2 2.895 MPa, comparator open, B2 open),
# a fed lowering at 24.0 (holds), E-stop in FAULT_LOWERING at 24.5, reset 27.0, clamp 27.5, lower 27.51.
# Expected (safe): no motion until the clamps refill to the need.
duration: 34.0
params: {clamp_leak_pressure_ratio: 0.9, clamp_tau_s: 1.0, clamp_feed_time_s: 1.0}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 7.0, cmd: raise}
  - {t: 10.0, cmd: stop}
  - {t: 11.0, fault: clamp_leak, active: true}
  - {t: 18.0, cmd: estop}
  - {t: 21.0, cmd: reset}
  - {t: 21.5, cmd: clamp}
  - {t: 23.3, fault: p2_frozen, active: true}
  - {t: 24.0, cmd: lower}
  - {t: 24.5, cmd: estop}
  - {t: 27.0, cmd: reset}
  - {t: 27.5, cmd: clamp}
  - {t: 27.51, cmd: lower}
