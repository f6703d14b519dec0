"""Graph description, launcher (youbot-launch), the ros2 launch file and youbot-replay of the youBot pick-and-place graph."""
