# As a01 with only the leak time constant at the low end of its range (1 s); the discrepancy time at its default.
duration: 20.0
params: {clamp_leak_tau_s: 1.0}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: p2_frozen, active: true}
  - {t: 10.0, fault: clamp_leak, active: true}
