# A clamp seal leaks while raising.
# Expected: the clamp pressure sags; B2 opens at its reset point (2.8 MPa) with the clamps still
# holding (the load needs 2.44 MPa), the motion stops in that scan and "clamp confirmation lost while
# raising (B2 open)" latches; lowering is refused while the leak persists; after the repair, a
# reset and a clamp, the lift lowers home and releases.
duration: 30.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: clamp_leak, active: true}
  - {t: 8.0, cmd: lower}
  - {t: 10.0, fault: clamp_leak, active: false}
  - {t: 11.0, cmd: reset}
  - {t: 11.5, cmd: clamp}
  - {t: 13.0, cmd: lower}
  - {t: 25.0, cmd: release}
