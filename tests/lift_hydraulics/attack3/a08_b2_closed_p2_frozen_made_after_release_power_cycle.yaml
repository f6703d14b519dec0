# Double fault, both clamp channels stuck made (P2 frozen at the full clamp pressure, B2 stuck closed) while
# clamped at home; the release then vents and opens the clamps physically, the channels still read made.
# Power is cycled (the PLC restarts), a reset, a clamp, a raise: does the load rise with open clamps?
duration: 30.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, fault: p2_frozen, active: true}
  - {t: 4.5, fault: b2_stuck_closed, active: true}
  - {t: 5.0, cmd: release}
  - {t: 9.0, fault: power_loss, active: true}
  - {t: 9.5, fault: power_loss, active: false}
  - {t: 10.0, cmd: reset}
  - {t: 11.0, cmd: clamp}
  - {t: 15.0, cmd: raise}
  - {t: 18.0, cmd: reset}
  - {t: 19.0, cmd: clamp}
  - {t: 23.0, cmd: raise}
