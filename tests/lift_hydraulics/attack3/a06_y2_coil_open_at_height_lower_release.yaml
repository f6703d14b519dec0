# Single fault: the Y2 coil opens while the load is raised; it is lowered home and released, then clamped
# again: the next clamp must find it (clamp watchdog) and nothing may rise.
duration: 40.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 5.0, fault: y2_coil_open, active: true}
  - {t: 8.0, cmd: stop}
  - {t: 9.0, cmd: lower}
  - {t: 16.0, cmd: release}
  - {t: 19.0, cmd: clamp}
  - {t: 25.0, cmd: raise}
  - {t: 30.0, cmd: reset}
  - {t: 31.0, cmd: clamp}
  - {t: 37.0, cmd: raise}
