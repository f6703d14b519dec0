# A1 stuck closed (made) from the start.
# Expected: raising, the stroke transducer leaves A1's switch point while A1 stays made: the home
# discrepancy latches a fault 0.2 s later (about 11 mm up); the release is refused at height ("lift
# not at home (transducer reads 0.011 m)"); after a reset and a clamp, the lift lowers until both
# channels read home; the release there is still refused (the home channels must read not-home
# together first, which A1 cannot): the clamps never open with a faulty home switch.
duration: 12.0
events:
  - {t: 0.0, fault: a1_stuck_closed, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: reset}
  - {t: 7.0, cmd: release}
  - {t: 7.5, cmd: clamp}
  - {t: 9.0, cmd: lower}
  - {t: 11.0, cmd: release}
