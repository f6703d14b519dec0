"""The workcell: the youBot and the hydraulic lift as one cell (issue 15).

``zone`` decides, from the robot's measured configuration, how far the robot is from the lift's
keep-out zone. Pure: no rclpy.
"""
