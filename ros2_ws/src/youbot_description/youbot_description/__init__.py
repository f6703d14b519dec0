"""youBot and lift URDFs, their kinematics, the scene and the Foxglove layout (pure Python, no rclpy)."""
