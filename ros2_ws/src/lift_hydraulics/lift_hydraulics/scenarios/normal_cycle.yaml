# Normal cycle: clamp, raise, stop, lower home, release.
# Expected: clamps confirmed (CLAMPED) before 3 s; the lift reaches about 0.36 m; it comes back
# home (A1 made), the clamps release at home and the final state is UNCLAMPED; no command is
# refused and no fault is latched.
duration: 23.0
dt: 0.01
load_kg: 250
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 10.0, cmd: stop}
  - {t: 14.0, cmd: lower}
  - {t: 21.0, cmd: release}
