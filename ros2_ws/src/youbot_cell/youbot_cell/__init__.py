"""The workcell: the youBot and the hydraulic lift as one cell, with verified cross-interlocks.

Pure modules (no rclpy): ``config`` (the ``cell.*`` group, and ``CellSimConfig``: the robot's config with
it, which the tools above both layers read), ``zone`` (the robot's clearance from the lift's keep-out cylinder),
``supervisor`` (the declared table), ``cell_inputs`` and ``cell_step`` (one tick from
measurements), ``cell_plan`` (the gated reference), ``zone_guard`` (the controller's guard),
``cell_invariants`` and ``cell_report`` (checks on the physical truth, the summary), ``cell_sim``
(the batch cell) and ``timeline``; the ROS shells are ``cell_node`` and the cell's variants of the robot's
and the lift's nodes (``cell_*_node``, started under the same names). See the README's "Workcell".
"""
