# A clamp seal leaks while raising (ratio 0.5 at the defaults: fed, the pump holds only 1.75 MPa).
# Expected: the fed clamp pressure sags towards the leak's 1.75 MPa; 0.2 s after it falls below the
# regulated pressure less the 0.15 MPa margin (3.35 MPa), with B2 still made, "clamp pressure low
# while fed" latches with the load up: FAULT_HOLD, the motion stops and Y2 and the pump keep feeding.
# A lowering home is accepted while both channels show the fed clamps hold the load (B2 made, P2 at
# least the need plus its tolerance, 2.54 MPa) and stops when B2 opens (2.8 MPa, 2.56 s into the
# leak); a lowering after that is refused. The hold margin is reported at 2.68 MPa,
# before the clamps stop holding (2.44 MPa: this leak is more than the pump makes up for, reported,
# and nothing moves unheld). After the repair the feed brings the pressure back, the lowering goes
# home, the lift settles in FAULT (pump off); a reset, a clamp and the release follow.
duration: 30.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: clamp_leak, active: true}
  - {t: 7.0, cmd: lower}
  - {t: 8.0, cmd: lower}
  - {t: 10.0, fault: clamp_leak, active: false}
  - {t: 11.0, cmd: reset}
  - {t: 13.0, cmd: lower}
  - {t: 16.0, cmd: reset}
  - {t: 16.5, cmd: clamp}
  - {t: 25.0, cmd: release}
