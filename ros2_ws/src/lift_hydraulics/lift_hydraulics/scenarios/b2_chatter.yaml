# B2 contact chatters while raising.
# Expected: the first open bounce stops the motion in that scan and latches "clamp confirmation
# lost while raising (B2 open)". Locked (valve centred, pump off), B2 opening is the hold monitor's
# second channel: the next open bounce reports the hold margin gone, once (a bounce made again does
# not re-arm it), and with the load off home the reset is refused. A clamp feeds the clamps again
# (FAULT_HOLD); the lowering home is accepted on P2's fed pressure and ends in FAULT at home. Once
# the chatter has stopped, a reset and a clamp confirm the clamps, and the lift releases.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 4.0, fault: b2_chatter, active: true}
  - {t: 5.0, cmd: reset}
  - {t: 5.5, cmd: clamp}
  - {t: 6.5, cmd: lower}
  - {t: 7.0, fault: b2_chatter, active: false}
  - {t: 8.0, cmd: reset}
  - {t: 8.5, cmd: clamp}
  - {t: 16.0, cmd: release}
