# B2 contact chatters while raising.
# Expected: the first open bounce stops the motion within one scan and latches the fault
# "B2 lost while raising"; after reset the chattering switch never confirms (the on-delay
# debounce), so raising is refused with "clamps not confirmed"; once the chatter stops the
# clamps are confirmed again and the lift lowers home and releases.
duration: 16.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 4.0, fault: b2_chatter, active: true}
  - {t: 5.0, cmd: reset}
  - {t: 6.0, cmd: raise}
  - {t: 7.0, fault: b2_chatter, active: false}
  - {t: 8.0, cmd: lower}
  - {t: 14.0, cmd: release}
