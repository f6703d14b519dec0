# Raise and lower commanded together.
# Expected: while raise is held, pressing raise and lower together is refused with "lower refused:
# raise is held; raise and lower together are refused"; the lift stops in that scan (state
# CLAMPED) and stays; a later lower alone is accepted and lowers it home.
duration: 14.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, cmd: [raise, lower]}
  - {t: 7.0, cmd: lower}
  - {t: 12.0, cmd: release}
