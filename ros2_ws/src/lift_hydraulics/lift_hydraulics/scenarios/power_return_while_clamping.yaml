# Hazard "power return moves the clamps": power lost while the clamps travel, then restored.
# Expected: the clamps stop at the power loss and do not move on power return (POWER_RESTORED,
# nothing driven) nor after the reset (HELD); only the clamp command after the reset moves them on.
duration: 8.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 1.0, fault: power_loss, active: true}
  - {t: 2.0, fault: power_loss, active: false}
  - {t: 4.0, cmd: reset}
  - {t: 5.0, cmd: clamp}
