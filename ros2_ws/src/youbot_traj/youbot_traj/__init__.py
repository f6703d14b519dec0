"""Trajectory node: publishes the eight-segment pick-and-place reference (whole plan latched, current reference every tick)."""
