# The coarsest scan (0.1 s): FAULT_LOWERING of a fed leak; the E-stop pressed and released between two scans,
# with a power loss starting in the same gap; power back, reset, reset, clamp, lower home.
duration: 40.0
dt: 0.1
params: {clamp_leak_pressure_ratio: 0.9}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, cmd: raise}
  - {t: 8.0, cmd: stop}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 13.0, cmd: lower}
  - {t: 14.01, estop: true}
  - {t: 14.03, estop: false}
  - {t: 14.05, fault: power_loss, active: true}
  - {t: 15.0, fault: power_loss, active: false}
  - {t: 16.0, cmd: reset}
  - {t: 16.5, cmd: reset}
  - {t: 17.0, cmd: clamp}
  - {t: 18.0, cmd: lower}
