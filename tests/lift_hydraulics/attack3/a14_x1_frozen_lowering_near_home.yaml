# Single fault: X1 freezes at 0.03 m while lowering; the load goes on down to home on the lowering. Then a
# release, reset and release again: the clamps must not open unless the load is physically home.
duration: 25.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 7.0, cmd: lower}
  - {t: 8.1, fault: x1_frozen, active: true}
  - {t: 12.0, cmd: release}
  - {t: 13.0, cmd: reset}
  - {t: 14.0, cmd: release}
  - {t: 16.0, cmd: clamp}
  - {t: 20.0, cmd: lower}
