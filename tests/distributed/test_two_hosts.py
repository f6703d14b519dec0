"""Two hosts over DDS: the robot side in one network namespace, the workstation side in another.

The hosts (tests/distributed/hosts.py) are joined by one veth pair on a private test subnet,
10.200.0.1/30 <-> 10.200.0.2/30; DDS discovers over multicast on that segment
(``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``) and carries everything over UDP (no shared memory,
which the namespaces would share and real hosts cannot). Each side is a real ``youbot-launch
--network --nodes ...`` (tests/distributed/sides.py).

- **lockstep**: the robot runs plant_node and lift_node, the workstation the recorder,
  trajectory_node, odometry_node and controller_node, once on the one segment and once routed
  (``hosts.network(routed=True)``: no multicast crosses the router, discovery goes by
  ``ROS_STATIC_PEERS``). Each recorded run equals ``youbot-sim`` to 1e-9 and the two compare
  identical (``youbot-analyze --compare``).
- **a cable pull, realtime** (the short task carried 1 m sideways, 6.9 s): the recorder on the robot (it records the plant's
  own truth, which the pull cannot cut), the robot's interface down for :data:`PULL_S` mid-task,
  once both sides are up. The plant holds
  within its command timeout, counted; no command for ``command_loss_safe_stop_s`` latches a safe
  stop (ERROR diagnostic), so nothing moves from the hold to the end, and after the link returns
  the run ends unplaced on both sides, as the README documents.
- **a cable pull, lockstep**: once both sides are up, the link goes down for good; each side
  reports the other side's silence, naming the node and topic, and ends after ``--stall-timeout``:
  exit 1, the bag closed, no process left in either namespace.
- **no leaks**: a tcpdump on the machine's real interfaces (tests/distributed/leaks.py) sees no
  DDS/RTPS packet and nothing of the test subnet during any of these runs.

Wall times go to the terminal (``-s``) for the README; nothing asserts on them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from youbot_core.sim_config import SimConfig
from youbot_core.simulate import simulate
from youbot_core.trajectory import servo_period
from youbot_sim.plant_node import PlantNodeConfig

from tests.youbot_bringup.bags import read_anyreader, recorded_trajectory, stamp_ns
from tests.youbot_bringup.test_inprocess import short_task_config

from . import hosts, leaks
from .sides import Side, run_pair, start_side

pytestmark = pytest.mark.machine("needs root and iproute2 for network namespaces (two emulated hosts)")

ANALYZE = Path(sys.executable).with_name("youbot-analyze")
LAUNCH = Path(sys.executable).with_name("youbot-launch")
#: How long the realtime cable pull keeps the link down, s (longer than command_loss_safe_stop_s).
PULL_S = 2.5
#: When the realtime pull comes, s after both sides are up (the task has begun: the robot moves).
PULL_AFTER_S = 1.0
#: diagnostic_msgs/DiagnosticStatus.ERROR
ERROR = 2
#: The plant's defaults (the short task's config leaves them): command timeout and the loss's safe stop.
PLANT = PlantNodeConfig()
assert PULL_S > PLANT.command_loss_safe_stop_s
#: The lockstep pull's --stall-timeout, s.
STALL_S = 4.0


def needs_namespaces() -> None:
    reason = hosts.why_not()
    if reason is not None:
        pytest.skip(reason)


def all_up(*sides: Side, timeout_s: float = 120.0) -> None:
    """Until every side says the other is up and running: each side's watch discovers at its own pace.

    A pull before both sides are up tests the start-up wait, not the supervision of a running graph:
    a side still waiting for the other side's endpoints when the link goes would only see its start-up
    timeout (the CI failure of 2026-12-16: the workstation was up, the robot not yet, the pull came).
    """
    deadline = time.monotonic() + timeout_s
    while not all("the other side is up and running" in s.stderr for s in sides):
        if time.monotonic() > deadline or any(s.proc.poll() is not None for s in sides):
            raise AssertionError("not every side came up:\n" + both_stderr(*sides))
        time.sleep(0.02)


def both_stderr(*sides: Side) -> str:
    """Each side's stderr under its name, for a failure message."""
    return "\n".join(f"--- {s.name} (exit {s.proc.poll()}):\n{s.stderr}" for s in sides)


# --- lockstep across the link ------------------------------------------------------------------

