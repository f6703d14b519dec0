# Range ends together: scan_dt_s 0.1, clamp_leak_tau_s 1 s, clamp_hold_factor 1.106 (least for them),
# b2_reset_pa = 2697218 Pa (the hold fault point rounded up: the least its cross-check accepts),
# clamp_discrepancy_s 0.5. Pair p2_frozen + clamp_leak in ESTOP at height (E-stop from CLAMPED,
# P2 frozen first). B2 now opens only one scan's decay above the need.
# Expected: the B2 channel reports in the scan B2 reads open, before the hold goes.
duration: 16.0
dt: 0.1
params: {clamp_leak_tau_s: 1.0, clamp_hold_factor: 1.106, b2_reset_pa: 2697218.0, clamp_discrepancy_s: 0.5}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, cmd: raise}
  - {t: 7.0, cmd: stop}
  - {t: 7.5, cmd: estop}
  - {t: 9.0, fault: p2_frozen, active: true}
  - {t: 10.0, fault: clamp_leak, active: true}
  - {t: 13.0, cmd: reset}
