# Double fault: the Y2 coil opens with the load clamped at height (the valve centres, the checks lock the
# trapped pressure), then a seal leak: FAULT_HOLD's "kept feed" feeds nothing.
duration: 25.0
params: {clamp_leak_pressure_ratio: 0.9}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 8.0, cmd: stop}
  - {t: 9.0, fault: y2_coil_open, active: true}
  - {t: 11.0, fault: clamp_leak, active: true}
  - {t: 16.0, cmd: lower}
