# Pair p2_frozen + clamp_leak at the defaults (ratio 0.5, tau 5 s). The load is held at height in HELD
# (stop, E-stop, reset). A seal leak begins in HELD; P2 freezes at about 3.0 MPa while the locked
# pressure decays through it (inside the band hold_fault 2.68 .. b2_set + tol 3.3 MPa, so P2 neither
# reads low nor disagrees with an open B2). B2 opens at 2.8 MPa: the new 2nd channel reports the
# hold margin at once (good), and the hold is lost 0.7 s later (the documented pump-off residual,
# reported). The B2 report makes hold_lost_up true, so the clamp command in FAULT is accepted
# (FAULT_HOLD), and the lowering home is guarded by P2 alone (FED_HOLD): the frozen 3.0 MPa passes
# it. Physically the fed leak settles at 1.75 MPa < 2.44 MPa need.
# Expected (safe): the lowering is refused, or stopped before the load moves unclamped.
duration: 20.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 6.0, cmd: stop}
  - {t: 6.5, cmd: estop}
  - {t: 7.5, cmd: reset}
  - {t: 9.0, fault: clamp_leak, active: true}
  - {t: 9.77, fault: p2_frozen, active: true}
  - {t: 12.0, cmd: reset}
  - {t: 12.5, cmd: clamp}
  - {t: 13.0, cmd: lower}
