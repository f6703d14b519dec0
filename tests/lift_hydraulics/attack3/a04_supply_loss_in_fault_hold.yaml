# Fed leak (ratio 0.9) at height latches FAULT_HOLD; then the supply is lost (FAULT, pump off), and returns.
# Nothing may move on the return without a new command; the hold with the pump off?
duration: 30.0
params: {clamp_leak_pressure_ratio: 0.9}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 8.0, cmd: stop}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 13.0, fault: supply_pressure_loss, active: true}
  - {t: 15.0, fault: supply_pressure_loss, active: false}
  - {t: 17.0, cmd: reset}
  - {t: 18.0, cmd: clamp}
  - {t: 20.0, cmd: lower}
