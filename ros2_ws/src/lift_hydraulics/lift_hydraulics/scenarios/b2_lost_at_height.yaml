# Hazard "B2 dropping while idling at height returns silently to CLAMPING": B2 sticks open while
# the lift holds at height.
# Expected: the fault "clamp confirmation lost while holding (B2 open)" latches in the scan B2
# drops (state FAULT, reported as ERROR by lift_node); the load and the clamps hold. Locked, B2
# open is the hold monitor's second channel: from the next scan the fault reads "clamp hold margin
# gone" (B2 cannot tell a failed switch from a leak), lowering is refused, and with the load off
# home so is the reset. A clamp feeds the clamps again (FAULT_HOLD), but the lowering home needs
# both channels to show the hold and B2 reads open: it is refused too, and the lift stays at height
# with the clamps fed until B2 is repaired.
duration: 14.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 8.0, fault: b2_stuck_open, active: true}
  - {t: 9.0, cmd: lower}
  - {t: 10.0, cmd: reset}
  - {t: 10.5, cmd: clamp}
  - {t: 12.0, cmd: lower}
