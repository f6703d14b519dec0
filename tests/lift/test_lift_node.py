"""lift_node on an in-process executor: real rclpy nodes, /clock driven by the test, no mocks."""

from __future__ import annotations

import pytest

import rclpy  # noqa: E402

from builtin_interfaces.msg import Time  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Bool, String  # noqa: E402
from std_srvs.srv import SetBool, Trigger  # noqa: E402
from youbot_core.errors import ConfigError  # noqa: E402

from lift_hydraulics.node import LiftNode  # noqa: E402

DT = 0.01


class Rig:
    """The lift node plus a test node that publishes /clock, calls services and records topics."""

    def __init__(self, ros_context, executor, spin_until, **params) -> None:
        overrides = [Parameter(k, value=v) for k, v in {"auto_sequence": False, **params}.items()]
        self.lift = LiftNode(context=ros_context, parameter_overrides=overrides)
        self.test = rclpy.create_node("lift_test_driver", context=ros_context)
        executor.add_node(self.lift)
        executor.add_node(self.test)
        self.spin_until = spin_until
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        self.clock = self.test.create_publisher(Clock, "/clock", qos)
        self.states: list[str] = []
        self.diagnostics: list[DiagnosticArray] = []
        self.joints: list[JointState] = []
        self.y1: list[bool] = []
        self.test.create_subscription(String, "lift/state", lambda m: self.states.append(m.data), qos)
        self.test.create_subscription(DiagnosticArray, "diagnostics", self.diagnostics.append, qos)
        self.test.create_subscription(JointState, "lift/joint_states", self.joints.append, qos)
        self.test.create_subscription(Bool, "lift/y1", lambda m: self.y1.append(m.data), qos)
        self.t = 0.0
        self.scans = 0
        assert spin_until(lambda: self.clock.get_subscription_count() > 0 and
                          self.test.count_publishers("lift/state") > 0)

    def run(self, seconds: float) -> None:
        """Publish /clock one scan at a time; each message must produce exactly one scan."""
        for _ in range(int(round(seconds / DT))):
            self.t += DT
            sec = int(self.t)
            self.clock.publish(Clock(clock=Time(sec=sec, nanosec=int(round((self.t - sec) * 1e9)))))
            self.scans += 1
            assert self.spin_until(lambda: min(len(self.states), len(self.diagnostics), len(self.joints),
                                               len(self.y1)) >= self.scans)

    def call(self, srv_type, name: str, request):
        client = self.test.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=5.0)
        future = client.call_async(request)
        assert self.spin_until(future.done)
        self.test.destroy_client(client)
        return future.result()

    def trigger(self, name: str) -> Trigger.Response:
        return self.call(Trigger, f"lift/{name}", Trigger.Request())

    def set_bool(self, name: str, value: bool) -> SetBool.Response:
        return self.call(SetBool, f"lift/{name}", SetBool.Request(data=value))

    def clamp(self) -> None:
        assert self.set_bool("clamp", True).success
        self.run(2.5)
        assert self.states[-1] == "CLAMPED"


@pytest.fixture
def rig(ros_context, executor, spin_until) -> Rig:
    return Rig(ros_context, executor, spin_until)


def _values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_refused_service_call_carries_its_reason(rig: Rig) -> None:
    rig.run(0.05)
    response = rig.trigger("raise")
    assert not response.success
    assert response.message == "raise refused: clamps not confirmed (clamps released)"
    rig.run(0.02)
    status = rig.diagnostics[-1].status[0]
    assert _values(status)["last_refusal"] == "raise refused: clamps not confirmed (clamps released)"


def test_release_refused_away_from_home_over_ros(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.4)
    response = rig.set_bool("clamp", False)
    assert not response.success
    assert response.message == "release refused: lift not at home (A1 open)"


