# Hazard "Y2 coil fault releases the clamps in the air": the Y2 coil opens while raising, with
# the pump running.
# Expected: the clamp valve springs to its centre, the pilot checks keep the clamp pressure and the
# clamps hold throughout; the cycle goes on and the release at home (coil YN2) opens the clamps.
# The dead coil is found at the next demand: the next clamp command moves nothing and the clamp
# watchdog latches a fault.
duration: 24.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: y2_coil_open, active: true}
  - {t: 7.0, cmd: stop}
  - {t: 8.0, cmd: lower}
  - {t: 12.0, cmd: release}
  - {t: 15.0, cmd: clamp}
