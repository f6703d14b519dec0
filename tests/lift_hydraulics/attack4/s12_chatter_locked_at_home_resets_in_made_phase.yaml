# Single fault b2_chatter locked at home (E-stop at home), every reset pressed in a scan in which
# the chattering B2 reads made (t = 4.01, 4.51, 5.01): each is accepted (HELD, fault cleared) and
# the next open bounce re-latches FAULT (a new locked period). Then one release pressed together
# with a reset ([reset, release]: the release goes in the scan after the reset).
# Expected: at home a reset must eventually stick (HELD) so that a release is possible.
duration: 12.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: estop}
  - {t: 3.5, fault: b2_chatter, active: true}
  - {t: 4.01, cmd: reset}
  - {t: 4.51, cmd: reset}
  - {t: 5.01, cmd: reset}
  - {t: 6.01, cmd: [reset, release]}
