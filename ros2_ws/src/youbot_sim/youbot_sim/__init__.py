"""Kinematic plant simulator node: arm, wheels, gripper and cube; owns simulated time."""
