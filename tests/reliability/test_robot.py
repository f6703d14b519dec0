"""Watchdogs, determinism, fault injection and source hygiene: real nodes on in-process executors.

Every figure is a count of ticks or messages, never a wall-clock time.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import rclpy  # noqa: E402,F401 - tests.required checks it imports

from youbot_analysis.bag import read_bag  # noqa: E402
from youbot_analysis.cli import main as analyze_main  # noqa: E402
from youbot_core.errors import ConfigError  # noqa: E402
from youbot_core.model import ARM_JOINT_NAMES, N_ARM  # noqa: E402
from youbot_ros import qos, topics  # noqa: E402
from youbot_ros.overrides import overrides_for  # noqa: E402
from youbot_ros.convert import ns_to_time, parse_odometry, robot_joint_state, rows_to_trajectory, tick_to_ns, time_to_ns  # noqa: E402
from youbot_sim.plant_node import PlantNode  # noqa: E402
from tests.node_rig import CONFIG as SIM_CONFIG  # noqa: E402
from tests.node_rig import DT, PLAN, SIM, ControllerRig, Probe, make_node  # noqa: E402
from .runs import default_graph_run, short_run  # noqa: E402

SRC = Path(__file__).resolve().parents[2] / "ros2_ws" / "src"
# The first default run is the session's (tests/conftest.py: shared_default_graph_run), which
# tests/youbot_description/test_scene.py reads too: one worker runs both (xdist group), one run.
pytestmark = pytest.mark.xdist_group("default_graph_run")


@pytest.fixture
def probe(ros_context, executor, spin_until) -> Probe:
    return Probe(ros_context, executor, spin_until)


# --- watchdog -------------------------------------------------------------------------------


def _arm_still(command) -> bool:
    """An /arm/command that holds the arm: every joint's speed zero (the fingers ride in it with NaN speeds,
    their positions commanded instead: issue 32)."""
    return [v for name, v in zip(command.name, command.velocity) if name in ARM_JOINT_NAMES] == [0.0] * N_ARM

@pytest.mark.parametrize("watchdog_ticks", [2, 4])
def test_controller_watchdog_zeroes_within_n_plus_1_ticks_of_stale_odometry_and_resumes(
        probe, ros_context, executor, watchdog_ticks) -> None:
    rig = ControllerRig(probe, ros_context, executor, **{"controller.watchdog_ticks": watchdog_ticks})
    q = SIM.task.initial_robot_config()
    for tick in range(5):
        rig.feed(tick, q)
    probe.wait_for(topics.EE_ERROR, 5)
    last_fresh = 4
    # The odometry publisher stops: only joint states and references keep coming.
    for tick in range(5, 5 + watchdog_ticks + 3):
        t, stamp = rig.probe, ns_to_time(tick_to_ns(tick, 1))
        t.publish(topics.JOINT_STATES, robot_joint_state(stamp, q, np.zeros(9), 0.0))
        t.publish(topics.REFERENCE, rows_to_trajectory(stamp, PLAN.rows[tick:tick + 2], DT))
    probe.wait_for(topics.ARM_COMMAND, 6)
    probe.quiet()
    after = [m for m in rig.arm if time_to_ns(m.header.stamp) > tick_to_ns(last_fresh, 1)]
    first_zero = min(round(time_to_ns(m.header.stamp) / 1e7) for m in after if _arm_still(m))
    ticks_to_zero = first_zero - last_fresh
    print(f"\nwatchdog_ticks={watchdog_ticks}: zero command {ticks_to_zero} ticks after the last fresh odometry")
    assert ticks_to_zero <= watchdog_ticks + 1
    assert all(_arm_still(m) for m in after)  # nothing but holds while stale
    assert len(rig.err) == 5  # no control step on stale data
    # Fresh, consistent data returns: control resumes on the next tick.
    resume = 5 + watchdog_ticks + 3
    rig.feed(resume, q)
    probe.wait_for(topics.EE_ERROR, 6)
    assert time_to_ns(rig.err[-1].header.stamp) == tick_to_ns(resume, 1)


def test_a_watchdog_hold_is_stamped_with_the_plants_tick_not_the_reference_sent_ahead(
        probe, ros_context, executor) -> None:
    """The trajectory node sends each reference a tick ahead. When the odometry goes stale, the holds
    carry the tick of the newest joint state, the one a lockstep plant waits a command for (stamped
    with the reference, one tick later, the plant dropped them)."""
    rig = ControllerRig(probe, ros_context, executor)
    q = SIM.task.initial_robot_config()
    for tick in range(5):
        rig.feed(tick, q)
    probe.wait_for(topics.EE_ERROR, 5)
    for tick in range(5, 10):  # odometry stops; states come, and each reference a tick ahead of them
        stamp, ahead = ns_to_time(tick_to_ns(tick, 1)), ns_to_time(tick_to_ns(tick + 1, 1))
        probe.publish(topics.REFERENCE, rows_to_trajectory(ahead, PLAN.rows[tick + 1:tick + 3], DT))
        probe.publish(topics.JOINT_STATES, robot_joint_state(stamp, q, np.zeros(9), 0.0))
    probe.wait_for(topics.ARM_COMMAND, 7)
    probe.quiet()
    holds = [round(time_to_ns(m.header.stamp) / 1e7) for m in rig.arm if time_to_ns(m.header.stamp) > tick_to_ns(4, 1)]
    assert holds and all(_arm_still(m) for m in rig.arm[5:])
    assert set(holds) <= set(range(5, 10)), holds  # the states' ticks, never the reference's tick 10


def test_realtime_plant_holds_after_command_timeout_counted_in_ticks(probe, ros_context, executor) -> None:
    from sensor_msgs.msg import JointState

    node = make_node(PlantNode, "plant_node", ros_context, executor, **{"plant_node.realtime": True})
    js = probe.listen(JointState, topics.JOINT_STATES)
    probe.publish(topics.PLAN, rows_to_trajectory(_zero(), PLAN.rows, DT), qos.LATCHED)
    probe.wait_for(topics.JOINT_STATES)
    from youbot_ros.convert import arm_command, cmd_vel_msg

    # One command, then the controller goes silent. (With several, a later one could still be in
    # flight when its receipt tick is read below, and the hold would be counted from the wrong tick.)
    probe.publish(topics.CMD_VEL, cmd_vel_msg(_zero(), np.zeros(3)))
    probe.publish(topics.ARM_COMMAND, arm_command(_zero(), np.array([0.5, 0, 0, 0, 0]), 0.0))
    assert probe.spin_until(lambda: node.latest is not None)
    received_at = node.latest[0]
    limit = int(np.ceil(node.opts.command_timeout_s / node.dt)) + 1
    assert probe.spin_until(lambda: node.tick > received_at + limit + 3)
    moving = [k for k, m in enumerate(js) if m.velocity[0] != 0.0]
    held_after = max(moving) - received_at if moving else 0
    print(f"\nrealtime plant: moved {len(moving)} ticks on the last command, held {held_after} ticks after its receipt")
    assert 0 < held_after <= limit
    assert all(m.velocity[0] == 0.0 for m in js[max(moving) + 1:])
    assert node.diag.counts.get("timeout", 0) >= 1


def _zero():
    from builtin_interfaces.msg import Time

    return Time()


# --- fault injection, determinism ----------------------------------------------------------------

def test_state_drops_are_refused_in_lockstep_naming_the_parameter(ros_context) -> None:
    with pytest.raises(ConfigError, match=r"plant_faults.state_drop_rate.*realtime"):
        PlantNode(context=ros_context, parameter_overrides=overrides_for(
            SIM_CONFIG, "plant_node", {"plant_faults.state_drop_rate": 0.1}))
    with pytest.raises(ConfigError, match=r"plant_faults.wheel_slip' = 1.5 is out of range: must be >= 0.0 and < 1"):
        PlantNode(context=ros_context, parameter_overrides=overrides_for(
            SIM_CONFIG, "plant_node", {"plant_faults.wheel_slip": 1.5}))


def _tf_track(bag, parent: str, child: str) -> dict[int, np.ndarray]:
    """stamp ns -> (φ, x, y) of the /tf transform parent -> child, over the whole bag."""
    from youbot_core.se3 import quaternion_to_rotation, yaw_of
    out = {}
    for m in bag.messages("/tf"):
        for tr in m.transforms:
            if (tr.header.frame_id, tr.child_frame_id) == (parent, child):
                q, p = tr.transform.rotation, tr.transform.translation
                out[time_to_ns(tr.header.stamp)] = np.array(
                    [yaw_of(quaternion_to_rotation(np.array([q.x, q.y, q.z, q.w]))), p.x, p.y])
    return out


def assert_tf_is_rep105(bag, drift: float) -> None:
    """REP-105 with slip injected: /tf's odom -> base_footprint is /odom (the estimate) at every stamp, the
    truth is world -> base_footprint_truth (/ground_truth/odom), and /odom's covariance grows with the motion."""
    for topic, frames in (("/odom", (topics.ODOM_FRAME, topics.BASE_FRAME)),
                          ("/ground_truth/odom", (topics.WORLD_FRAME, topics.TRUTH_FRAME))):
        msgs = bag.messages(topic)
        assert {(m.header.frame_id, m.child_frame_id) for m in msgs} == {frames}, topic
        tf = _tf_track(bag, *frames)
        assert sorted(tf) == [time_to_ns(m.header.stamp) for m in msgs], topic
        worst = max(float(np.max(np.abs(tf[time_to_ns(m.header.stamp)] - parse_odometry(m)))) for m in msgs)
        assert worst <= 1e-12, (topic, worst)
    assert not _tf_track(bag, topics.ODOM_FRAME, topics.TRUTH_FRAME)  # one parent per frame
    estimate, truth = _tf_track(bag, topics.ODOM_FRAME, topics.BASE_FRAME), _tf_track(
        bag, topics.WORLD_FRAME, topics.TRUTH_FRAME)
    last = max(estimate)
    assert np.hypot(*(estimate[last] - truth[last])[1:]) > 0.0 and drift > 0.0  # /tf shows the drift
    var_x = np.array([m.pose.covariance[0] for m in bag.messages("/odom")])
    assert np.all(np.diff(var_x) >= 0.0) and var_x[-1] > 10 * var_x[0]  # dead reckoning's uncertainty grows
    assert max(m.pose.covariance[0] for m in bag.messages("/ground_truth/odom")) == 0.0  # the truth is exact


