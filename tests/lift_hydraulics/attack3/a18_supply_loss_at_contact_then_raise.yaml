# The supply is lost in the scans the clamps touch and the pressure builds; it returns; a raise is pressed
# at once (no clamp, no reset), then reset and raise from HELD, then a clamp and a raise.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 2.1, fault: supply_pressure_loss, active: true}
  - {t: 2.5, fault: supply_pressure_loss, active: false}
  - {t: 2.6, cmd: raise}
  - {t: 4.0, cmd: reset}
  - {t: 4.5, cmd: raise}
  - {t: 6.0, cmd: clamp}
  - {t: 10.0, cmd: raise}
  - {t: 12.0, cmd: stop}
