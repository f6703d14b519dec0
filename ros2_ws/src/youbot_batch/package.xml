<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_batch</name>
  <version>0.1.0</version>
  <description>The batch tools, without ROS, above the robot and the workcell: youbot-sim (a robot or a workcell config), youbot-tune (the gain sweep) and youbot-capstone (the capstone submission pack, each run checked in MuJoCo).</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>youbot_core</exec_depend>
  <exec_depend>youbot_mujoco</exec_depend>
  <exec_depend>youbot_cell</exec_depend>
  <exec_depend>youbot_physics</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
