# Hazard "supply return moves the clamps": the supply pressure is lost half-way through the clamp
# stroke, and comes back.
# Expected: B1 (the pump delivery switch) open while the pump runs latches "supply lost" in the next
# scan: the clamp command is cancelled, Y2 and the pump drop, the clamps stop where they are; when
# the supply returns nothing moves, through a reset, until the new clamp command; then the clamps
# close and are confirmed.
duration: 8.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 1.0, fault: supply_pressure_loss, active: true}
  - {t: 1.5, fault: supply_pressure_loss, active: false}
  - {t: 3.0, cmd: reset}
  - {t: 4.0, cmd: clamp}
