"""The batch tools, without ROS: ``youbot-sim`` (``cli_sim``: a robot config through youbot_core's closed
loop, a workcell config through youbot_cell's batch cell), ``youbot-tune`` (``cli_tune``) and
``youbot-capstone`` (``cli_capstone``, each run checked by youbot_physics). They sit above the robot's core
and the workcell, so each imports what it runs directly."""
