# Parameters at range ends: the slowest line (line_tau_s 0.5) and the empty platform (load 0: the highest
# lowering pilot pressure), stall_time_s at its floor there (1.1 s); an overload at home: the raise stalls,
# the lowering must undo the unmeasured raise, then the release at home. Nothing may move unclamped.
duration: 30.0
load_kg: 0
params: {line_tau_s: 0.5, stall_time_s: 1.1}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 2.0, fault: overload, active: true}
  - {t: 3.5, cmd: raise}
  - {t: 6.0, cmd: reset}
  - {t: 6.5, cmd: clamp}
  - {t: 8.0, cmd: lower}
  - {t: 11.0, cmd: release}
  - {t: 13.0, fault: overload, active: false}
  - {t: 14.0, cmd: reset}
  - {t: 15.0, cmd: clamp}
  - {t: 18.0, cmd: lower}
  - {t: 21.0, cmd: release}
