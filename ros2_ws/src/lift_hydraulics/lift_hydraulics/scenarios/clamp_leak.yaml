# A clamp seal leaks while raising.
# Expected: the fed clamp pressure sags towards the leak's 1.75 MPa; 0.2 s after it falls below the
# regulated pressure less the 0.15 MPa margin (3.35 MPa), with B2 still made, "clamp pressure low
# while fed" latches and the motion stops; locked, the pressure decays on: B2 opening warns of the
# falling hold margin, and "clamp hold margin gone" is reported at 2.68 MPa (the load's need x 1.1),
# before the clamps stop holding (2.44 MPa: a residual risk of a seal leak at height, reported);
# lowering is refused while the leak persists; after the repair, a reset and a clamp, the lift
# lowers home and releases.
duration: 30.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: clamp_leak, active: true}
  - {t: 8.0, cmd: lower}
  - {t: 10.0, fault: clamp_leak, active: false}
  - {t: 11.0, cmd: reset}
  - {t: 11.5, cmd: clamp}
  - {t: 13.0, cmd: lower}
  - {t: 25.0, cmd: release}
