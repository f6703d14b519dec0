# Awkward commands in FAULT_HOLD (fed leak, ratio 0.9, at height): raise+lower together, release, reset,
# raise, lower with stop, lower pressed with clamp, E-stop pressed with lower.
duration: 40.0
params: {clamp_leak_pressure_ratio: 0.9}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 8.0, cmd: stop}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 13.0, cmd: [lower, raise]}
  - {t: 13.5, cmd: release}
  - {t: 14.0, cmd: reset}
  - {t: 14.5, cmd: raise}
  - {t: 15.0, cmd: [lower, stop]}
  - {t: 15.5, cmd: [clamp, lower]}
  - {t: 17.0, cmd: [lower, estop]}
  - {t: 17.5, cmd: reset}
  - {t: 18.5, cmd: clamp}
  - {t: 19.5, cmd: lower}
  - {t: 30.0, cmd: release}
