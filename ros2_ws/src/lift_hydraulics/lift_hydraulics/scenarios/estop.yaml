# E-stop pressed while raising.
# Expected: in the same scan Y1, Y2 and the pump drop (state ESTOP); the load stays where it is
# (counterbalance valve) and the clamps hold (pilot checks); a reset in that scan is refused ("reset
# refused: ESTOP latched in this scan; reset again"), and while the button is pressed ("reset
# refused: E-stop still pressed"); after the release of the button and a reset nothing moves (state
# HELD) until a new command: clamp, then lower home and release.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, estop: true}
  - {t: 5.0, cmd: reset}
  - {t: 6.0, cmd: reset}
  - {t: 7.0, estop: false}
  - {t: 8.0, cmd: reset}
  - {t: 10.0, cmd: clamp}
  - {t: 11.0, cmd: lower}
  - {t: 17.0, cmd: release}
