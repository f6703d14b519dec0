"""youbot-launch as a user runs it: real processes, a real bag, real exit codes.

One multi-process run of the default config (about 20 s of wall time) serves every
assertion on the run; the bad-input cases exit before any node starts, and the failing
node case stops within a few seconds.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import rclpy  # noqa: E402,F401 - tests.required checks it imports

from youbot_bringup.graph import LIFT_TOPICS, RECORDED_TOPICS  # noqa: E402
from youbot_core.sim_config import SimConfig, shipped_config  # noqa: E402
from youbot_core.simulate import simulate  # noqa: E402

from .bags import READERS, read_anyreader, recorded_trajectory  # noqa: E402

LAUNCH = Path(sys.executable).with_name("youbot-launch")
#: A guard against a hung run, not a performance assertion.
RUN_GUARD_S = 300
# The default run is the session's (tests/conftest.py: shared_default_launch), shared with tests/youbot_bringup/test_replay_default_run.py.
pytestmark = pytest.mark.xdist_group("default_launch")


def launch(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"])
    return subprocess.run([str(LAUNCH), *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=RUN_GUARD_S, check=False)


def params_with(tmp_path: Path, name: str, edit) -> Path:
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    edit(doc)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


# --- the one real run --------------------------------------------------------------------

@pytest.fixture(scope="module")
def default_run(shared_default_launch) -> dict:
    """``youbot-launch --out DIR`` of the default config: the session's run (tests/conftest.py), which
    tests/youbot_bringup/test_replay_default_run.py replays."""
    return {**shared_default_launch, "batch": simulate(SimConfig.from_file(shipped_config("default")))}


def test_default_run_exits_0_names_the_bag_and_reports_placed_wall_and_sim_time(default_run) -> None:
    proc, out = default_run["proc"], default_run["out"]
    assert proc.returncode == 0, proc.stderr
    assert f"youbot-launch: bag: {out / 'bag'}" in proc.stdout
    assert "cube PLACED" in proc.stdout
    assert "wall time" in proc.stdout
    sim_s = default_run["batch"].summary()["duration_s"]
    assert f"sim time {sim_s:.2f} s" in proc.stdout
    assert (out / "bag" / "metadata.yaml").is_file() and list((out / "bag").glob("*.mcap"))


def test_default_run_gives_every_process_the_fast_dds_profile_and_fast_dds_takes_it(default_run) -> None:
    """A local launch writes DIR/fastdds.xml too (youbot_ros.dds); Fast DDS parses it in every node (an
    element it does not know makes it print XMLPARSER errors and fall back to its defaults, silently but for that)."""
    from youbot_ros.dds import profile_xml

    out = default_run["out"]
    assert (out / "fastdds.xml").read_text(encoding="utf-8") == profile_xml()
    logs = sorted((out / "logs").glob("*.log"))
    assert len(logs) >= 6
    assert [log.name for log in logs if "XMLPARSER" in log.read_text(encoding="utf-8", errors="replace")] == []


def test_fast_dds_refuses_a_profile_it_does_not_know_loudly(tmp_path) -> None:
    """The check above can fail: a profile with an element Fast DDS does not know makes a real rclpy process
    print XMLPARSER errors."""
    from youbot_ros.dds import profile_xml

    bad = tmp_path / "bad.xml"
    bad.write_text(profile_xml().replace("<leaseAnnouncement>", "<leaseAnnouncements>")
                   .replace("</leaseAnnouncement>", "</leaseAnnouncements>"), encoding="utf-8")
    good = tmp_path / "good.xml"
    good.write_text(profile_xml(), encoding="utf-8")
    code = "import rclpy; rclpy.init(); rclpy.create_node('profile_check').destroy_node(); rclpy.shutdown()"
    seen = {}
    for name, path in (("bad", bad), ("good", good)):
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", FASTRTPS_DEFAULT_PROFILES_FILE=str(path))
        proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0, proc.stderr
        seen[name] = "XMLPARSER" in proc.stdout + proc.stderr
    assert seen == {"bad": True, "good": False}


@pytest.mark.parametrize("reader", sorted(READERS))
def test_default_run_bag_has_every_recorded_topic_including_the_lift(default_run, reader) -> None:
    msgs, counts = READERS[reader](default_run["out"] / "bag")
    empty = [t for t, _ in RECORDED_TOPICS if len(msgs.get(t, [])) == 0 or counts.get(t, 0) != len(msgs[t])]
    assert empty == []
    assert {t for t, _ in LIFT_TOPICS} <= set(msgs)
    n = len(default_run["batch"].plan.rows)
    assert len(msgs["/joint_states"]) == n and len(msgs["/arm/command"]) == n - 1


def test_default_run_trajectory_equals_youbot_sim_scene6(default_run) -> None:
    msgs, _ = read_anyreader(default_run["out"] / "bag")
    np.testing.assert_allclose(recorded_trajectory(msgs), default_run["batch"].scene6_rows, rtol=0, atol=1e-9)


# --- failures ----------------------------------------------------------------------------

def _malformed(tmp_path: Path) -> Path:
    path = tmp_path / "malformed.yaml"
    path.write_text("/**:\n  ros__parameters:\n    control: [kp, 2.0\n", encoding="utf-8")
    return path


def _node_section(tmp_path: Path) -> Path:
    """The controller's own section setting a robot group's value (attack 8, F2: the graph took it, the batch and
    /task/config did not)."""
    return params_with(tmp_path, "node_section.yaml",
                       lambda d: d.update(controller_node={"ros__parameters": {"control": {"kp": 6.0}}}))


def _unknown_key(tmp_path: Path) -> Path:
    return params_with(tmp_path, "unknown.yaml", lambda d: d["/**"]["ros__parameters"]["control"].update(kq=2.0))


@pytest.mark.parametrize(("make_args", "message"), [
    (lambda p: ["--config", str(p / "nope.yaml")], "nope.yaml' does not exist or is not a file"),
    (lambda p: ["--k", "0"], "--k must be an integer >= 1, got 0"),
    (lambda p: ["--config", str(_malformed(p))], "is not valid YAML at line"),
    (lambda p: ["--config", str(_unknown_key(p))], "unknown parameter 'control.kq'"),
    (lambda p: ["--record-topics", ""], "--record-topics needs a selection"),
    (lambda p: ["--config", str(_node_section(p))], "section 'controller_node' sets control.kp = 6.0"),
], ids=["missing_config", "k_zero", "malformed_yaml", "unknown_key", "empty_record_topics", "node_section"])
def test_bad_input_exits_2_with_a_one_line_message(tmp_path, make_args, message) -> None:
    proc = launch(*make_args(tmp_path), "--out", str(tmp_path / "run"), cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("youbot-launch: error: ") and message in lines[0], proc.stderr
    assert not (tmp_path / "run" / "bag").exists()


def test_a_node_that_refuses_to_start_fails_the_launch_with_its_name_and_exit_code(tmp_path) -> None:
    config = params_with(tmp_path, "watchdog0.yaml", lambda d: d.update(
        controller_node={"ros__parameters": {"controller": {"watchdog_ticks": 0}}}))
    proc = launch("--config", str(config), "--no-lift", "--out", str(tmp_path / "run"), cwd=tmp_path)
    assert proc.returncode == 1
    assert "node 'controller_node' failed to start (exit code 2)" in proc.stderr
    assert "controller.watchdog_ticks" in proc.stderr  # the node's own reason, from its log
    assert "cube PLACED" not in proc.stdout


def test_on_an_interrupt_nodes_that_ignore_sigint_are_killed_against_one_deadline_and_named(tmp_path, capsys):
    """Ctrl-C may take 5 s: the nodes get INTERRUPT_STOP_S together (one deadline, not one each), then SIGKILL,
    and each one killed is named. Real processes: two that ignore SIGINT, one that exits on it."""
    import signal
    import time
    from types import SimpleNamespace

    from youbot_bringup.launcher import INTERRUPT_STOP_S, Running, stop_graph

    stubborn = "import signal, sys, time; signal.signal(signal.SIGINT, signal.SIG_IGN); print('up', flush=True); time.sleep(60)"
    polite = "import sys, time; print('up', flush=True); time.sleep(60)"
    running = []
    for name, code in (("stubborn_a", stubborn), ("polite", polite), ("stubborn_b", stubborn)):
        log = (tmp_path / f"{name}.log").open("w", encoding="utf-8")
        proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=log, text=True,
                                start_new_session=True)
        assert proc.stdout.readline() == "up\n"  # its SIGINT handling is in place
        running.append(Running(SimpleNamespace(name=name), proc, log, time.monotonic()))
    t0 = time.monotonic()
    codes = stop_graph(running, None, interrupted=True)
    elapsed = time.monotonic() - t0
    assert codes["stubborn_a"] == codes["stubborn_b"] == -signal.SIGKILL
    assert codes["polite"] == -signal.SIGINT  # Python exits by the signal on an unhandled KeyboardInterrupt
    assert elapsed < 2 * INTERRUPT_STOP_S  # one deadline: one each would take two of them at least
    err = capsys.readouterr().err
    for name in ("stubborn_a", "stubborn_b"):
        assert f"youbot-launch: {name} did not stop within {INTERRUPT_STOP_S:g} s of the interrupt and was killed" in err
    assert "polite" not in err
