# B2 contact chatters while raising.
# Expected: the first open bounce stops the motion in that scan and latches "clamp confirmation
# lost while raising (B2 open)"; after a reset and a clamp the chattering switch never confirms
# (the on-delay), so lowering is refused ("clamps not confirmed"); once the chatter stops the clamps
# are confirmed again and the lift lowers home and releases.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 4.0, fault: b2_chatter, active: true}
  - {t: 5.0, cmd: reset}
  - {t: 5.5, cmd: clamp}
  - {t: 6.5, cmd: lower}
  - {t: 7.0, fault: b2_chatter, active: false}
  - {t: 8.0, cmd: lower}
  - {t: 16.0, cmd: release}
