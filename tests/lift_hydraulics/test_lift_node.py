"""lift_node on an in-process executor: real rclpy nodes, /clock driven by the test, no mocks; the installed
executable for the entry point (exit codes, SIGTERM)."""

from __future__ import annotations

import os
import signal
import subprocess
from pathlib import Path

import pytest

import rclpy  # noqa: E402

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_srvs.srv import SetBool, Trigger  # noqa: E402
from youbot_bringup.graph import LIFT_TOPICS  # noqa: E402
from youbot_bringup.launcher import find_executable  # noqa: E402
from youbot_bag.legacy import lift_pressures, lift_value  # noqa: E402
from youbot_bag.recorder import Recorder  # noqa: E402
from youbot_core.errors import ConfigError  # noqa: E402
from youbot_ros import qos, topics  # noqa: E402
from youbot_ros.convert import ns_to_time, time_to_ns  # noqa: E402

from lift_hydraulics.emulator import EmulatorState, scan  # noqa: E402
from lift_hydraulics.interlock import InterlockConfig  # noqa: E402
from lift_hydraulics.lift_params import LiftParams  # noqa: E402
from lift_hydraulics.node import IDLE_PERIOD_NS, STATE_PERIOD_NS, LiftNode  # noqa: E402

DT_NS = 10_000_000
SIGNALS = topics.LIFT_SIGNALS


class Rig:
    """The lift node plus a test node that publishes /clock, calls services and records topics."""

    def __init__(self, ros_context, executor, spin_until, *, before=None, **params) -> None:
        self.executor, self.spin_until = executor, spin_until
        self.test = rclpy.create_node("lift_test_driver", context=ros_context)
        executor.add_node(self.test)
        self.recorder = before(ros_context) if before else None  # started before the lift node
        if self.recorder is not None:
            executor.add_node(self.recorder)
        overrides = [Parameter(k, value=v) for k, v in {"auto_sequence": False, **params}.items()]
        self.lift = LiftNode(context=ros_context, parameter_overrides=overrides)
        executor.add_node(self.lift)
        keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        self.clock = self.test.create_publisher(Clock, "/clock", keep_all)
        self.got: dict[str, list] = {}
        for name in SIGNALS:
            self._listen(JointState, topics.LIFT_SIGNAL_TOPICS[name], name)
        self._listen(JointState, topics.LIFT_STATE, "state")
        self._listen(JointState, topics.LIFT_JOINT_STATES, "joints")
        self._listen(JointState, topics.LIFT_PRESSURES, "pressures")
        self._listen(DiagnosticArray, "diagnostics", "diagnostics")
        self.t_ns = 0
        assert spin_until(lambda: self.clock.get_subscription_count() > 0 and
                          self.test.count_publishers("lift/state") > 0)

    def _listen(self, msg_type, topic: str, key: str) -> None:
        self.got[key] = []
        self.test.create_subscription(msg_type, topic, self.got[key].append, qos.profile(topics.spec(topic).qos))

    def run(self, seconds: float) -> None:
        """Publish /clock one scan at a time; each message must produce exactly one scan."""
        for _ in range(int(round(seconds * 1e9 / DT_NS))):
            self.t_ns += DT_NS
            target = self.lift.scans + 1
            self.clock.publish(Clock(clock=ns_to_time(self.t_ns)))
            assert self.spin_until(lambda: self.lift.scans >= target)
        self.settle()

    def settle(self) -> None:
        """Let every published message arrive."""
        assert self.spin_until(lambda: all(len(self.got[k]) == self.lift.published[topics.spec(t).path]
                                           for k, t in self.topic_keys())
                               and len(self.got["diagnostics"]) == self.lift.published_diagnostics)

    def topic_keys(self):
        return [*((n, topics.LIFT_SIGNAL_TOPICS[n]) for n in SIGNALS), ("state", topics.LIFT_STATE),
                ("joints", topics.LIFT_JOINT_STATES), ("pressures", topics.LIFT_PRESSURES)]

    def values(self, key: str) -> list:
        return [lift_value(m) for m in self.got[key]]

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

    def state(self) -> str:
        return lift_value(self.got["state"][-1])

    def status(self) -> DiagnosticStatus:
        self.settle()
        return self.got["diagnostics"][-1].status[0]

    def clamp(self) -> None:
        assert self.set_bool("clamp", True).success
        self.run(2.5)
        assert self.state() == "CLAMPED"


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
    assert _values(rig.status())["last_refusal"] == "raise refused: clamps not confirmed (clamps released)"


