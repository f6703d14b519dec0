# B2 sticks closed after the clamps touch but before the pressure reaches the B2 set point (the
# window a timing check alone cannot close).
# Expected: the clamp pressure transducer P2 still reads low, so the clamps are confirmed only when
# P2 confirms, at the same time as with a healthy B2, and they physically hold from then on; the
# cycle runs; the stuck switch is found at the next demand, the release at home: B2 still made
# while P2 falls below B2's reset point latches "clamp channels disagree", at home.
duration: 22.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 2.1, fault: b2_stuck_closed, active: true}
  - {t: 3.0, cmd: raise}
  - {t: 8.0, cmd: stop}
  - {t: 10.0, cmd: lower}
  - {t: 16.0, cmd: release}