@pytest.mark.parametrize(("slip", "succeeds"), [(0.02, True), (0.05, False)])
def test_wheel_slip_below_the_level_places_the_cube_beyond_it_stops_safely(tmp_path, slip, succeeds) -> None:
    run = short_run(tmp_path / "run", plant_faults={"wheel_slip": slip, "seed": 1})
    res = run["result"]
    assert run["code"] == 0 and res["injected_faults"]["wheel_slip"] == slip
    bag = read_bag(run["bag"])
    truth = np.array([parse_odometry(m) for m in bag.messages("/ground_truth/odom")])
    odom = np.array([parse_odometry(m) for m in bag.messages("/odom")])
    drift = float(np.max(np.hypot(*(truth[:, 1:] - odom[:, 1:]).T)))
    print(f"\nslip {slip}: cube {res['cube_goal_position_error_m'] * 1000:.1f} mm, odometry drift {drift * 1000:.1f} mm, "
          f"safe stop: {res.get('safe_stop')}")
    assert drift > 0.0  # odometry drifts from the truth
    assert_tf_is_rep105(bag, drift)
    errors = [s for d in bag.messages("/diagnostics") for s in d.status if s.level in (2, b"\x02")]  # ERROR (an int once read from the bag)
    if succeeds:
        assert res["success"] and res["cube_goal_position_error_m"] <= 0.01 and "safe_stop" not in res
        assert errors == []
    else:
        assert not res["success"] and res["safe_stop"] == "grasp missed: the gripper closed on nothing"
        assert any(s.message.startswith("safe stop: grasp missed") for s in errors)
        # Stopped safely: from the stop on, the chassis and the arm do not move at all.
        stop = next(i for i, d in enumerate(bag.messages("/diagnostics"))
                    if any(s.message.startswith("safe stop") for s in d.status))
        stop_tick = round(time_to_ns(bag.messages("/diagnostics")[stop].header.stamp) / 1e7)
        assert np.ptp(truth[stop_tick + 1:], axis=0).max() == 0.0
        joints = np.array([m.position[:9] for m in bag.messages("/joint_states")])
        assert np.ptp(joints[stop_tick + 1:], axis=0).max() == 0.0


