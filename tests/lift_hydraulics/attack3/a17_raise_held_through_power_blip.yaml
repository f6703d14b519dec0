# Awkward moment, no component fault: the raise button is held through a 20 ms power loss and past the
# power return (no new command), then a reset while it is still held, and only then a new raise.
duration: 15.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.5, cmd: raise}
  - {t: 5.0, fault: power_loss, active: true}
  - {t: 5.02, fault: power_loss, active: false}
  - {t: 7.0, cmd: reset}
  - {t: 8.0, cmd: clamp}
  - {t: 10.0, cmd: raise}
  - {t: 12.0, cmd: stop}
