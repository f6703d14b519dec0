# Control power (and with it the pump) lost while raising, then restored.
# Expected: every coil drops at 5 s (state POWER_OFF); the load holds its height (check valve,
# drift only) and the clamps stay clamped (pilot checks); on power return the state is
# POWER_RESTORED with Y2 energised again and no motion; raise is refused with "raise refused:
# power returned; reset required"; after reset the lift lowers home and releases.
duration: 16.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: power_loss, active: true}
  - {t: 8.0, fault: power_loss, active: false}
  - {t: 9.0, cmd: raise}
  - {t: 10.0, cmd: reset}
  - {t: 11.0, cmd: lower}
  - {t: 15.0, cmd: release}
