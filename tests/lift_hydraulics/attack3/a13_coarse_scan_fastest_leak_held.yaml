# Parameters at range ends: the coarsest scan (0.1 s), the fastest leak (1 s) and the least hold factor the
# cross-check accepts for them (exp(0.1) = 1.1052 -> 1.106); single leak in HELD at height.
duration: 30.0
dt: 0.1
params: {clamp_leak_tau_s: 1.0, clamp_hold_factor: 1.106}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, cmd: raise}
  - {t: 7.0, cmd: stop}
  - {t: 7.5, cmd: estop}
  - {t: 8.5, cmd: reset}
  - {t: 10.05, fault: clamp_leak, active: true}
