"""Controller node: feedforward + PI task-space control through youbot_core.servo (the compiled control step)."""
