# Control for s02 (which part is new?): the same pair and events, but P2 freezes at ~2.62 MPa, just
# below the 2.683 MPa hold fault point and above the 2.539 MPa FED_HOLD point. P2 alone then makes
# hold_lost_up true (before the change too), the clamp in FAULT feeds (1.75 MPa < need) and the
# lowering is accepted on the frozen P2.
# Expected (safe): the lowering is refused or stopped before the load moves unclamped.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 10.45, fault: p2_frozen, active: true}
  - {t: 12.0, cmd: reset}
  - {t: 12.5, cmd: clamp}
  - {t: 13.0, cmd: lower}
