"""The workcell: the youBot and the hydraulic lift as one cell, with verified cross-interlocks.

Pure modules (no rclpy): ``zone`` (the robot's clearance from the lift's keep-out cylinder),
``supervisor`` (the declared table), ``cell_inputs`` and ``cell_step`` (one tick from
measurements), ``cell_plan`` (the gated reference), ``zone_guard`` (the controller's guard),
``cell_invariants`` and ``cell_report`` (checks on the physical truth, the summary), ``cell_sim``
(the batch cell) and ``timeline``; the ROS shell is ``cell_node``. See the README's "Workcell".
"""
