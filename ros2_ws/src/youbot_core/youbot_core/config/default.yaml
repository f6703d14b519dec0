# The product configuration: one ROS 2 params file for the batch simulator (youbot-sim)
# and for every node of the graph (--ros-args --params-file). Units are SI (REP-103).
# Default task: the capstone's "best" run. The robot starts 0.42 m and 40 degrees off the
# reference; Kp = 2, Ki = 0 converges with no overshoot in about 2.2 s, inside segment 1.
/**:
  ros__parameters:
    task:
      cube_initial: [1.0, 0.0, 0.0]            # x (m), y (m), yaw (rad) on the floor
      cube_goal: [0.0, -1.0, -1.5707963267948966]
      goal_surface_height_m: 0.0               # m: the floor (a cell places on its platform)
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
      speed_limiting: clip                     # the plant clips a speed above its limit (scale: the law scales all; B7)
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
      engine: kinematic  # or mujoco: MuJoCo steps the robot and the cube (youbot_mujoco.plant)

# The hydraulic lift (lift_hydraulics/lift_node). Its automatic sequence is the operator in the
# demo: clamp at 0.5 s, raise to 0.3 m, hold 4 s while the robot works, lower, release — about
# 18 s, inside the robot task's 21 s. The section is lift_hydraulics.lift_params.params_section().
lift_node:
  ros__parameters:
    scan_dt_s: 0.01  # PLC scan period of the emulator and of the timer scan source, s
    scan_source: "clock"  # what triggers a scan: 'clock' = one per /clock message, 'timer' = wall-rate timer
    load_kg: 250.0  # mass of the clamped workpiece (motorcycle plus platform), kg
    overload_kg: 4000.0  # mass on the platform while the 'overload' fault is active (an extra load resting on the platform, not held by the clamps), kg
    bore_m: 0.1  # main cylinder bore, m
    rod_m: 0.05  # main cylinder rod diameter, m
    stroke_m: 0.5  # main cylinder stroke, m
    efficiency: 0.93  # mechanical efficiency of the cylinders, 1
    back_pressure_pa: 400000.0  # return-line back pressure in the annulus while raising, Pa
    supply_flow_m3_s: 0.0004  # pump flow to the main cylinder, m^3/s
    relief_pressure_pa: 4500000.0  # relief valve setting, Pa
    line_tau_s: 0.05  # time constant of the main-line pressure build-up and decay, s
    counterbalance_setting_pa: 7000000.0  # counterbalance valve setting on the piston port, Pa
    counterbalance_pilot_ratio: 3.0  # counterbalance valve pilot ratio, 1
    check_valve_drift_m_s: 1.0e-06  # downward creep of the held load past the closed counterbalance valve, m/s
    a1_made_below_m: 0.001  # position at or below which limit switch A1 is made, m
    x1_tolerance_m: 0.0005  # accuracy of the stroke transducer X1: around A1's switch point the two home channels may disagree by this much, m
    top_band_m: 0.005  # raising stops when X1 reads this close to the full stroke, m
    release_safe_height_m: 0.01  # highest platform position at which the workpiece rests on its supports, so releasing the clamps is safe, m
    clamp_bore_m: 0.02  # clamp cylinder bore, m
    clamp_rod_m: 0.01  # clamp cylinder rod diameter, m
    clamp_count: 4  # number of clamp cylinders fed in parallel
    clamp_friction: 0.8  # friction coefficient of the clamp pads on the workpiece, 1
    clamp_travel_m: 0.05  # clamp travel from open to contact with the workpiece, m
    clamp_flow_m3_s: 4.0e-05  # pump flow to the clamp circuit, m^3/s
    clamp_supply_pressure_pa: 3500000.0  # clamp circuit pressure (reducing valve), Pa
    clamp_tau_s: 0.1  # time constant of the clamp pressure build-up and release, s
    clamp_leak_pressure_ratio: 0.5  # fed clamp pressure / supply pressure with the 'clamp_leak' fault, 1
    clamp_leak_tau_s: 5.0  # time constant at which clamp pressure sags with 'clamp_leak' (a seal leak; a burst line is outside the model), s
    b2_set_pa: 3200000.0  # pressure switch B2 makes at or above this clamp pressure, Pa
    b2_reset_pa: 2800000.0  # pressure switch B2 opens at or below this clamp pressure (hysteresis), Pa
    p2_tolerance_pa: 100000.0  # accuracy of the clamp pressure transducer P2 and of B2's switch points: around them the two clamp channels may disagree by this much, Pa
    clamp_feed_margin_pa: 150000.0  # while Y2 feeds the confirmed clamps, P2 more than this below the regulated clamp pressure (clamp_supply_pressure_pa) for clamp_feed_time_s latches a fault: a leak the pump still makes up for, Pa
    clamp_feed_time_s: 0.2  # how long P2 may stay below the regulated clamp pressure less clamp_feed_margin_pa while Y2 feeds the confirmed clamps, s
    clamp_hold_factor: 1.1  # with the clamp valve centred and the pump off, P2 below the hold pressure of load_kg times this latches a fault (B2 opening at its reset point warns first), 1
    b2_on_delay_s: 0.1  # on-delay of the clamp confirmation (B2 and the clamp pressure transducer both made), s
    clamp_discrepancy_s: 0.2  # B2 and the clamp pressure transducer may disagree this long before a fault latches, s
    home_discrepancy_s: 0.2  # A1 and the stroke transducer may disagree about 'home' this long before a fault latches, s
    clamp_timeout_factor: 2.0  # fault if the clamps are not confirmed (or released) within this many nominal clamp (release) times, 1
    stall_time_s: 0.5  # fault if raising or lowering shows less than stall_min_travel_m of measured motion for this long, s
    stall_min_travel_m: 0.002  # measured travel that counts as motion for the stall check, m
    lower_timeout_factor: 1.5  # fault if home is not reached within this many nominal full-stroke lowering times, 1
    hold_to_run_window_s: 0.5  # a raise/lower service call keeps the motion for this long, s
    auto_sequence: true  # run clamp, raise, hold, lower, release automatically on sim time
    seq_start_s: 0.5  # sim time at which the automatic sequence clamps, s
    working_height_m: 0.3  # height at which the automatic sequence stops raising, m
    seq_hold_s: 4.0  # time the automatic sequence holds at working height, s
    inject_faults: ""  # comma-separated active faults, e.g. 'overload,clamp_leak'; known: supply_pressure_loss, power_loss, b2_chatter, b2_stuck_open, b2_stuck_closed, a1_stuck_closed, a1_stuck_open, x1_frozen, p2_frozen, overload, clamp_leak, y2_coil_open
    fault_name: "supply_pressure_loss"  # fault toggled by the lift/fault SetBool service
