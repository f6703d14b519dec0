"""Crash-safe recording and launcher supervision, on real multi-process ``youbot-launch`` runs.

Three runs of the short task (about 500 ticks each), each shared by the tests of its module
fixture:

- **recorder killed**: when the launcher's recorder has written about 150 ``/clock`` ticks,
  and has every tick topic on disk up to at most one tick behind the last ``/clock``, it gets
  SIGKILL. The launcher must stop the graph and name the recorder; ``youbot-bag-recover``
  must rebuild its bag with everything that was on disk, every tick topic gap-free up to at
  most one tick behind the last ``/clock``, and with the content the plant published
  (lockstep equals the batch simulation tick for tick). (The recorder is killed when it has
  caught up: under load, a reliable writer's samples may reach it up to a heartbeat period
  late, after a repair; a crash then loses that backlog too, since it was never taken. CI saw
  113 ticks of five topics held back so once.) A second recorder process with
  its own empty graph checks that SIGINT and SIGTERM close a complete bag. (A parallel
  recorder on the same graph is no reference: with LOCALHOST discovery, Fast DDS does not
  always match every pair of seven participants.)
- **node killed**: ``odometry_node`` gets SIGKILL mid-run: the launcher stops the rest,
  closes a valid bag, exits 1 naming the node and its signal.
- **Ctrl-C**: SIGINT to the launcher mid-run: everything is down within 5 s, no process of
  the launch is left (checked in /proc), the bag is complete.

Progress is measured in ticks (``/clock`` messages on disk), never in seconds.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import rclpy  # noqa: E402,F401 - tests.required checks it imports

from youbot_analysis.bag import read_bag  # noqa: E402
from youbot_analysis.cli import main as analyze_main  # noqa: E402
from youbot_bag.recover import RECOVERED_KEY, read_surviving  # noqa: E402
from youbot_bringup.graph import RECORDER  # noqa: E402
from youbot_bringup.launcher import child_environment, find_executable  # noqa: E402
from youbot_ros.convert import ns_to_tick  # noqa: E402

from ..youbot_bringup.test_inprocess import short_task_config  # noqa: E402

BIN = Path(sys.executable).parent
#: Guards against a hung run, not performance assertions.
GUARD_S = 120
KILL_AT_TICKS = 150
#: The recorder must have caught up (every tick topic within a tick of /clock) before this many ticks (the run has ~500).
CAUGHT_UP_BY = 450
#: Per-tick topic -> how many ticks it may trail the last /clock with nothing lost, from the graph's
#: causal order. The plant publishes the states of t_K, then /clock t_K; it got there on the commands
#: of t_{K-1} (lag 1), which the controller computed from /odom of t_{K-1} (lag 1: /odom of t_K may
#: still be on its way) and the references of t_{K-1} and t_K (lag 0; the trajectory runs a tick
#: ahead). /ee_error of t_{K-1} goes out after those commands, so only t_{K-2}'s is sure (lag 2).
CAUSAL_LAG = {"/clock": 0, "/joint_states": 0, "/ground_truth/odom": 0, "/cube/pose": 0, "/odom": 1,
              "/reference/current": 0, "/arm/command": 1, "/cmd_vel": 1, "/ee_error": 2}
TICK_TOPICS = tuple(CAUSAL_LAG)


def ros_env(**extra: str) -> dict[str, str]:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"])
    env.update(extra)
    return env


def children(pid: int) -> dict[int, list[str]]:
    """pid -> argv of every live process whose parent is ``pid`` (from /proc)."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            ppid = int(stat[stat.rindex(")") + 2:].split()[1])
            if ppid == pid:
                out[int(entry.name)] = (entry / "cmdline").read_bytes().split(b"\0")[:-1]
        except (OSError, ValueError):
            continue  # exited while we looked
    return {p: [a.decode() for a in argv] for p, argv in out.items()}


