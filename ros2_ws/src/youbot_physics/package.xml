<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_physics</name>
  <version>0.1.0</version>
  <description>The physics check: a recorded run (scene-6 CSV or bag) replayed in MuJoCo; the grasp, the carry, the place and forbidden collisions.</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <!-- pip only (no rosdep key), pinned in requirements.txt and installed by docker/Dockerfile: mujoco -->
  <exec_depend>youbot_core</exec_depend>
  <exec_depend>youbot_mujoco</exec_depend>
  <exec_depend>youbot_cell</exec_depend>
  <exec_depend>youbot_analysis</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
