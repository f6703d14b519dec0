"""Odometry node: mecanum wheel odometry from joint states to nav_msgs/Odometry."""
