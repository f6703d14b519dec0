"""The run in a physics engine: MuJoCo checks the grasp, the carry, the place and collisions (youbot-physics)."""
