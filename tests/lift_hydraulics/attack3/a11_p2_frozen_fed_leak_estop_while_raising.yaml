# Double fault: P2 freezes at the full clamp pressure while clamped; then a leak the pump makes up for (ratio
# 0.9, fed 3.15 MPa: B2 stays made) starts during the raise: the fed monitor reads only P2 (frozen high).
# An E-stop at height then locks the leaking clamps. Leak time constant at the low end of its range (1 s).
duration: 20.0
params: {clamp_leak_pressure_ratio: 0.9, clamp_leak_tau_s: 1.0}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, fault: p2_frozen, active: true}
  - {t: 3.5, cmd: raise}
  - {t: 5.0, fault: clamp_leak, active: true}
  - {t: 9.0, cmd: estop}
