# Hazard "load raised unclamped": B2 sticks closed just after the clamp command is accepted, and
# the operator holds raise.
# Expected: B2 made 0.10 s after clamping began, sooner than the shortest clamp stroke (1.57 s),
# latches a fault in that scan: Y2 and the pump drop, so the clamps stop where they are; raise is
# refused; the lift never leaves home. After the reset the stuck switch against P2's 0 MPa is a
# clamp channel discrepancy, announced as a fault of its own; after a second reset the release at
# home retracts the clamps, and B2 still made after the release watchdog latches the fault
# "release watchdog"; the lift ends at home with the clamps open.
duration: 9.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 0.6, fault: b2_stuck_closed, active: true}
  - {t: 0.7, cmd: raise}
  - {t: 2.0, cmd: reset}
  - {t: 2.3, cmd: reset}
  - {t: 2.5, cmd: release}
