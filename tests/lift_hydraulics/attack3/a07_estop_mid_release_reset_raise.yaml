# Awkward commands, no fault: an E-stop halfway through the release stroke at home, reset, then a raise
# straight away, a clamp (from half-open clamps: a stroke shorter than the shortest), and a raise.
duration: 25.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 5.0, cmd: stop}
  - {t: 6.0, cmd: lower}
  - {t: 10.0, cmd: release}
  - {t: 10.9, cmd: estop}
  - {t: 12.0, cmd: reset}
  - {t: 12.5, cmd: raise}
  - {t: 13.0, cmd: clamp}
  - {t: 17.0, cmd: raise}
  - {t: 20.0, cmd: stop}
