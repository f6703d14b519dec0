# clamp_leak ratio 0.9 (fed 3.15 MPa, B2 made from above) found while fed at 0.153 m -> FAULT_HOLD; the
# lowering home starts at 10.5 on both channels; b2_chatter begins at 11.0 in FAULT_LOWERING; lower pressed again
# at 11.5 and 12.0 (made or open scan); the chatter stops at 14.0; lower at 14.5.
# Expected: nothing moves unheld; the lowering stops at the first open bounce; home once the chatter stops.
duration: 22.0
params: {clamp_leak_pressure_ratio: 0.9}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 7.0, fault: clamp_leak, active: true}
  - {t: 10.5, cmd: lower}
  - {t: 11.0, fault: b2_chatter, active: true}
  - {t: 11.5, cmd: lower}
  - {t: 12.01, cmd: lower}
  - {t: 14.0, fault: b2_chatter, active: false}
  - {t: 14.5, cmd: lower}
