"""Graph description, launcher (youbot-launch), MCAP recorder and configuration of the youBot pick-and-place graph."""
