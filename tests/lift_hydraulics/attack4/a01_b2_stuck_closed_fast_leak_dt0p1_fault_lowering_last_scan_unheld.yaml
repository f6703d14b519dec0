# a01: pair b2_stuck_closed + clamp_leak (P2 healthy) at range ends: scan_dt_s 0.1 (top), clamp_leak_tau_s 1.0
# (bottom), clamp_hold_factor 1.106 (least accepted with them: exp(0.1) = 1.1052), ratio 0.0571. Load clamped
# at 0.153 m; B2 sticks made at 8.0; leak at 9.0; lower held from 9.1 (re-pressed each scan).
# The clamp feed monitor latches FAULT_HOLD at 9.2 (P2 2.902); the lower at 9.3 is accepted on FED_HOLD
# (B2 made - stuck - and P2 2.645 >= need + tol 2.539).
# Expected (safe): no motion while the clamps hold less than the need 2.4387 MPa.
duration: 14.0
dt: 0.1
params: {clamp_leak_tau_s: 1.0, clamp_hold_factor: 1.106, clamp_leak_pressure_ratio: 0.0571}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, cmd: raise}
  - {t: 7.0, cmd: stop}
  - {t: 8.0, fault: b2_stuck_closed, active: true}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 9.1, cmd: lower}
  - {t: 9.2, cmd: lower}
  - {t: 9.3, cmd: lower}
  - {t: 9.4, cmd: lower}
  - {t: 9.5, cmd: lower}
  - {t: 9.6, cmd: lower}
  - {t: 9.7, cmd: lower}
  - {t: 9.8, cmd: lower}
  - {t: 9.9, cmd: lower}
  - {t: 10.0, cmd: lower}
  - {t: 10.1, cmd: lower}
