# B2 stuck closed before clamping (proof of open).
# Expected: B2 made while the clamps are released latches the fault "B2 made while clamps
# released (switch stuck closed?)" in the first scan; the clamp and raise commands are refused;
# no coil and no pump is ever driven, the lift never leaves home.
duration: 4.0
events:
  - {t: 0.0, fault: b2_stuck_closed, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
