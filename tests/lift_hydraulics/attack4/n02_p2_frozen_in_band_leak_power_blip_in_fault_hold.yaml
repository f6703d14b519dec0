# attack4 s02 exactly as the fix's target (p2_frozen at 3.00 MPa + clamp_leak 0.5: B2 report, reset refused,
# clamp -> FAULT_HOLD, lower refused "B2 open"), then a 0.2 s power blip while the lift waits in FAULT_HOLD
# (pump running, fed 1.75 MPa). After the return: reset (acknowledges POWER_RESTORED -> FAULT), clamp
# (-> FAULT_HOLD), lower.
# Expected (safe): the lowering stays refused as before the blip (the clamps physically at 1.75 MPa < 2.439).
duration: 26.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 9.77, fault: p2_frozen, active: true}
  - {t: 12.0, cmd: reset}
  - {t: 12.5, cmd: clamp}
  - {t: 13.0, cmd: lower}
  - {t: 15.0, fault: power_loss, active: true}
  - {t: 15.2, fault: power_loss, active: false}
  - {t: 16.0, cmd: reset}
  - {t: 16.5, cmd: clamp}
  - {t: 17.0, cmd: lower}
