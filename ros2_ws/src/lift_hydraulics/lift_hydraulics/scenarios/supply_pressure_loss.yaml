# Supply pressure lost while raising, and back.
# Expected: from 6 s the load stays where it is (counterbalance valve, drift only) and the clamps
# hold (pilot checks); B1 (the pump delivery switch) open while the pump runs latches "supply lost"
# in the next scan, cancelling the raise; the supply's return at 9 s moves nothing; after a reset
# and a clamp, the lift lowers home and releases (final state UNCLAMPED).
duration: 22.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, fault: supply_pressure_loss, active: true}
  - {t: 9.0, fault: supply_pressure_loss, active: false}
  - {t: 10.0, cmd: reset}
  - {t: 10.5, cmd: clamp}
  - {t: 12.0, cmd: lower}
  - {t: 19.0, cmd: release}
