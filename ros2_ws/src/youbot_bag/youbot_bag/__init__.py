"""The graph's bags: rosbag2 directories with MCAP storage.

:mod:`.recorder` records the graph (the ``recorder`` node) and :mod:`.scene` adds the robot, the
cube and the lift for Foxglove when it closes; :mod:`.recover` is ``youbot-bag-recover``,
:mod:`.bag_play` is ``youbot-bag-play``; :mod:`.mcap_scan` walks an MCAP file record by record,
:mod:`.cdr` reads a payload's stamp, :mod:`.bag_qos` converts QoS between a bag and rclpy.
Nothing here imports the analysis or the launch package.
"""