@pytest.fixture(scope="module")
def lockstep(tmp_path_factory) -> dict:
    needs_namespaces()
    base = tmp_path_factory.mktemp("two_hosts")
    config = short_task_config(base / "short.yaml")
    runs, captures = [], []
    for routed in (False, True):  # one Ethernet segment (multicast discovery), then routed (ROS_STATIC_PEERS)
        with leaks.capture(base) if leaks.why_not() is None else _no_capture() as seen, \
                hosts.network(routed=routed) as net:
            robot, ws, wall = run_pair(net, base / ("routed" if routed else "segment"), config)
            left = {h.netns: h.pids() for h in (net.robot, net.workstation)}
        runs.append({"robot": robot, "ws": ws, "wall_s": wall, "left": left, "routed": routed})
        captures.append(seen)
    one_host = base / "one_host"
    t0 = time.monotonic()
    single = subprocess.run([str(LAUNCH), "--config", str(config), "--out", str(one_host)], cwd=base,
                            capture_output=True, text=True, timeout=300, check=False,
                            env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST"))
    return {"runs": runs, "captures": captures, "config": config, "batch": simulate(SimConfig.from_file(config)),
            "one_host": {"proc": single, "out": one_host, "wall_s": time.monotonic() - t0}}


class _no_capture:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def test_both_sides_exit_0_and_the_cube_is_placed(lockstep) -> None:
    for run in lockstep["runs"]:
        robot, ws = run["robot"], run["ws"]
        assert robot.proc.returncode == 0 and ws.proc.returncode == 0, both_stderr(robot, ws)
        for side in (robot, ws):
            assert "cube PLACED" in side.stdout, side.stdout
            assert (side.out / "fastdds.xml").is_file()  # --network: the launch's Fast DDS profile (youbot_ros.dds)
        assert robot.result == {**ws.result, "wall_time_s": robot.result["wall_time_s"]}  # the verdict crossed
        assert run["left"] == {n: [] for n in run["left"]}  # no process left in either host


def test_recorded_run_across_the_link_equals_youbot_sim(lockstep) -> None:
    for run in lockstep["runs"]:
        msgs, _ = read_anyreader(run["ws"].out / "bag")
        np.testing.assert_allclose(recorded_trajectory(msgs), lockstep["batch"].scene6_rows, rtol=0, atol=1e-9)


def test_two_runs_across_the_link_compare_identical(lockstep) -> None:
    a, b = (run["ws"].out / "bag" for run in lockstep["runs"])
    proc = subprocess.run([str(ANALYZE), "--compare", str(a), str(b)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "DIFFERENT" not in proc.stdout


def test_wall_time_across_the_link_against_one_host(lockstep) -> None:
    """The figures for the README (printed with -s); the one-host run must be the same run."""
    single = lockstep["one_host"]
    assert single["proc"].returncode == 0, single["proc"].stderr
    msgs, _ = read_anyreader(single["out"] / "bag")
    np.testing.assert_allclose(recorded_trajectory(msgs), lockstep["batch"].scene6_rows, rtol=0, atol=1e-9)
    walls = ", ".join(f"{r['wall_s']:.1f} s" for r in lockstep["runs"])
    loops = ", ".join(f"{r['robot'].result['wall_time_s']:.1f} s" for r in lockstep["runs"])
    one_loop = json.loads((single["out"] / "result.json").read_text(encoding="utf-8"))["wall_time_s"]
    print(f"\nshort task ({lockstep['batch'].summary()['duration_s']:.2f} s simulated), lockstep: the loop (the "
          f"plant's first to last tick) {loops} across the link, {one_loop:.1f} s on one host; start to exit "
          f"{walls} across the link (both launchers), {single['wall_s']:.1f} s on one host")


# --- a cable pull in realtime ------------------------------------------------------------------

@pytest.fixture(scope="module")
def realtime_pull(tmp_path_factory) -> dict:
    needs_namespaces()
    base = tmp_path_factory.mktemp("pull_realtime")
    # The short task carried 1 m sideways (6.9 s): after the link returns, the run goes on long enough for the
    # controller to be heard again (a reliable link repairs its gap on the writer's next heartbeat: 0.1 s with
    # the launcher's Fast DDS profile, youbot_ros.dds; 3 s by Fast DDS' default).
    config = pull_task_config(base / "pull.yaml")
    extra = ["--realtime", "--stall-timeout", "60", "--no-lift"]  # the lift takes CPU the loop needs
    with leaks.capture(base) if leaks.why_not() is None else _no_capture() as seen, hosts.network() as net:
        robot = start_side("robot", net, net.robot, "recorder,plant_node", base / "robot", config, extra)
        ws = start_side("workstation", net, net.workstation, "trajectory_node,odometry_node,controller_node",
                        base / "workstation", config, extra)
        all_up(robot, ws)
        time.sleep(PULL_AFTER_S)  # mid-task: the robot is moving under fresh commands
        down = time.time()
        net.link(up=False)
        time.sleep(PULL_S)
        net.link(up=True)
        back, back_monotonic = time.time(), time.monotonic()
        robot.finish()
        ws.finish()
        left = {h.netns: h.pids() for h in (net.robot, net.workstation)}
    msgs, _ = read_anyreader(robot.out / "bag")
    return {"robot": robot, "ws": ws, "down_ns": int(down * 1e9), "back_ns": int(back * 1e9), "msgs": msgs,
            "back_monotonic": back_monotonic,
            "config": config, "capture": seen, "left": left}


def pull_task_config(path: Path) -> Path:
    """The short task with the cube carried 1 m sideways (6.9 s): the realtime pull at 1 s lasts
    :data:`PULL_S`, and the rest of the run must outlast the silence the sides report."""
    short_task_config(path)
    doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["task"]["cube_goal"] = [0.6, -1.0, 0.0]
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def _states(msgs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per /joint_states message: (stamps ns, receive (log) times ns, positions)."""
    js = msgs["/joint_states"]
    return (np.array([stamp_ns(m) for _, m in js]), np.array([t for t, _ in js]),
            np.array([list(m.position) for _, m in js]))


def _hold(pull: dict) -> dict:
    """The hold in the robot's record, in the plant's ticks.

    The robot's recorder runs on the plant's host and takes the plant's states and the commands as
    they arrive there, so its receive order places the last command before the pull among the
    plant's ticks. Its receive times lag (it can be busy), but never lead: a command it logged
    before the link came back arrived before the pull, since none crosses while the link is down.
    Stamps are nominal (t_0 + k dt) and never later than the tick itself.
    """
    msgs = pull["msgs"]
    stamps, received, positions = _states(msgs)
    arrived = [(t, stamp_ns(m)) for t, m in msgs["/arm/command"]]
    last_cmd = max(c for c in arrived if c[0] < pull["back_ns"])
    receipt_tick = int(np.searchsorted(received, last_cmd[0])) - 1  # the last state taken before it
    moving = np.flatnonzero(np.any(positions[1:] != positions[:-1], axis=1))
    # The pull must catch the robot moving under fresh commands, or there is no hold to see.
    latency_ticks = receipt_tick - int(np.searchsorted(stamps, last_cmd[1]))
    assert np.any((moving >= receipt_tick - 3) & (moving <= receipt_tick)), (
        f"the robot was not moving when the link went down (the last command before it arrived "
        f"{latency_ticks} ticks after its stamp): the realtime loop did not keep up on this machine")
    hold_tick = int(moving[-1]) + 1  # the first state from which nothing moves again, to the end
    return {"stamps": stamps, "received": received, "positions": positions, "receipt_tick": receipt_tick,
            "hold_tick": hold_tick, "latency_ticks": latency_ticks}


def plant_holds(msgs) -> dict[int, int]:
    """The plant's own "command timeout: holding" diagnostics: stamp (ns) -> ticks since the last
    command arrived at the plant, by the plant's count (not the recorder's receive order, which lags
    on a loaded machine)."""
    out = {}
    for _, m in msgs["/diagnostics"]:
        for status in m.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name.startswith("plant_node") and values.get("kind") == "timeout":
                out[stamp_ns(m)] = int(values["ticks_since_command"])
    return out


def test_realtime_pull_the_plant_holds_within_its_command_timeout(realtime_pull) -> None:
    h, dt_ns = _hold(realtime_pull), round(servo_period(1) * 1e9)
    ticks_to_hold = h["hold_tick"] - h["receipt_tick"]
    timeout_ticks = round(PLANT.command_timeout_s / servo_period(1))  # the default timeout, in ticks
    hold_stamp = h["stamps"][h["hold_tick"]]
    age = plant_holds(realtime_pull["msgs"]).get(hold_stamp)
    print(f"\nrealtime cable pull: the plant held {age} ticks after the last command arrived, by its own count "
          f"(command timeout {timeout_ticks} ticks; {ticks_to_hold} by the recorder's receive order); that command "
          f"arrived {h['latency_ticks']} ticks after its stamp")
    # The first held state is the plant's first tick with its command older than the timeout: timeout_ticks + 1
    # ticks after that command arrived, as the plant counts them.
    assert age == timeout_ticks + 1, (age, timeout_ticks)
    # The last command came before the pull, so the hold's nominal time is at most that much after it.
    assert h["stamps"][h["hold_tick"]] <= realtime_pull["down_ns"] + (timeout_ticks + 2) * dt_ns
    assert h["received"][h["hold_tick"]] < realtime_pull["back_ns"]  # held before the link came back


def test_realtime_pull_nothing_moves_from_the_hold_to_the_end(realtime_pull) -> None:
    h = _hold(realtime_pull)
    stamps, positions, hold = h["stamps"], h["positions"], h["hold_tick"]
    down = (stamps >= realtime_pull["down_ns"]) & (stamps < realtime_pull["back_ns"])
    assert down.sum() > 50  # the plant kept ticking (and its recorder recording) while the link was down
    assert (h["received"] >= realtime_pull["back_ns"]).sum() > 0  # and after it came back
    assert np.array_equal(positions[hold:], np.broadcast_to(positions[hold], positions[hold:].shape))
    # The chassis' true pose too (the plant's ground truth, one per state).
    truth = {stamp_ns(m): (m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.orientation.z,
                           m.pose.pose.orientation.w) for _, m in realtime_pull["msgs"]["/ground_truth/odom"]}
    poses = np.array([truth[s] for s in stamps[hold:]])
    assert np.array_equal(poses, np.broadcast_to(poses[0], poses.shape))


def _level(status) -> int:
    """A DiagnosticStatus level as an int (a byte field: bytes from rclpy, int from rosbags)."""
    return int.from_bytes(status.level, "little") if isinstance(status.level, bytes) else int(status.level)


def test_realtime_pull_counted_then_safe_stop_and_the_documented_outcome(realtime_pull) -> None:
    robot, ws = realtime_pull["robot"], realtime_pull["ws"]
    result = robot.result
    timeouts = result["rejected_inputs"].get("timeout", 0)
    print(f"\nrealtime cable pull: {timeouts} ticks held on the command timeout; safe stop: {result.get('safe_stop')}")
    assert timeouts >= round(PLANT.command_loss_safe_stop_s / servo_period(1))  # every tick of the loss, counted
    assert result["safe_stop"].startswith("commands lost: none for ")
    assert f"plant_node.command_loss_safe_stop_s = {PLANT.command_loss_safe_stop_s:g} s" in result["safe_stop"]
    errors = [s for _, m in realtime_pull["msgs"]["/diagnostics"] for s in m.status if _level(s) == ERROR]
    assert any("safe stop: commands lost" in s.message for s in errors)
    assert any("command timeout" in s.message for _, m in realtime_pull["msgs"]["/diagnostics"] for s in m.status)
    # The documented outcome: the run ends in the safe stop, the cube not placed, on both sides.
    assert not result["success"]
    for side in (robot, ws):
        assert side.proc.returncode == 1, side.stderr
        assert "cube NOT placed" in side.stdout
    assert ws.result["safe_stop"] == result["safe_stop"]  # the workstation got the verdict after the link came back
    # Each side saw the other go silent, and speak again.
    assert any("the other side is silent: " in line and "controller_node (no /arm/command for " in line
               for line in robot.stderr.splitlines()), robot.stderr
    assert any("the other side is silent: " in line and "plant_node (no /clock for " in line
               for line in ws.stderr.splitlines()), ws.stderr
    assert "controller_node speaks again" in robot.stderr
    back = realtime_pull["back_monotonic"]
    heard = min(t for t, line in robot.lines if "controller_node speaks again" in line and t >= back) - back
    print(f"\nrealtime cable pull: the robot heard the controller again {heard:.2f} s after the link came back")
    assert realtime_pull["left"] == {n: [] for n in realtime_pull["left"]}


# --- a cable pull in lockstep ------------------------------------------------------------------

@pytest.fixture(scope="module")
def lockstep_pull(tmp_path_factory) -> dict:
    needs_namespaces()
    base = tmp_path_factory.mktemp("pull_lockstep")
    config = short_task_config(base / "short.yaml")
    extra = ["--stall-timeout", str(STALL_S)]
    with leaks.capture(base) if leaks.why_not() is None else _no_capture() as seen, hosts.network() as net:
        robot = start_side("robot", net, net.robot, "plant_node,lift_node", base / "robot", config, extra)
        ws = start_side("workstation", net, net.workstation, "recorder,trajectory_node,odometry_node,controller_node",
                        base / "workstation", config, extra)
        all_up(robot, ws)
        recording(ws.out / "bag")  # the pull comes into a running graph: ticks have crossed the link
        net.link(up=False)
        pulled = time.monotonic()
        codes = robot.finish(), ws.finish()
        ended = time.monotonic() - pulled
        left = {h.netns: h.pids() for h in (net.robot, net.workstation)}
    return {"robot": robot, "ws": ws, "codes": codes, "ended_s": ended, "left": left, "capture": seen}


def recording(bag: Path, timeout_s: float = 60.0) -> None:
    """Until the recorder's .mcap grows: it writes each tick as it comes (a SIGKILL loses at most one), so
    growth means ticks arrive. "Up and running" is the launcher's own first message from each remote node:
    a pull just after it may come before the first tick has reached the recorder (CI, 2026-12-22)."""
    deadline = time.monotonic() + timeout_s
    sizes = []
    while time.monotonic() < deadline:
        files = sorted(bag.glob("*.mcap"))
        sizes.append(files[0].stat().st_size if files else 0)
        if len(sizes) > 1 and sizes[-1] > sizes[0] > 0:
            return
        time.sleep(0.05)
    raise AssertionError(f"the recorder's bag {bag} did not grow in {timeout_s:g} s (sizes {sizes[:3]}…{sizes[-3:]})")


def test_lockstep_pull_each_side_names_the_silent_one_and_ends_after_the_stall_timeout(lockstep_pull) -> None:
    robot, ws = lockstep_pull["robot"], lockstep_pull["ws"]
    assert lockstep_pull["codes"] == (1, 1), both_stderr(robot, ws)
    stop = f"the other side has been silent for {STALL_S:g} s (--stall-timeout): "
    assert stop in robot.stderr and "controller_node (no /arm/command for " in robot.stderr, both_stderr(robot, ws)
    assert stop in ws.stderr and "plant_node (no /clock for " in ws.stderr, both_stderr(robot, ws)
    assert "cube PLACED" not in robot.stdout + ws.stdout
    print(f"\nlockstep cable pull: both sides ended {lockstep_pull['ended_s']:.1f} s after the pull "
          f"(--stall-timeout {STALL_S:g} s)")


def test_lockstep_pull_closes_the_bag_and_leaves_no_process(lockstep_pull) -> None:
    bag = lockstep_pull["ws"].out / "bag"
    assert (bag / "metadata.yaml").is_file()
    msgs, counts = read_anyreader(bag)
    assert 0 < len(msgs["/joint_states"]) == counts["/joint_states"]
    assert lockstep_pull["left"] == {n: [] for n in lockstep_pull["left"]}


# --- no leaks ----------------------------------------------------------------------------------

@pytest.mark.parametrize("scenario", ["lockstep", "realtime_pull", "lockstep_pull"])
@pytest.mark.machine("needs root and iproute2 for network namespaces, and a real interface to watch")
def test_nothing_reaches_the_real_interface(request, scenario) -> None:
    """A security property: checked in every run. Without tcpdump this fails with the line that installs it."""
    needs_namespaces()
    missing = leaks.missing_tool()
    if missing is not None:
        pytest.fail(missing)
    reason = leaks.why_not()
    if reason is not None:
        pytest.skip(reason)
    run = request.getfixturevalue(scenario)
    seen = run["captures"] if scenario == "lockstep" else [run["capture"]]
    for capture in seen:
        assert capture.packets and capture.total == 0, capture.sample
