# As s05 at the coarsest scan (scan_dt_s 0.1, its range's high end; clamp_feed_time_s 0.25 and
# home_discrepancy_s 0.2 pass their cross-checks) and ONE lower press: FAULT_LOWERING lasts one
# scan before the unacknowledged discrepancy sends it back to FAULT_HOLD, but one 0.1 s scan of
# YN1 is enough for the line to pass the counterbalance pilot pressure.
# Expected (safe): the load does not move while the clamps (fed 1.75 MPa) do not hold.
duration: 22.0
dt: 0.1
params: {clamp_feed_time_s: 0.25}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 8.5, fault: p2_frozen, active: true}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 12.0, cmd: reset}
  - {t: 12.5, cmd: clamp}
  - {t: 13.0, cmd: lower}
