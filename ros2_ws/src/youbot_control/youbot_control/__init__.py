"""Controller node: feedforward + PI task-space control through youbot_core.feedback_control."""
