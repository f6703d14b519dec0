# Single fault at the defaults: a seal leak begins while the load is held at 0.13 m in HELD (pump off, valve
# centred, after an E-stop and a reset). Nothing feeds the clamps; the hold monitor reports; does the hold stay?
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 14.0, cmd: clamp}
  - {t: 16.0, cmd: lower}
