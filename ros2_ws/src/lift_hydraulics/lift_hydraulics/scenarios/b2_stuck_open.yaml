# B2 stuck open from the start.
# Expected: the clamps physically clamp but B2 never confirms; P2 reads the clamp pressure, so the
# clamp channels disagree and a fault latches ("clamp channels disagree") before the raise, which
# is refused; the lift never leaves home; after a reset the release at home opens the clamps
# (final state UNCLAMPED).
duration: 8.0
events:
  - {t: 0.0, fault: b2_stuck_open, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 4.0, cmd: reset}
  - {t: 5.0, cmd: release}
