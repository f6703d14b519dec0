# A1 stuck closed (made) from the start.
# Expected: the raise watchdog latches "raise watchdog: A1 still made 1.0 s after raise
# started" at 4 s; after reset the release is refused because the logic still expects
# lowering time ("lift not at home (A1 made but ... s of lowering expected)"); lowering runs
# until the estimate says home, and only then is the release accepted, with the load back at
# home (position within a few mm). The clamps never release above home.
duration: 12.0
events:
  - {t: 0.0, fault: a1_stuck_closed, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: reset}
  - {t: 7.0, cmd: release}
  - {t: 8.0, cmd: lower}
  - {t: 10.0, cmd: release}
