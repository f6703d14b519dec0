# A clamp seal leaks while raising.
# Expected: clamp pressure falls below the B2 reset point, B2 opens, the motion stops within one
# scan and "B2 lost while raising" is latched; the clamps still hold physically (pressure about
# 1.75 MPa, above the 1 MPa holding pressure); lowering is refused ("clamps not confirmed") while
# the leak persists; after the repair the lift lowers home and releases.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: clamp_leak, active: true}
  - {t: 6.0, cmd: reset}
  - {t: 7.0, cmd: lower}
  - {t: 9.0, fault: clamp_leak, active: false}
  - {t: 10.0, cmd: lower}
  - {t: 18.0, cmd: release}