def test_release_refused_away_from_home_over_ros(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.4)
    assert rig.trigger("stop").success
    rig.run(0.02)
    response = rig.set_bool("clamp", False)
    assert not response.success and response.message == "release refused: lift not at home (A1 open)"


def test_hold_to_run_stops_motion_when_the_refresh_is_missing(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.3)
    assert rig.state() == "RAISING"
    assert rig.trigger("raise").success  # refresh: valid for another 0.5 s of scan time
    rig.run(0.4)
    assert rig.state() == "RAISING"
    rig.run(0.2)  # 0.6 s since the last refresh
    assert rig.state() == "CLAMPED" and rig.values("y1")[-1] is False
    height = rig.lift._lift.emu.plant.position_m
    rig.run(0.5)
    assert rig.lift._lift.emu.plant.position_m == pytest.approx(height, abs=1e-5)  # held by the counterbalance valve
    assert rig.got["joints"][-1].name == ["lift_cylinder", "lift_clamp"]


def test_raise_and_lower_together_are_refused_and_stop_the_lift(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.2)
    response = rig.trigger("lower")
    assert not response.success
    assert response.message == "lower refused: raise is held; raise and lower together are refused"
    rig.run(0.02)
    assert rig.state() == "CLAMPED" and rig.values("y1")[-1] is False and rig.values("yn1") == [False]


def test_signals_are_published_on_change_only(rig: Rig) -> None:
    rig.run(0.05)
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.3)
    assert rig.trigger("stop").success
    rig.run(1.0)
    assert rig.values("y1") == [False, True, False]
    assert rig.values("y2") == [False, True] and rig.values("pump") == [False, True]
    assert rig.values("yn1") == [False] and rig.values("yn2") == [False]
    assert rig.values("a1") == [True, False]
    assert rig.values("state") == ["UNCLAMPED", "CLAMPING", "CLAMPED", "RAISING", "CLAMPED"]


def test_a_late_subscriber_gets_the_current_value_of_every_signal(rig: Rig) -> None:
    rig.clamp()
    late: dict[str, list] = {}
    for name in (*SIGNALS, "state"):
        topic = topics.LIFT_STATE if name == "state" else topics.LIFT_SIGNAL_TOPICS[name]
        late[name] = []
        rig.test.create_subscription(JointState, topic, late[name].append,
                                     qos.profile(topics.spec(topic).qos))
    assert rig.spin_until(lambda: all(
        len(msgs) == rig.lift.published[topics.spec("lift/state" if n == "state" else f"lift/{n}").path]
        for n, msgs in late.items()))  # the history replayed to a late joiner ends on the current value
    current = {name: lift_value(msgs[-1]) for name, msgs in late.items()}
    assert current == {"y1": False, "yn1": False, "y2": True, "yn2": False, "pump": True, "b2": True, "a1": True,
                       "state": "CLAMPED"}


def test_joint_states_at_10_hz_while_moving_and_1_hz_idle_with_integer_ns_stamps(rig: Rig) -> None:
    rig.run(3.0)  # idle: the first scan, then once a second
    stamps = [time_to_ns(m.header.stamp) for m in rig.got["joints"]]
    assert stamps == [DT_NS, DT_NS + IDLE_PERIOD_NS, DT_NS + 2 * IDLE_PERIOD_NS]
    rig.clamp()
    n0 = len(rig.got["joints"])
    assert rig.trigger("raise").success
    rig.run(0.45)
    moving = rig.got["joints"][n0:]
    gaps = {time_to_ns(b.header.stamp) - time_to_ns(a.header.stamp) for a, b in zip(moving, moving[1:])}
    assert gaps <= {STATE_PERIOD_NS, DT_NS}  # 10 Hz while moving, plus the start edge
    assert moving[0].velocity[0] == 0.0 or moving[1].velocity[0] > 0.0  # the start is on the timeline
    assert all(m.name == ["lift_cylinder", "lift_clamp"] for m in moving)
    assert len(rig.got["pressures"]) == len(rig.got["joints"])
    assert lift_pressures(rig.got["pressures"][-1])[2] == pytest.approx(rig.lift._lift.last.line_pressure_pa)
    assert list(rig.got["pressures"][-1].name) == ["lift_pa", "clamp_pa", "line_pa"]


