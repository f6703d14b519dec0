<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_bringup</name>
  <version>0.1.0</version>
  <description>Graph description, launcher (youbot-launch), the ros2 launch file and youbot-replay of the youBot pick-and-place graph.</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>youbot_core</exec_depend>
  <exec_depend>youbot_ros</exec_depend>
  <exec_depend>youbot_bag</exec_depend>
  <exec_depend>youbot_analysis</exec_depend>
  <exec_depend>youbot_cell</exec_depend>
  <exec_depend>youbot_traj</exec_depend>
  <exec_depend>youbot_control</exec_depend>
  <exec_depend>youbot_odom</exec_depend>
  <exec_depend>youbot_sim</exec_depend>
  <exec_depend>lift_hydraulics</exec_depend>
  <exec_depend>youbot_description</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
