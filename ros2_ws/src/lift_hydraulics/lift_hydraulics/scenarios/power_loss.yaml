# Control power (and with it the pump) lost while raising, then restored.
# Expected: every coil and the pump drop at 5 s (state POWER_OFF); the load holds its height
# (counterbalance valve, drift only) and the clamps hold (pilot checks); on power return the state
# is POWER_RESTORED with nothing driven; raise is refused with "raise refused: power returned;
# reset required"; after the reset nothing moves until a new command (clamp), then the lift lowers
# home and releases.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: power_loss, active: true}
  - {t: 8.0, fault: power_loss, active: false}
  - {t: 9.0, cmd: raise}
  - {t: 10.0, cmd: reset}
  - {t: 11.0, cmd: clamp}
  - {t: 12.0, cmd: lower}
  - {t: 17.0, cmd: release}
