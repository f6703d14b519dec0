<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>youbot_bag</name>
  <version>0.1.0</version>
  <description>The graph's bags: the MCAP recorder and the scene it writes, one reader (open_bag), recovery (youbot-bag-recover) and playback (youbot-bag-play).</description>
  <maintainer email="dev@example.com">youBot product team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>youbot_core</exec_depend>
  <exec_depend>youbot_ros</exec_depend>
  <exec_depend>youbot_description</exec_depend>
  <exec_depend>youbot_cell</exec_depend>
  <exec_depend>lift_hydraulics</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- No rosdep keys, installed with pip at the versions pinned in requirements.txt (the docker
       image does this): rosbags (the rosbag2/MCAP writer of the recorder and the reader's fallback for
       compressed and non-MCAP bags) mcap (the reference reader of a truncated MCAP) and foxglove-sdk (import foxglove: the live view's
       WebSocket server, youbot_bag.live). -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
