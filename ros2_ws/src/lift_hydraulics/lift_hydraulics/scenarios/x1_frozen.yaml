# The stroke transducer freezes while raising.
# Expected: Y1 with no measured motion latches the stall fault 0.5 s after the freeze (the load
# itself rose a little further meanwhile, clamped); the release is refused; after a reset and a
# clamp, lowering shows no measured motion either and the stall monitor stops it again 0.5 s later;
# the clamps hold throughout and never open above home.
duration: 14.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: x1_frozen, active: true}
  - {t: 7.0, cmd: release}
  - {t: 8.0, cmd: reset}
  - {t: 8.5, cmd: clamp}
  - {t: 10.0, cmd: lower}
