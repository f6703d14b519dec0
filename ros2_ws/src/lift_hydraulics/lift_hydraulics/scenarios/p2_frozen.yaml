# The clamp pressure transducer freezes while the clamps are released, then a clamp is tried.
# Expected: P2 keeps reading 0 while B2 makes, so the clamps are never confirmed and the clamp
# channels disagree: a fault latches 0.2 s after B2 makes; raise is refused; the lift never leaves
# home.
duration: 6.0
events:
  - {t: 0.2, fault: p2_frozen, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 4.0, cmd: raise}
