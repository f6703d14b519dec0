# Double fault as a08, but the clamps are opened by a release cut by an E-stop; reset, clamp, raise.
duration: 30.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, fault: p2_frozen, active: true}
  - {t: 4.5, fault: b2_stuck_closed, active: true}
  - {t: 5.0, cmd: release}
  - {t: 5.5, cmd: estop}
  - {t: 6.5, cmd: reset}
  - {t: 7.0, cmd: release}
  - {t: 10.0, cmd: reset}
  - {t: 11.0, cmd: clamp}
  - {t: 15.0, cmd: raise}
