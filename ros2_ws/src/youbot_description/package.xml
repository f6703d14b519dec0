<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_description</name>
  <version>0.1.0</version>
  <description>URDFs of the youBot and of the hydraulic lift (primitive geometry, kinematics generated from youbot_core.model), their forward kinematics as robot_state_publisher computes it, and the Foxglove layout.</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>youbot_core</exec_depend>
  <exec_depend>lift_hydraulics</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
