# B2 contact chatters while raising.
# Expected: the first open bounce stops the motion in that scan and latches "clamp confirmation
# lost while raising (B2 open)". Locked (valve centred, pump off), B2 opening is the hold monitor's
# second channel: the next open bounce reports the hold margin gone, once, and the report stands
# while the clamps stay locked (a bounce made again neither re-arms nor clears it): with the load
# off home the reset is refused. A clamp feeds the clamps again (FAULT_HOLD). The lowering home needs
# both channels to show the hold, so it waits for the chatter to stop; then it is accepted and ends
# in FAULT at home, where a reset, a clamp and the release follow.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 4.0, fault: b2_chatter, active: true}
  - {t: 5.0, cmd: reset}
  - {t: 5.5, cmd: clamp}
  - {t: 7.0, fault: b2_chatter, active: false}
  - {t: 8.0, cmd: lower}
  - {t: 10.0, cmd: reset}
  - {t: 10.5, cmd: clamp}
  - {t: 16.0, cmd: release}
