# Hazard "E-stop moves the clamps": E-stop while the clamps travel.
# Expected: in the same scan Y2 and the pump drop and the clamps stop where they are, and they do
# not move again through the E-stop, its release and the reset; only the clamp command after the
# reset moves them, to contact; then the clamps are confirmed and the cycle goes on.
duration: 10.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 1.0, estop: true}
  - {t: 2.0, estop: false}
  - {t: 3.0, cmd: reset}
  - {t: 5.0, cmd: clamp}
  - {t: 8.0, cmd: release}
