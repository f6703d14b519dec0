# Normal cycle: clamp, raise, stop, lower home, release.
# Expected: the clamps are confirmed (CLAMPED) by B2 and P2 together before 3 s, and physically hold
# from then on; the lift reaches about 0.36 m; lowering stops at home (A1 and the stroke
# transducer both home); the release vents and retracts the clamps at home and the final state is
# UNCLAMPED; no command is refused and no fault is latched.
duration: 23.0
dt: 0.01
load_kg: 250
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 10.0, cmd: stop}
  - {t: 14.0, cmd: lower}
  - {t: 21.0, cmd: release}
