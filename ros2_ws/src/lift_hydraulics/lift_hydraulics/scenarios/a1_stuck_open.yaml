# A1 stuck open at height: home is never seen by A1.
# Expected: lowering goes on past A1's switch point (home needs both channels) until the stroke
# transducer reads clearly below it while A1 stays open: the home discrepancy latches a fault
# with the load at home; the release is refused ("lift not at home (A1 open)"); the clamps hold
# throughout.
duration: 14.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, cmd: stop}
  - {t: 5.5, fault: a1_stuck_open, active: true}
  - {t: 6.0, cmd: lower}
  - {t: 11.0, cmd: reset}
  - {t: 12.0, cmd: release}