def test_diagnostics_at_1_hz_and_on_change(rig: Rig) -> None:
    rig.run(2.5)
    stamps = [time_to_ns(m.header.stamp) for m in rig.got["diagnostics"]]
    assert stamps == [DT_NS, DT_NS + IDLE_PERIOD_NS, DT_NS + 2 * IDLE_PERIOD_NS]
    n0 = len(rig.got["diagnostics"])
    assert rig.set_bool("clamp", True).success
    rig.run(0.02)
    assert rig.spin_until(lambda: len(rig.got["diagnostics"]) > n0)
    assert rig.got["diagnostics"][n0].status[0].message == "CLAMPING"  # published in the scan it changed


def test_b2_lost_at_height_is_an_error_diagnostic(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.4)
    assert rig.trigger("stop").success
    rig.run(0.1)
    assert rig.lift.set_parameters([Parameter("inject_faults", value="b2_stuck_open")])[0].successful
    rig.run(0.02)
    status = rig.status()
    assert status.level == DiagnosticStatus.ERROR
    # the scan B2 drops: confirmation lost; from the next (the clamps locked) the hold monitor's B2 channel
    assert status.message == "FAULT: clamp confirmation lost while holding (B2 open)" or status.message.startswith(
        "FAULT: clamp hold margin gone: B2 opened with the clamps locked"
    ), status.message
    assert _values(status)["injected_faults"] == "b2_stuck_open" and _values(status)["clamped"] == "True"


def test_fault_service_toggles_the_named_fault(rig: Rig) -> None:
    assert rig.lift.set_parameters([Parameter("fault_name", value="overload")])[0].successful
    response = rig.set_bool("fault", True)
    assert response.success and response.message == "fault overload injected"
    assert rig.lift.get_parameter("inject_faults").value == "overload"
    rig.run(0.02)
    assert _values(rig.status())["injected_faults"] == "overload" and rig.status().level == DiagnosticStatus.WARN
    assert rig.set_bool("fault", False).success
    assert rig.lift.get_parameter("inject_faults").value == ""


def test_estop_service_stops_everything_and_requires_reset(rig: Rig) -> None:
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.2)
    assert rig.set_bool("estop", True).success
    rig.run(0.01)
    assert rig.state() == "ESTOP" and not any(rig.values(n)[-1] for n in ("y1", "yn1", "y2", "yn2", "pump"))
    response = rig.trigger("reset")
    assert not response.success and response.message == "reset refused: E-stop still pressed"
    assert rig.set_bool("estop", False).success
    assert rig.trigger("reset").success
    rig.run(0.05)
    assert rig.state() == "HELD" and rig.values("pump")[-1] is False  # nothing moves until a new command


def test_an_estop_pressed_and_released_between_two_scans_still_stops(rig: Rig) -> None:
    """The button latches (ISO 13850, attack-27): lift/estop true then false before the next scan is a press."""
    rig.clamp()
    assert rig.trigger("raise").success
    rig.run(0.2)
    assert rig.set_bool("estop", True).success and rig.set_bool("estop", False).success
    rig.run(0.01)
    assert rig.state() == "ESTOP" and not any(rig.values(n)[-1] for n in ("y1", "yn1", "y2", "yn2", "pump"))


def test_out_of_range_runtime_change_is_rejected_with_the_reason(rig: Rig) -> None:
    result = rig.lift.set_parameters([Parameter("hold_to_run_window_s", value=-1.0)])[0]
    assert not result.successful
    assert result.reason == "parameter 'hold_to_run_window_s' = -1.0 is out of range: must be > 0.0 and <= 1.0"
    result = rig.lift.set_parameters([Parameter("inject_faults", value="flat_tyre")])[0]
    assert not result.successful and "'flat_tyre' is not a known fault" in result.reason


def test_bad_startup_parameter_refuses_to_start(ros_context) -> None:
    with pytest.raises(ConfigError, match="parameter 'load_kg' = -5.0 is out of range"):
        LiftNode(context=ros_context, parameter_overrides=[Parameter("load_kg", value=-5.0)])


