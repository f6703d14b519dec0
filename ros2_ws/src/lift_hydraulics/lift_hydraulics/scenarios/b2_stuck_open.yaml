# B2 stuck open from the start.
# Expected: the clamps physically clamp but B2 never confirms, so the state stays CLAMPING and
# the raise is refused with "raise refused: clamps not confirmed (B2 open)"; the lift never
# leaves home; the release at home is accepted (final state UNCLAMPED).
duration: 6.0
events:
  - {t: 0.0, fault: b2_stuck_open, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, cmd: release}
