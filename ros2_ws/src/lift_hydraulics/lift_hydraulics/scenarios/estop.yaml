# E-stop pressed while raising.
# Expected: Y1 drops in the same scan, the clamps keep holding (Y2 stays energised), state ESTOP;
# reset is refused while the button is pressed ("reset refused: E-stop still pressed"); after
# release and reset the lift stays stopped (reset never restarts motion), then lowers home and
# releases.
duration: 17.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, estop: true}
  - {t: 6.0, cmd: reset}
  - {t: 7.0, estop: false}
  - {t: 8.0, cmd: reset}
  - {t: 10.0, cmd: lower}
  - {t: 15.0, cmd: release}