def test_a_vanishing_rod_refuses_to_start_naming_it(ros_context) -> None:
    """``rod_m`` = 1e-200 is inside its declared range, but its area vanishes beside the bore (the lower/raise speed
    ratio is 1 in floating point): the start-up refuses it as lift-scenario does (attack-27c F2), not with a
    ZeroDivisionError."""
    with pytest.raises(ConfigError, match="rod_m = 1e-200, bore_m = 0.1: the rod's area vanishes"):
        LiftNode(context=ros_context, parameter_overrides=[Parameter("rod_m", value=1e-200)])


def test_auto_sequence_runs_the_emulators_timeline(ros_context, executor, spin_until) -> None:
    rig = Rig(ros_context, executor, spin_until, auto_sequence=True)
    rig.run(3.5)
    # the same sequence on the pure emulator, scan for scan
    from lift_hydraulics.sequence import SequenceState, next_command
    p = LiftParams()
    config, emu, seq, last, states = InterlockConfig.from_params(p), EmulatorState(), SequenceState(), None, []
    for k in range(1, 351):
        seq, command = next_command(seq, k * 0.01, last, p)
        emu, last = scan(emu.__class__(t=k * 0.01, plant=emu.plant, logic=emu.logic), command, False, frozenset(),
                         p, config, 0.01)
        if not states or states[-1] != last.state:
            states.append(last.state)
    assert rig.values("state") == states == ["UNCLAMPED", "CLAMPING", "CLAMPED", "RAISING"]


def test_the_recorder_started_first_records_every_change(ros_context, executor, spin_until, tmp_path: Path) -> None:
    """The signals change every scan under B2 chatter: every message the node published is in the bag."""
    rig = Rig(ros_context, executor, spin_until, auto_sequence=True, seq_start_s=0.2, working_height_m=0.05,
              seq_hold_s=0.5, before=lambda ctx: Recorder(tmp_path / "bag", recorded=LIFT_TOPICS, context=ctx))
    rig.run(3.5)
    assert rig.lift.set_parameters([Parameter("inject_faults", value="b2_chatter")])[0].successful
    rig.run(3.5)
    assert rig.spin_until(lambda: all(rig.recorder.counts[t] == n for t, n in rig.lift.published.items()))
    rig.recorder.close()
    assert rig.lift.published["/lift/b2"] > 300  # about one change a scan
    assert rig.recorder.counts == {t: n for t, n in rig.lift.published.items()}


def _lift_node(tmp_path: Path, *ros_args: str) -> subprocess.Popen:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.Popen([str(find_executable("lift_hydraulics", "lift_node")), "--ros-args", *ros_args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)


def test_lift_node_exits_2_naming_a_bad_parameter(tmp_path: Path) -> None:
    proc = _lift_node(tmp_path, "-p", "load_kg:=-5.0")
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert "refusing to start: parameter 'load_kg' = -5.0 is out of range" in err and "Traceback" not in err


def test_lift_node_exits_0_on_sigterm(tmp_path: Path, ros_context, executor, spin_until) -> None:
    proc = _lift_node(tmp_path, "-p", "scan_source:=timer")
    probe = rclpy.create_node("lift_probe", context=ros_context)
    executor.add_node(probe)
    states: list[JointState] = []
    probe.create_subscription(JointState, topics.LIFT_STATE, states.append, qos.profile(topics.spec(topics.LIFT_STATE).qos))
    try:
        # A scan has run, so the node is fully built and spinning (60 s guards a hung start; no timing claim).
        assert spin_until(lambda: bool(states), timeout_s=60.0) and proc.poll() is None
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err


def test_every_lift_signal_and_the_state_are_stamped_with_their_scan(rig: Rig) -> None:
    """Issue 32: the lift's signals carry their scan's t_k, so a reader never needs a receive time."""
    rig.clamp()
    scans = {rig.t_ns - k * DT_NS for k in range(rig.lift.scans + 1)}
    for key in (*SIGNALS, "state", "pressures"):
        assert rig.got[key], key
        assert all(time_to_ns(m.header.stamp) in scans for m in rig.got[key]), key
    changes = [time_to_ns(m.header.stamp) for m in rig.got["state"]]
    assert changes == sorted(changes) and len(set(changes)) == len(changes)
