"""The youBot in MuJoCo: the MJCF built from youbot_description, the physics world, the plant that steps it."""
