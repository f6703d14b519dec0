# The shipped cell parameters (run with --params-file youbot_core/config/cell.yaml): as a19.
duration: 30.0
events:
  - {t: 1.0, cmd: clamp}
  - {t: 4.0, cmd: raise}
  - {t: 7.0, estop: true}
  - {t: 8.0, fault: power_loss, active: true}
  - {t: 8.5, estop: false}
  - {t: 9.0, fault: power_loss, active: false}
  - {t: 9.0, cmd: reset}
  - {t: 10.0, cmd: reset}
  - {t: 11.0, cmd: clamp}
  - {t: 13.0, cmd: lower}
  - {t: 22.0, cmd: release}
