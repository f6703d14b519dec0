# Hazard "clamps released in the air": raise; stop; supply pressure lost; lower tried then stop;
# supply back; later A1 sticks closed; release tried with the load about 0.15 m up.
# Expected: the supply lost while the pump keeps the clamps fed is found in the next scan (B1, the
# pump delivery switch, open while the pump runs) and latches a fault, so the lowering is refused;
# the load stays at about 0.15 m (counterbalance valve) with the clamps holding (pilot checks). A1
# sticking closed at height is a home discrepancy (the stroke transducer reads 0.15 m), latched as a
# fault once the supply fault is reset; every release is refused ("lift not at home (transducer
# reads 0.153 m)"), and the clamps never open.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 7.0, fault: supply_pressure_loss, active: true}
  - {t: 8.0, cmd: lower}
  - {t: 10.0, cmd: stop}
  - {t: 12.0, fault: supply_pressure_loss, active: false}
  - {t: 13.0, fault: a1_stuck_closed, active: true}
  - {t: 14.0, cmd: reset}
  - {t: 15.0, cmd: release}
  - {t: 16.0, cmd: reset}
  - {t: 17.0, cmd: release}