@pytest.mark.parametrize(("rate", "succeeds"), [(0.2, True), (0.9, False)])
def test_dropped_states_in_realtime_below_the_level_place_the_cube_beyond_it_stop_safely(tmp_path, rate,
                                                                                         succeeds) -> None:
    """Realtime, the plant holds the last command (zero-order hold) across a dropped state and
    odometry integrates the wheel angles it does get, so 20 % drops still place the cube; at 90 %
    the controller starves, the command timeout holds the robot and the missed grasp latches a
    safe stop. Drops are counted (kind ``state_dropped``) in /diagnostics and the result."""
    from youbot_bringup.graph import REALTIME

    run = short_run(tmp_path / "run", plant_faults={"state_drop_rate": rate, "seed": 1}, mode=REALTIME)
    res = run["result"]
    assert run["code"] == 0
    params = yaml.safe_load(run["params"].read_text(encoding="utf-8"))
    for node in ("plant_node", "odometry_node", "controller_node", "recorder"):  # one lossy link, all agree
        assert params[node]["ros__parameters"]["link"]["joint_states_best_effort"] is True, node
    bag = read_bag(run["bag"])
    published = len(bag.messages("/joint_states"))
    assert res["rejected_inputs"]["state_dropped"] == res["ticks"] - published > 0
    if succeeds:
        assert res["success"] and res["cube_goal_position_error_m"] <= 0.01
    else:
        assert not res["success"] and res["safe_stop"] == "grasp missed: the gripper closed on nothing"
        truth = np.array([parse_odometry(m) for m in bag.messages("/ground_truth/odom")])
        stop = next(d for d in bag.messages("/diagnostics") if any(s.message.startswith("safe stop") for s in d.status))
        after = [i for i, m in enumerate(bag.messages("/ground_truth/odom"))
                 if time_to_ns(m.header.stamp) > time_to_ns(stop.header.stamp)]
        assert after and np.ptp(truth[after], axis=0).max() == 0.0  # never drives off after the stop


