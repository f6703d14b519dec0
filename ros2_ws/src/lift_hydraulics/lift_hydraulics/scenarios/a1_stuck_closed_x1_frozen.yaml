# Both home channels fail reading home: A1 stuck closed and the stroke transducer X1 frozen at home,
# from the start (a double fault of the two-channel home).
# Expected: a raise shorter than stall_time_s (0.4 s) lifts the load about 20 mm, clamped, and both
# channels still read home, so no monitor can tell. The release is refused anyway, in CLAMPED and in
# HELD after an E-stop and a reset: Y1 ran 0.40 s with no measured motion. The next raise adds to
# that time and the stall monitor latches 0.1 s into it (0.5 s of unmeasured Y1 in all); a raise is
# then refused until a lowering undoes it. Lowering (0.5 s x 3/4 at the speed ratio, after the line
# lag) brings the load back down and ends at home; the release there is accepted. The clamps hold
# throughout and open only at home.
duration: 11.0
events:
  - {t: 0.0, fault: a1_stuck_closed, active: true}
  - {t: 0.0, fault: x1_frozen, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 3.4, cmd: stop}
  - {t: 3.6, cmd: release}
  - {t: 4.0, estop: true}
  - {t: 4.2, estop: false}
  - {t: 4.4, cmd: reset}
  - {t: 4.6, cmd: release}
  - {t: 4.8, cmd: clamp}
  - {t: 5.0, cmd: raise}
  - {t: 6.0, cmd: reset}
  - {t: 6.5, cmd: clamp}
  - {t: 7.0, cmd: raise}
  - {t: 7.5, cmd: lower}
  - {t: 9.0, cmd: release}
