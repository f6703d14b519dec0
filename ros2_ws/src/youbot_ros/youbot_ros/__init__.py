"""ROS glue shared by the youBot nodes: QoS profiles, topic names, message <-> array conversions, declared
parameters and the node entry-point wrapper."""
