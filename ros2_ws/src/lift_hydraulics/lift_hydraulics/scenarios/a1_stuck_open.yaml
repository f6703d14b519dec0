# A1 stuck open: home is never seen.
# Expected: lowering reaches the mechanical home but A1 stays open, so the lower watchdog
# latches "lower watchdog: home not reached within 11.0 s" at about 18 s; after reset the
# release is refused with "release refused: lift not at home (A1 open)"; the clamps hold
# throughout.
duration: 23.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 2.9, fault: a1_stuck_open, active: true}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 7.0, cmd: lower}
  - {t: 20.0, cmd: reset}
  - {t: 21.0, cmd: release}
