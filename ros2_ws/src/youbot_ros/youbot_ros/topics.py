"""Default topic and service names of the graph. Nodes use these relative names, so
``--ros-args -r old:=new`` or a namespace remaps them.

| topic | type | publisher | subscribers |
|---|---|---|---|
| /clock | rosgraph_msgs/Clock | plant | every node (use_sim_time), trajectory |
| /joint_states | sensor_msgs/JointState | plant | odometry, controller |
| /ground_truth/odom | nav_msgs/Odometry | plant | (recorder) |
| /cube/pose | geometry_msgs/PoseStamped | plant | (recorder) |
| /plant/result | std_msgs/String (JSON) | plant | launcher |
| /task/config | std_msgs/String (JSON) | plant | (recorder, analysis) |
| /odom | nav_msgs/Odometry | odometry | controller |
| /reference/plan | trajectory_msgs/JointTrajectory | trajectory | plant |
| /reference/path | nav_msgs/Path | trajectory | (visualisation) |
| /reference/current | trajectory_msgs/JointTrajectory | trajectory | controller |
| /arm/command | sensor_msgs/JointState (velocity) | controller | plant |
| /gripper/command | sensor_msgs/JointState (position 0/1) | controller | plant |
| /cmd_vel | geometry_msgs/Twist | controller | plant |
| /ee_error | geometry_msgs/TwistStamped | controller | (recorder) |
| /diagnostics | diagnostic_msgs/DiagnosticArray | controller, plant, lift | (recorder) |
"""

CLOCK = "/clock"
JOINT_STATES = "joint_states"
GROUND_TRUTH = "ground_truth/odom"
CUBE_POSE = "cube/pose"
PLANT_RESULT = "plant/result"
PLANT_START = "plant/start"
TASK_CONFIG = "task/config"
ODOM = "odom"
PLAN = "reference/plan"
PATH = "reference/path"
REFERENCE = "reference/current"
ARM_COMMAND = "arm/command"
GRIPPER_COMMAND = "gripper/command"
CMD_VEL = "cmd_vel"
EE_ERROR = "ee_error"
DIAGNOSTICS = "/diagnostics"

#: Frames (REP-105).
ODOM_FRAME = "odom"
BASE_FRAME = "base_footprint"
