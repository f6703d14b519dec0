# As a01 at the defaults (leak 5 s, discrepancy 0.2 s): P2 frozen high, then a seal leak in HELD at height.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: p2_frozen, active: true}
  - {t: 10.0, fault: clamp_leak, active: true}
