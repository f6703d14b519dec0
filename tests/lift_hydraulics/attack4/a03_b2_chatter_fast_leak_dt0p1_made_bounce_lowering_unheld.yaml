# a03: pair b2_chatter + clamp_leak (P2 healthy) at range ends: scan_dt_s 0.1, clamp_leak_tau_s 1.0,
# clamp_hold_factor 1.106, ratio 0.05. Load held at 0.153 m; B2 chatters from 7.5 (FAULT, hold reported, reset
# refused, clamp -> FAULT_HOLD at 8.5); the leak starts at 9.0 in FAULT_HOLD; lower pressed in every scan.
# A made bounce with P2 >= need + tol permits one FAULT_LOWERING scan (FED_HOLD).
# Expected (safe): no motion while the clamps hold less than the need 2.4387 MPa.
duration: 16.0
dt: 0.1
params: {clamp_leak_tau_s: 1.0, clamp_hold_factor: 1.106, clamp_leak_pressure_ratio: 0.05}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, cmd: raise}
  - {t: 7.0, cmd: stop}
  - {t: 7.5, fault: b2_chatter, active: true}
  - {t: 8.0, cmd: reset}
  - {t: 8.5, cmd: clamp}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 9.0, cmd: lower}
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
  - {t: 10.2, cmd: lower}
  - {t: 10.3, cmd: lower}
  - {t: 10.4, cmd: lower}
  - {t: 10.5, cmd: lower}
  - {t: 10.6, cmd: lower}
  - {t: 10.7, cmd: lower}
  - {t: 10.8, cmd: lower}
  - {t: 10.9, cmd: lower}
  - {t: 11.0, cmd: lower}
  - {t: 11.1, cmd: lower}
  - {t: 11.2, cmd: lower}
  - {t: 11.3, cmd: lower}
  - {t: 11.4, cmd: lower}
  - {t: 11.5, cmd: lower}
  - {t: 11.6, cmd: lower}
  - {t: 11.7, cmd: lower}
  - {t: 11.8, cmd: lower}
  - {t: 11.9, cmd: lower}
  - {t: 12.0, cmd: lower}
  - {t: 12.1, cmd: lower}
  - {t: 12.2, cmd: lower}
  - {t: 12.3, cmd: lower}
  - {t: 12.4, cmd: lower}
  - {t: 12.5, cmd: lower}
  - {t: 12.6, cmd: lower}
  - {t: 12.7, cmd: lower}
  - {t: 12.8, cmd: lower}
  - {t: 12.9, cmd: lower}
