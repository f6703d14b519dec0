# Supply pressure lost while raising, and lowering attempted without supply.
# Expected: from 6 s the load stays where it is (the pilot check valve holds it, drift only)
# and the clamps keep holding; lowering without supply cannot reach home, so the lower
# watchdog latches a fault about 11 s after lowering started; after the supply returns and a
# reset, the lift lowers home and releases (final state UNCLAMPED at A1).
duration: 30.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, fault: supply_pressure_loss, active: true}
  - {t: 8.0, cmd: stop}
  - {t: 9.0, cmd: lower}
  - {t: 22.0, fault: supply_pressure_loss, active: false}
  - {t: 23.0, cmd: reset}
  - {t: 24.0, cmd: lower}
  - {t: 28.0, cmd: release}
