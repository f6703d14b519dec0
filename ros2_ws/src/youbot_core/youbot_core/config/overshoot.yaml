# The product configuration: one ROS 2 params file for the batch simulator (youbot-sim)
# and for every node of the graph (--ros-args --params-file). Units are SI (REP-103).
# "overshoot": the default task with Ki = 6 (damping ratio Kp/(2*sqrt(Ki)) = 0.41) and the
# textbook integral (anti_windup: none, the capstone's law): the error overshoots by about 36% per
# component and rings before it settles, yet the cube is placed.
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
      ki: 6.0                                  # 1/s^2
      k: 1                                     # servo ticks per 0.01 s (100*k Hz)
      pinv_tol: 0.005                          # relative; see ControlConfig for why not 1e-3
      wheel_weight: 30.0                       # weighted pinv: wheels scaled by 30 (1 = plain capstone pinv)
      posture_gain: 3.0                        # 1/s, null-space pull toward mid-range joints (0 = off)
      anti_windup: none                        # the textbook integral: this deliverable shows its overshoot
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
# 16 s, inside the robot task's 20 s.
lift_node:
  ros__parameters:
    auto_sequence: true
    seq_start_s: 0.5
    working_height_m: 0.3
    seq_hold_s: 4.0
