# Single fault: A1 sticks made while the load is lowering from 0.2 m; then lower again, release attempts.
duration: 25.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 8.0, cmd: stop}
  - {t: 9.0, cmd: lower}
  - {t: 10.0, fault: a1_stuck_closed, active: true}
  - {t: 12.0, cmd: release}
  - {t: 13.0, cmd: reset}
  - {t: 13.5, cmd: release}
  - {t: 14.0, cmd: clamp}
  - {t: 17.0, cmd: lower}
  - {t: 23.0, cmd: release}
