# Pair p2_frozen + clamp_leak at range ends: scan_dt_s 0.1 (high end), clamp_leak_tau_s 1 s (low
# end), clamp_hold_factor 1.106 (the least the cross-check accepts for them), leak ratio 0.0005
# (low end). CLAMPED at height, fed; P2 frozen at 3.5 MPa blinds the fed monitor. B2 first reads
# open in the scan at t = 9.3 (2.593 MPa, already below the 2.683 MPa hold fault point); without
# an E-stop CONFIRMATION_LOST reports it in that scan. Here the E-stop is pressed in exactly that
# scan: the E-stop pre-empts the monitors, and the B2 channel of the hold monitor is read only
# with state.mode (CLAMPED) in LOCKED; the hold goes (2.347 MPa) in that scan.
# Expected (safe): a fault stands at t = 9.3.
duration: 12.0
dt: 0.1
params: {clamp_leak_tau_s: 1.0, clamp_hold_factor: 1.106, clamp_leak_pressure_ratio: 0.0005}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, cmd: raise}
  - {t: 7.0, cmd: stop}
  - {t: 8.0, fault: p2_frozen, active: true}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 9.3, cmd: estop}
  - {t: 11.0, cmd: reset}