def test_two_default_lockstep_runs_with_the_lift_are_identical(tmp_path, shared_default_graph_run) -> None:
    """The default task (2,120 ticks, the lift's whole cycle inside it), twice: every topic and signal
    identical, /diagnostics included, whose plant and controller messages share stamps. The first run is
    the session's (tests/conftest.py, which tests/youbot_description reads too), the second this test's own."""
    a = shared_default_graph_run
    b = default_graph_run(tmp_path / "b")
    assert a["code"] == b["code"] == 0 and a["result"]["success"]
    bag = read_bag(a["bag"])
    assert bag.count("/lift/state") > 0 and bag.count("/diagnostics") > 0
    stamps = [time_to_ns(m.header.stamp) for m in bag.messages("/diagnostics")]
    assert len(stamps) > len(set(stamps)), "the default run should have diagnostics that share a stamp"
    cli = Path(sys.executable).parent / "youbot-analyze"
    proc = subprocess.run([str(cli), "--compare", str(a["bag"]), str(b["bag"])], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "overall: identical" in proc.stdout


def test_noisy_lockstep_runs_with_one_seed_are_identical(tmp_path) -> None:
    faults = {"joint_velocity_noise": 0.1, "seed": 3}
    a = short_run(tmp_path / "a", plant_faults=faults)
    b = short_run(tmp_path / "b", plant_faults=faults)
    assert a["result"]["success"] and a["result"]["cube_goal_position_error_m"] <= 0.01
    assert analyze_main(["--compare", str(a["bag"]), str(b["bag"])]) == 0


# --- source hygiene ---------------------------------------------------------------------------------

def test_no_process_is_started_through_a_shell_anywhere_in_the_sources() -> None:
    pattern = re.compile(r"shell\s*=\s*True|os\.system\(|os\.popen\(")
    hits = [f"{p}:{i}" for p in SRC.rglob("*.py") if "/build/" not in str(p)
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if pattern.search(line)]
    assert sum(1 for _ in SRC.rglob("*.py")) > 30
    assert hits == []


def test_a_lossy_state_link_is_best_effort_and_refused_in_lockstep(ros_context) -> None:
    from rclpy.qos import ReliabilityPolicy

    lossy = {"link.joint_states_best_effort": True}
    node = PlantNode(context=ros_context, parameter_overrides=overrides_for(
        SIM_CONFIG, "plant_node", {**lossy, "plant_node.realtime": True}))
    try:
        (info,) = node.get_publishers_info_by_topic("/joint_states")
        assert info.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    finally:
        node.destroy_node()
    with pytest.raises(ConfigError, match="link.joint_states_best_effort") as refused:
        PlantNode(context=ros_context, parameter_overrides=overrides_for(SIM_CONFIG, "plant_node", lossy))
    # The refusal came before any of the plant's publishers: while the half-made node lives on (here its
    # frame in ``refused``'s traceback; in a worker, until a garbage collection) nothing of it is on the
    # domain, where another plant would take a /clock for a second graph's and refuse to start.
    assert refused.tb is not None
    import rclpy

    probe = rclpy.create_node("lingering_probe", context=ros_context)
    try:
        assert probe.count_publishers("/clock") == 0 and probe.count_publishers("/joint_states") == 0
    finally:
        probe.destroy_node()
