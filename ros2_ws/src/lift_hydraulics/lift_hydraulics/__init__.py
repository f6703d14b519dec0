"""Workshop hydraulic lift: sizing formulas, cylinder physics, interlock PLC logic and its ROS shell."""