def test_hold_to_run_stops_motion_when_the_refresh_is_missing(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.3)
    assert rig.states[-1] == "RAISING"
    assert rig.trigger("raise").success  # refresh: valid for another 0.5 s of scan time
    rig.run(0.4)
    assert rig.states[-1] == "RAISING"
    rig.run(0.2)  # 0.6 s since the last refresh
    assert rig.states[-1] == "CLAMPED" and rig.y1[-1] is False
    height = rig.joints[-1].position[0]
    rig.run(0.5)
    assert rig.joints[-1].position[0] == pytest.approx(height, abs=1e-5)  # held by the check valve
    assert rig.joints[-1].name == ["lift_cylinder", "lift_clamp"]


def test_one_message_per_topic_per_scan_stamped_with_scan_time(rig: Rig) -> None:
    rig.run(0.1)
    assert len(rig.states) == len(rig.joints) == len(rig.diagnostics) == 10
    stamps = [j.header.stamp.sec + j.header.stamp.nanosec * 1e-9 for j in rig.joints]
    assert stamps == pytest.approx([DT * (i + 1) for i in range(10)], abs=1e-6)


def test_faults_are_published_on_diagnostics(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.2)
    result = rig.lift.set_parameters([Parameter("inject_faults", value="b2_stuck_open")])[0]
    assert result.successful
    rig.run(0.05)
    status = rig.diagnostics[-1].status[0]
    assert status.level == DiagnosticStatus.ERROR
    assert status.message == "FAULT: B2 lost while raising"
    assert _values(status)["injected_faults"] == "b2_stuck_open"


def test_fault_service_toggles_the_named_fault(rig: Rig) -> None:
    assert rig.lift.set_parameters([Parameter("fault_name", value="overload")])[0].successful
    response = rig.set_bool("fault", True)
    assert response.success and response.message == "fault overload injected"
    assert rig.lift.get_parameter("inject_faults").value == "overload"
    rig.run(0.02)
    assert _values(rig.diagnostics[-1].status[0])["injected_faults"] == "overload"
    assert rig.diagnostics[-1].status[0].level == DiagnosticStatus.WARN
    assert rig.set_bool("fault", False).success
    assert rig.lift.get_parameter("inject_faults").value == ""


def test_estop_service_stops_motion_and_requires_reset(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.2)
    assert rig.set_bool("estop", True).success
    rig.run(0.01)
    assert rig.states[-1] == "ESTOP" and rig.y1[-1] is False
    response = rig.trigger("reset")
    assert not response.success and response.message == "reset refused: E-stop still pressed"
    assert rig.set_bool("estop", False).success
    assert rig.trigger("reset").success
    rig.run(0.05)
    assert rig.states[-1] == "CLAMPED"


def test_out_of_range_runtime_change_is_rejected_with_the_reason(rig: Rig) -> None:
    result = rig.lift.set_parameters([Parameter("hold_to_run_window_s", value=-1.0)])[0]
    assert not result.successful
    assert result.reason == "parameter 'hold_to_run_window_s' = -1.0 is out of range: must be > 0.0 and <= 5.0"
    result = rig.lift.set_parameters([Parameter("inject_faults", value="flat_tyre")])[0]
    assert not result.successful and "'flat_tyre' is not a known fault" in result.reason


def test_bad_startup_parameter_refuses_to_start(ros_context) -> None:
    with pytest.raises(ConfigError, match="parameter 'load_kg' = -5.0 is out of range"):
        LiftNode(context=ros_context, parameter_overrides=[Parameter("load_kg", value=-5.0)])


def test_auto_sequence_clamps_and_raises_on_sim_time(ros_context, executor, spin_until) -> None:
    rig = Rig(ros_context, executor, spin_until, auto_sequence=True)
    rig.run(0.95)
    assert set(rig.states) == {"UNCLAMPED"}
    rig.run(2.5)  # clamp at 1.0 s, confirmed at about 2.9 s, raising from then on
    assert "CLAMPING" in rig.states and rig.states[-1] == "RAISING"
