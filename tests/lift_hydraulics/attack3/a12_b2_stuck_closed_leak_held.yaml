# Double fault with P2 alive: B2 sticks closed in HELD at height, then a seal leak (fastest, 1 s): the hold
# monitor on P2 must report before the hold goes.
duration: 20.0
params: {clamp_leak_tau_s: 1.0}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: b2_stuck_closed, active: true}
  - {t: 10.0, fault: clamp_leak, active: true}
