# Double fault, leak time constant at the low end of its range (1 s) and the clamp discrepancy time at
# its high end (0.5 s): the load is held at height in HELD (E-stop, reset), P2 freezes at the trapped
# pressure, then a seal leak empties the locked clamps. The hold monitor reads only P2 (frozen high);
# B2 opens at 2.8 MPa and only the clamp discrepancy timer can report it.
duration: 20.0
params: {clamp_leak_tau_s: 1.0, clamp_discrepancy_s: 0.5}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: p2_frozen, active: true}
  - {t: 10.0, fault: clamp_leak, active: true}
