# Single fault: an overload (4000 kg on the platform) appears with the load at height; raise (stall), lower
# home through the counterbalance valve with it, release.
duration: 30.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 7.0, cmd: stop}
  - {t: 7.5, fault: overload, active: true}
  - {t: 8.0, cmd: raise}
  - {t: 10.0, cmd: reset}
  - {t: 10.5, cmd: clamp}
  - {t: 12.0, cmd: lower}
  - {t: 20.0, cmd: release}