def alive(pid: int) -> bool:
    """Whether ``pid`` is a live (not zombie) process."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


def child_by_exe(launcher: subprocess.Popen, name: str) -> int:
    """The pid of the launcher's child running the executable ``name`` (waits for it to appear)."""
    for _ in range(600):
        for pid, argv in children(launcher.pid).items():
            if any(Path(a).name == name for a in argv[:2]):
                return pid
        assert launcher.poll() is None, launcher.communicate()
        time.sleep(0.05)
    raise AssertionError(f"no child process {name!r} of the launcher")


def ticks_on_disk(bag_dir: Path) -> dict[str, list[int]]:
    """Tick topic -> the ticks of its messages in the (live, unfinished) MCAP of ``bag_dir``, in order."""
    files = list(bag_dir.glob("*.mcap"))
    if not files:
        return {}
    rec = read_surviving(files[0])
    topic_of = {cid: topic for cid, (topic, _) in rec.connections.items() if topic in CAUSAL_LAG}
    ticks: dict[str, list[int]] = {t: [] for t in TICK_TOPICS}
    for cid, t_ns, _ in sorted(rec.messages, key=lambda m: m[1]):
        if cid in topic_of:
            ticks[topic_of[cid]].append(ns_to_tick(t_ns, 1))
    return ticks


def behind(ticks: dict[str, list[int]]) -> dict[str, int]:
    """Per tick topic: the ticks surely published (given the last /clock, by the causal order) and not in ``ticks``."""
    k_clock = len(ticks.get("/clock", []))
    return {t: (k_clock - 1 - CAUSAL_LAG[t]) - (ticks[t][-1] if ticks.get(t) else -1) for t in TICK_TOPICS}


def wait_for_ticks(launcher: subprocess.Popen, bag_dir: Path, ticks: int) -> None:
    """Wait until the bag has ``ticks`` /clock ticks on disk."""
    while len(ticks_on_disk(bag_dir).get("/clock", [])) < ticks:
        assert launcher.poll() is None, launcher.communicate()
        time.sleep(0.1)


def wait_until_caught_up(launcher: subprocess.Popen, bag_dir: Path, ticks: int) -> dict[str, list[int]]:
    """What is on disk once it has ``ticks`` /clock ticks and every tick topic at most one tick behind."""
    while True:
        on_disk = ticks_on_disk(bag_dir)
        k_clock = len(on_disk.get("/clock", []))
        if k_clock >= ticks and max(behind(on_disk).values()) <= 1:
            return on_disk
        assert k_clock < CAUGHT_UP_BY, f"the recorder never caught up with the graph: {behind(on_disk)}"
        assert launcher.poll() is None, launcher.communicate()
        time.sleep(0.05)


def start_launch(base: Path, env: dict[str, str] | None = None) -> subprocess.Popen:
    config = short_task_config(base / "short.yaml")
    return subprocess.Popen([str(BIN / "youbot-launch"), "--config", str(config), "--out", str(base / "run")],
                            env=env or ros_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc: subprocess.Popen) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=GUARD_S)
    return proc.returncode, out, err


# --- run 1: the recorder is killed -------------------------------------------------------

@pytest.fixture(scope="module")
def recorder_killed(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("recorder_killed")
    launcher = start_launch(base)
    try:
        recorder_pid = child_by_exe(launcher, "recorder")
        on_disk = wait_until_caught_up(launcher, base / "run" / "bag", KILL_AT_TICKS)
        os.kill(recorder_pid, signal.SIGKILL)
        code, out, err = finish(launcher)
    finally:
        if launcher.poll() is None:
            launcher.kill()
    return {"base": base, "code": code, "stdout": out, "stderr": err, "on_disk": on_disk,
            "killed_bag": base / "run" / "bag", "config": base / "short.yaml"}


@pytest.fixture(scope="module")
def recovered(recorder_killed) -> dict:
    out = recorder_killed["base"] / "recovered"
    proc = subprocess.run([str(BIN / "youbot-bag-recover"), str(recorder_killed["killed_bag"]), "--out", str(out)],
                          env=ros_env(), capture_output=True, text=True, timeout=GUARD_S, check=False)
    return {"proc": proc, "bag": out}


def test_a_killed_recorder_stops_the_launch_which_names_it_and_its_signal(recorder_killed) -> None:
    assert recorder_killed["code"] == 1, recorder_killed["stderr"]
    assert "node 'recorder' died (signal SIGKILL)" in recorder_killed["stderr"]
    assert "cube PLACED" not in recorder_killed["stdout"]
    # The crash left what a crash leaves: an MCAP without summary, footer or metadata.yaml.
    assert not (recorder_killed["killed_bag"] / "metadata.yaml").exists()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_sigint_or_sigterm_gives_the_recorder_a_complete_bag(tmp_path, sig) -> None:
    proc = subprocess.Popen([str(find_executable(RECORDER.package, RECORDER.executable)), "--out", str(tmp_path / "bag")],
                            env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout.readline().strip() == "recorder: ready"
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=GUARD_S)
    assert proc.returncode == 0, out
    assert "recorder: closed" in out
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / "bag"]) as reader:  # needs metadata.yaml, summary and footer
        assert {c.topic for c in reader.connections} >= {"/clock", "/joint_states"}


