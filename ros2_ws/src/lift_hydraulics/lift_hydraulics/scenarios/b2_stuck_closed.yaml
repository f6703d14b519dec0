# B2 stuck closed before clamping.
# Expected: the clamp command is refused with "clamp refused: B2 made while clamps released
# (switch stuck closed?)", so the clamps never close, and the following raise is refused; the
# lift never leaves home and no coil is energised.
duration: 4.0
events:
  - {t: 0.0, fault: b2_stuck_closed, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
