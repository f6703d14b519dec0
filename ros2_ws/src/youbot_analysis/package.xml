<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_analysis</name>
  <version>0.1.0</version>
  <description>Analysis of a recorded run (youbot-analyze): capstone files, plots, animation, report; the comparison of two runs, which youbot-replay's verdict uses too.</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>youbot_core</exec_depend>
  <exec_depend>youbot_ros</exec_depend>
  <exec_depend>youbot_bag</exec_depend>
  <exec_depend>youbot_cell</exec_depend>
  <exec_depend>youbot_description</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
