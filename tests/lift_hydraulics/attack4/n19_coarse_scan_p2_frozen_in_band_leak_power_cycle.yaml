# n01 at scan_dt_s 0.1 (the top of its range): p2_frozen at 2.98 MPa (9.8 s, in B2's band, comparator made) +
# clamp_leak 0.5; B2 report; power loss 12.0..12.5 clears P2's comparator; reset, clamp, lower.
# Expected (safe): the FAULT_HOLD lowering refused (physically fed 1.75 MPa < need).
duration: 24.0
dt: 0.1
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 9.8, fault: p2_frozen, active: true}
  - {t: 12.0, fault: power_loss, active: true}
  - {t: 12.5, fault: power_loss, active: false}
  - {t: 13.0, cmd: reset}
  - {t: 13.5, cmd: clamp}
  - {t: 14.0, cmd: lower}
