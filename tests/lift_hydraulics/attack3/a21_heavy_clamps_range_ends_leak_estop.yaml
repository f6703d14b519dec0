# Parameters at range ends: sixteen clamps (clamp_count's top), a 10 MPa clamp circuit, a 2000 kg load, the
# highest leak ratio the fed monitor sees there and the fastest leak (1 s); the leak begins while raising;
# FAULT_HOLD, then an E-stop at height.
duration: 40.0
load_kg: 2000
params: {clamp_count: 16, clamp_supply_pressure_pa: 10.0e+6, b2_set_pa: 9.0e+6, b2_reset_pa: 8.0e+6,
         clamp_feed_time_s: 0.3, clamp_leak_pressure_ratio: 0.969, clamp_leak_tau_s: 1.0,
         clamp_feed_margin_pa: 0.2e+6}
events:
  - {t: 0.5, cmd: clamp}
  - {t: 9.0, cmd: raise}
  - {t: 11.0, fault: clamp_leak, active: true}
  - {t: 16.0, cmd: estop}
  - {t: 18.0, cmd: reset}
  - {t: 19.0, cmd: clamp}
  - {t: 21.0, cmd: lower}
