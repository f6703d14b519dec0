<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_core</name>
  <version>0.1.0</version>
  <description>Pure-Python youBot mobile manipulation core (no rclpy): SE(3), kinematics, mecanum odometry, trajectory generation, FF+PI task-space control, the kinematic plant with a cube model, and the closed loop the batch tools run (youbot_batch).</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- No rosdep key at the version the kernel needs: numba (the compiled servo kernel,
       youbot_core/kernel.py) is installed with pip at the version pinned in requirements.txt
       (the docker image does this). Without it youbot_core falls back to its numpy reference. -->
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
