<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_cell</name>
  <version>0.1.0</version>
  <description>The workcell: robot and lift as one cell; the lift zone, the supervisor and its cross-interlocks, the batch cell and cell_node.</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>lift_hydraulics</exec_depend>
  <exec_depend>youbot_core</exec_depend>
  <exec_depend>youbot_mujoco</exec_depend>
  <exec_depend>youbot_ros</exec_depend>
  <exec_depend>youbot_traj</exec_depend>
  <exec_depend>youbot_control</exec_depend>
  <exec_depend>youbot_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