def test_recovery_rebuilds_an_indexed_bag_and_loses_at_most_one_tick(recorder_killed, recovered) -> None:
    from youbot_core.sim_config import SimConfig
    from youbot_core.simulate import simulate

    from ..youbot_bringup.bags import read_anyreader, recorded_trajectory

    assert recovered["proc"].returncode == 0, recovered["proc"].stderr
    assert (recovered["bag"] / "metadata.yaml").is_file()
    msgs, counts = read_anyreader(recovered["bag"])  # AnyReader needs the summary and index: a complete bag
    assert counts == {t: len(msgs.get(t, [])) for t in counts}
    ticks = {topic: [ns_to_tick(t, 1) for t, _ in msgs.get(topic, [])] for topic in TICK_TOPICS}
    before = recorder_killed["on_disk"]
    for topic in TICK_TOPICS:
        assert ticks[topic] == list(range(len(ticks[topic]))), topic  # no gap: a prefix of what was published
        assert len(ticks[topic]) >= len(before[topic]), topic  # nothing that was on disk before the kill is lost
    lost = behind(ticks)  # ticks surely published (given the last /clock on disk) and not on disk
    print(f"\nrecovered {len(ticks['/clock'])} ticks (recorder killed after {len(before['/clock'])} on disk); "
          f"ticks surely published but not on disk, per topic: {lost}")
    assert max(lost.values()) <= 1, lost
    # The content is what the plant published: lockstep equals the batch simulation tick for tick.
    batch = simulate(SimConfig.from_file(recorder_killed["config"]))
    n = min(len(msgs["/joint_states"]), len(msgs["/ground_truth/odom"]))
    msgs["/joint_states"], msgs["/ground_truth/odom"] = msgs["/joint_states"][:n], msgs["/ground_truth/odom"][:n]
    np.testing.assert_allclose(recorded_trajectory(msgs), batch.scene6_rows[:n], rtol=0, atol=1e-9)


def test_the_analysis_of_the_recovered_bag_says_it_is_recovered_data(recovered, tmp_path, capsys) -> None:
    assert RECOVERED_KEY in (recovered["bag"] / "metadata.yaml").read_text(encoding="utf-8")
    code = analyze_main([str(recovered["bag"]), "--out", str(tmp_path / "analysis")])
    assert code == 0
    assert "RECOVERED data" in capsys.readouterr().out
    report = (tmp_path / "analysis" / "report.md").read_text(encoding="utf-8")
    assert "**Recovered data**" in report and "recovered" in report


def test_recovery_refuses_bad_paths_with_exit_2(recorder_killed, recovered, tmp_path) -> None:
    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([str(BIN / "youbot-bag-recover"), *args], capture_output=True, text=True,
                              timeout=GUARD_S, check=False)

    not_mcap = tmp_path / "x.mcap"
    not_mcap.write_bytes(b"not an mcap file")
    empty = tmp_path / "empty"
    empty.mkdir()
    cases = [
        (run(str(tmp_path / "nope")), "no such file or directory"),
        (run(str(not_mcap)), "is not an MCAP file"),
        (run(str(recorder_killed["killed_bag"]), "--out", str(recovered["bag"])), "already exists"),
        (run(str(empty)), "expected exactly one .mcap file"),
        (run(), "the following arguments are required: bag"),
    ]
    for proc, message in cases:
        assert proc.returncode == 2, (message, proc.stderr)
        assert message in proc.stderr and "Traceback" not in proc.stderr


