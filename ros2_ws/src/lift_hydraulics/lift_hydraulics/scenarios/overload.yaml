# Overload: 4000 kg on the platform (above the 3128 kg stall load) before raising.
# Expected: raising stalls at the 4.5 MPa relief pressure with the load still at home, and the
# stall monitor latches a fault 0.5 s after raise. After the load is removed, a reset and a clamp,
# the release at home is refused: Y1 ran 0.5 s with no measured motion, which both home channels
# failed together could not tell from a raised load. Lowering undoes it (0.5 s x 3/4 at the
# speed ratio, after the line lag) and ends at home; the release is then accepted and the clamps
# open.
duration: 11.0
events:
  - {t: 0.0, fault: overload, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 5.0, fault: overload, active: false}
  - {t: 6.0, cmd: reset}
  - {t: 6.5, cmd: clamp}
  - {t: 7.0, cmd: release}
  - {t: 7.5, cmd: lower}
  - {t: 9.0, cmd: release}
