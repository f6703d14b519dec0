# Hazard "home tolerance high inside its declared range": the home band and the discrepancy time
# at the top of their ranges (x1_tolerance_m 5 mm, home_discrepancy_s 0.5 s), A1 stuck closed.
# Expected: raising with A1 made and the transducer reading above A1's switch point plus its
# tolerance latches a home discrepancy 0.5 s after the transducer leaves the band; the release is
# refused at height; after a reset and a clamp the lift lowers and stops when the transducer reads
# home (at most 6 mm up); the release there is still refused, because the home channels must both
# read not-home before home counts again, and A1 cannot: the clamps never open.
duration: 16.0
params: {x1_tolerance_m: 0.005, home_discrepancy_s: 0.5}
events:
  - {t: 0.0, fault: a1_stuck_closed, active: true}
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: release}
  - {t: 7.0, cmd: reset}
  - {t: 7.5, cmd: clamp}
  - {t: 9.0, cmd: lower}
  - {t: 14.0, cmd: release}
