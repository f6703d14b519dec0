"""The recorder node: its end (drain), its start (the awaited publishers), the types it logs at their stamp."""

from __future__ import annotations

from youbot_bag.recorder import STAMPED_TYPES
from youbot_ros import qos


def test_drain_receives_what_is_queued_even_when_the_last_message_is_long_past(ros_context, executor, tmp_path) -> None:
    """The end of a recording (recorder.drain, used by the in-process graph, the recorder process and the
    replay): under load the plant's final tick came > 0.3 s after the recorder's previous message, drain
    returned at once, and the final /clock, /plant/result and the controller's last /ee_error were lost
    (a short-run bag lacked its last tick). What is queued when drain is called must be recorded."""
    import time

    import rclpy
    from std_msgs.msg import String

    from youbot_bag.recorder import Recorder, drain

    recorder = Recorder(tmp_path / "bag", [("/plant/result", "std_msgs/msg/String")], context=ros_context)
    node = rclpy.create_node("finisher", context=ros_context)
    pub = node.create_publisher(String, "/plant/result", qos.LATCHED)
    for n in (recorder, node):
        executor.add_node(n)
    deadline = time.monotonic() + 30
    while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    assert pub.get_subscription_count() == 1
    try:
        recorder.last_message = time.monotonic() - 10.0  # the previous message, long ago
        pub.publish(String(data='{"success": true}'))
        drain(executor, recorder)
        assert recorder.counts["/plant/result"] == 1
    finally:
        recorder.close()
        for n in (recorder, node):
            executor.remove_node(n)
            n.destroy_node()


def test_the_recorder_takes_joint_states_only_once_every_awaited_topic_has_a_publisher(
        tmp_path, ros_context, executor, spin_until) -> None:
    """With ``await_publishers`` the recorder's /joint_states subscription (which the plant's start waits
    for) appears only after a publisher on each awaited topic has been matched; until then the plant
    would see one subscriber fewer and not tick, so no awaited topic's first ticks go unrecorded."""
    import rclpy
    from rclpy.parameter import Parameter
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from youbot_bag.recorder import Recorder
    from youbot_bringup.graph import awaited_publishers

    assert "/odom" in awaited_publishers(["odometry_node"]) and "/joint_states" not in awaited_publishers(["plant_node"])
    recorded = [("/joint_states", "sensor_msgs/msg/JointState"), ("/odom", "nav_msgs/msg/Odometry"),
                ("/plant/result", "std_msgs/msg/String")]
    recorder = Recorder(tmp_path / "bag", recorded, context=ros_context,
                        parameter_overrides=[Parameter("await_publishers", value="/odom,/plant/result")])
    plant = rclpy.create_node("plant_stand_in", context=ros_context)
    states = plant.create_publisher(JointState, "/joint_states", qos.STREAM)
    plant.create_publisher(String, "/plant/result", qos.LATCHED)
    for n in (recorder, plant):
        executor.add_node(n)
    try:
        spin_until(lambda: recorder.unmatched() == ["/odom"], timeout_s=30)
        spin_until(lambda: False, timeout_s=0.5)
        assert recorder.unmatched() == ["/odom"] and states.get_subscription_count() == 0
        odometry = rclpy.create_node("odometry_stand_in", context=ros_context)
        odometry.create_publisher(Odometry, "/odom", qos.STREAM)
        executor.add_node(odometry)
        assert spin_until(lambda: states.get_subscription_count() == 1, timeout_s=30)
        assert recorder.unmatched() == []
    finally:
        recorder.close()


def test_stamped_types_are_read_from_the_definitions():
    """The recorder's stamped types (log time = header stamp) come from the message definitions; on the
    graph's topics they are exactly the ones that begin with a Header or a Time."""
    assert STAMPED_TYPES == {
        "rosgraph_msgs/msg/Clock", "sensor_msgs/msg/JointState", "nav_msgs/msg/Odometry", "nav_msgs/msg/Path",
        "geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/TwistStamped", "trajectory_msgs/msg/JointTrajectory",
        "diagnostic_msgs/msg/DiagnosticArray"}