# --- run 2: a node is killed ---------------------------------------------------------------

@pytest.fixture(scope="module")
def node_killed(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("node_killed")
    # The launcher gets an environment WITHOUT the loopback setting: it must add it for every child.
    env = ros_env()
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE")
    launcher = start_launch(base, env)
    try:
        odom_pid = child_by_exe(launcher, "odometry_node")
        wait_for_ticks(launcher, base / "run" / "bag", KILL_AT_TICKS // 2)
        kids = children(launcher.pid)
        environs = {pid: Path(f"/proc/{pid}/environ").read_bytes().split(b"\0") for pid in kids}
        os.kill(odom_pid, signal.SIGKILL)
        code, out, err = finish(launcher)
    finally:
        if launcher.poll() is None:
            launcher.kill()
    return {"code": code, "stdout": out, "stderr": err, "kids": kids, "environs": environs, "bag": base / "run" / "bag"}


def test_a_killed_node_stops_the_launch_which_names_it_and_its_signal_and_closes_the_bag(node_killed) -> None:
    assert node_killed["code"] == 1, node_killed["stderr"]
    assert "node 'odometry_node' died (signal SIGKILL)" in node_killed["stderr"]
    bag = read_bag(node_killed["bag"])
    assert not bag.truncated and (node_killed["bag"] / "metadata.yaml").is_file()
    assert bag.count("/clock") >= KILL_AT_TICKS // 2
    assert not any(alive(pid) for pid in node_killed["kids"])  # every other node was stopped too


def test_every_launched_process_has_loopback_dds(node_killed) -> None:
    names = {Path(argv[1]).name for argv in node_killed["kids"].values() if len(argv) > 1}
    assert {"recorder", "trajectory_node", "odometry_node", "controller_node", "lift_node", "plant_node"} <= names
    for pid, env in node_killed["environs"].items():
        assert b"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" in env, node_killed["kids"][pid]


def test_network_opt_in_leaves_discovery_to_the_user(monkeypatch) -> None:
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE" not in child_environment(network=True)
    assert child_environment(network=False)["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
    assert child_environment(network=False)["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


# --- run 3: Ctrl-C ---------------------------------------------------------------------------

#: The issue's promise: everything is down this long after SIGINT.
SHUTDOWN_S = 5.0


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("interrupted")
    launcher = start_launch(base)
    try:
        child_by_exe(launcher, "plant_node")
        wait_for_ticks(launcher, base / "run" / "bag", KILL_AT_TICKS // 2)
        kids = children(launcher.pid)
        launcher.send_signal(signal.SIGINT)
        try:
            launcher.wait(SHUTDOWN_S)
            in_time = True
        except subprocess.TimeoutExpired:
            in_time = False
        code, out, err = finish(launcher)
    finally:
        if launcher.poll() is None:
            launcher.kill()
    left = [pid for pid in kids if alive(pid)]
    return {"in_time": in_time, "code": code, "stderr": err, "kids": kids, "left": left, "bag": base / "run" / "bag"}


def test_sigint_stops_everything_within_5_s_with_no_orphans_and_a_complete_bag(interrupted) -> None:
    assert interrupted["in_time"], interrupted["stderr"]
    assert interrupted["code"] == 130, interrupted["stderr"]
    assert "interrupted; the graph was stopped and the bag closed" in interrupted["stderr"]
    assert len(interrupted["kids"]) == 6 and interrupted["left"] == []
    bag = read_bag(interrupted["bag"])
    assert not bag.truncated and (interrupted["bag"] / "metadata.yaml").is_file()
    assert bag.count("/clock") >= KILL_AT_TICKS // 2
