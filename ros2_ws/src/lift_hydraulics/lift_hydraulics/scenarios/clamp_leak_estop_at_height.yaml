# Hazard "a stop or a reset loses the hold of a leaking clamp at height" (issue 27, attack findings 5
# and 6): a seal leak the pump makes up for (clamp_leak_pressure_ratio 0.92, fed 3.22 MPa, above B2's
# set point, so that B2 makes again on a re-clamp) begins with
# the load clamped at 0.3 m; power is lost in FAULT_HOLD and again while lowering out of it, and an
# E-stop comes in the next lowering.
# Expected: the fed monitor latches FAULT_HOLD (Y2 and the pump keep feeding; only a lowering home is
# possible). Every power loss and the E-stop de-energise everything (their category): locked, the
# leak empties the clamps, reported before the hold is lost. With the hold lost and the load up, a
# reset acknowledges the stop but not the fault (FAULT, nothing driven) and a second reset is refused;
# a clamp command feeds the clamps again (FAULT_HOLD, held again) and the lowering goes on. Home, the
# lift settles in FAULT with the pump off; after the repair a reset, a clamp and the release.
duration: 40.0
params: {clamp_leak_pressure_ratio: 0.92}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 9.0, cmd: stop}
  - {t: 9.5, fault: clamp_leak, active: true}
  - {t: 14.0, fault: power_loss, active: true}
  - {t: 14.5, fault: power_loss, active: false}
  - {t: 16.5, cmd: reset}
  - {t: 17.0, cmd: reset}
  - {t: 17.5, cmd: clamp}
  - {t: 19.0, cmd: lower}
  - {t: 20.0, fault: power_loss, active: true}
  - {t: 20.3, fault: power_loss, active: false}
  - {t: 22.0, cmd: reset}
  - {t: 22.5, cmd: clamp}
  - {t: 23.5, cmd: lower}
  - {t: 24.0, estop: true}
  - {t: 24.5, estop: false}
  - {t: 26.0, cmd: reset}
  - {t: 26.5, cmd: clamp}
  - {t: 27.5, cmd: lower}
  - {t: 31.0, fault: clamp_leak, active: false}
  - {t: 32.0, cmd: reset}
  - {t: 32.5, cmd: clamp}
  - {t: 36.0, cmd: release}
