# The product configuration: one ROS 2 params file for the batch simulator (youbot-sim)
# and for every node of the graph (--ros-args --params-file). Units are SI (REP-103).
# Default task: the capstone's "best" run. The robot starts 0.42 m and 40 degrees off the
# reference; Kp = 2, Ki = 0 converges with no overshoot in about 2.2 s, inside segment 1.
/**:
  ros__parameters:
    task:
      cube_initial: [1.0, 0.0, 0.0]            # x (m), y (m), yaw (rad) on the floor
      cube_goal: [0.0, -1.0, -1.5707963267948966]
      initial_config: [0.3, -0.3, 0.2, 0.0, -0.2, -0.6, -1.4, 0.0]   # phi, x, y, theta1..5
      reference_initial: [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.5]  # T_se row
      grasp_pitch: 2.356194490192345           # 3*pi/4: fingers 45 degrees from vertical
      grasp_depth: 0.0                         # m below the cube centre
      standoff_height: 0.1                     # m above the grasp
      place_tolerance_m: 0.01
      place_tolerance_rad: 0.0349
    trajectory:
      max_linear_speed: 0.3                    # m/s, peak along a segment
      max_angular_speed: 0.8                   # rad/s
      gripper_time: 1.0                        # s, >= 0.625
      min_segment_time: 0.5                    # s
      path: screw                              # screw | cartesian
      scaling: quintic                         # cubic | quintic
    control:
      kp: 2.0                                  # 1/s
      ki: 0.0                                  # 1/s^2
      k: 1                                     # servo ticks per 0.01 s (100*k Hz)
      pinv_tol: 0.005                          # relative; see ControlConfig for why not 1e-3
      wheel_weight: 30.0                       # weighted pinv: wheels scaled by 30 (1 = plain capstone pinv)
      posture_gain: 3.0                        # 1/s, null-space pull toward mid-range joints (0 = off)
      anti_windup: clamp                       # integrator clamping; see ControlConfig and the README
      integral_window: 0.02                    # conditional: integrate only while |X_err| <= this
      integral_limit: 0.01                     # clamp: |integral of X_err| bound per component
      joint_limit_avoidance: true
      joint_lower: [-2.9, -1.9, -2.6, -1.78, -2.85]   # rad; see youbot_core/model.py for why
      joint_upper: [2.9, 1.5, -0.2, -0.2, 2.85]
    plant:
      max_arm_speed: 4.0                       # rad/s
      max_wheel_speed: 20.0                    # rad/s
      grasp_closing_axis_m: 0.01
      grasp_across_m: 0.015
      grasp_approach_m: 0.015
      grasp_angle_rad: 0.1745

# The hydraulic lift (lift_hydraulics/lift_node). Its automatic sequence is the operator in the
# demo: clamp at 0.5 s, raise to 0.3 m, hold 4 s while the robot works, lower, release — about
# 16 s, inside the robot task's 20 s.
lift_node:
  ros__parameters:
    scan_dt_s: 0.01  # PLC scan period of the emulator and of the timer scan source, s
    scan_source: "clock"  # what triggers a scan: 'clock' = one per /clock message, 'timer' = wall-rate timer
    load_kg: 250.0  # mass on the platform (motorcycle plus platform), kg
    overload_kg: 4000.0  # mass on the platform while the 'overload' fault is active, kg
    bore_m: 0.1  # main cylinder bore, m
    rod_m: 0.05  # main cylinder rod diameter, m
    stroke_m: 0.5  # main cylinder stroke, m
    efficiency: 0.93  # mechanical efficiency of the cylinders, 1
    back_pressure_pa: 400000.0  # return-line back pressure in the annulus while raising, Pa
    supply_flow_m3_s: 0.0004  # pump flow to the main cylinder, m^3/s
    relief_pressure_pa: 4500000.0  # relief valve setting, Pa
    check_valve_drift_m_s: 1.0e-06  # downward creep of the held load past the pilot check valve, m/s
    a1_made_below_m: 0.001  # position at or below which limit switch A1 is made, m
    clamp_bore_m: 0.02  # clamp cylinder bore, m
    clamp_count: 4  # number of clamp cylinders fed in parallel
    clamp_travel_m: 0.05  # clamp travel from open to contact with the workpiece, m
    clamp_flow_m3_s: 4.0e-05  # pump flow to the clamp circuit, m^3/s
    clamp_supply_pressure_pa: 3500000.0  # clamp circuit pressure (reducing valve), Pa
    clamp_tau_s: 0.1  # time constant of the clamp pressure build-up and release, s
    clamp_hold_pressure_pa: 1000000.0  # clamp pressure at which the clamps physically hold the load, Pa
    clamp_leak_pressure_ratio: 0.5  # fed clamp pressure / supply pressure with the 'clamp_leak' fault, 1
    clamp_leak_tau_s: 5.0  # decay time constant of locked clamp pressure with 'clamp_leak', s
    b2_set_pa: 3000000.0  # pressure switch B2 makes at or above this clamp pressure, Pa
    b2_reset_pa: 2500000.0  # pressure switch B2 opens at or below this clamp pressure (hysteresis), Pa
    b2_on_delay_s: 0.1  # on-delay debounce of B2 in the logic, s
    raise_a1_timeout_s: 1.0  # fault if A1 is still made this long after raising starts, s
    lower_timeout_factor: 1.5  # fault if home is not reached within this many nominal lowering times, 1
    home_tolerance_s: 0.05  # A1 counts as home only if the logic's estimate of lowering time left is at most this, s
    hold_to_run_window_s: 0.5  # a raise/lower service call keeps the motion for this long, s
    auto_sequence: true  # run clamp, raise, hold, lower, release automatically on sim time
    seq_start_s: 0.5  # sim time at which the automatic sequence clamps, s
    working_height_m: 0.3  # height at which the automatic sequence stops raising, m
    seq_hold_s: 4.0  # time the automatic sequence holds at working height, s
    inject_faults: ""  # comma-separated active faults, e.g. 'overload,clamp_leak'; known: supply_pressure_loss, b2_chatter, b2_stuck_open, b2_stuck_closed, a1_stuck_closed, a1_stuck_open, power_loss, overload, clamp_leak
    fault_name: "supply_pressure_loss"  # fault toggled by the lift/fault SetBool service
