"""Bad input to youbot-bag-play and youbot-replay: exit 2 with one line naming what is wrong.

Everything here fails before a node starts, on small bags written in tmp_path.
"""

from __future__ import annotations

import pytest

import rclpy  # noqa: F401 - tests.required checks it imports

from .helpers import cli, one_line_error, write_tiny_bag

PLAY, REPLAY = "youbot-bag-play", "youbot-replay"


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("bags")
    text = base / "notes.mcap"
    text.write_text("not a bag\n", encoding="utf-8")
    (base / "empty_dir").mkdir()
    return {"tiny": write_tiny_bag(base / "tiny"), "user": write_tiny_bag(base / "user", user_topic=True),
            "no_config": write_tiny_bag(base / "no_config", task_config=False),
            "text": text, "empty_dir": base / "empty_dir", "base": base}


@pytest.mark.parametrize("args, says", [
    (("{base}/missing",), "no such file or directory"),
    (("{text}",), "is not an MCAP file"),
    (("{empty_dir}",), "expected exactly one .mcap file"),
    (("{tiny}", "--topics", "/odom"), "topic /odom is not in the bag"),
    (("{tiny}", "--rate", "0"), "--rate must be a finite number > 0, got 0.0"),
    (("{tiny}", "--rate", "-2"), "--rate must be a finite number > 0, got -2.0"),
    (("{tiny}", "--rate", "nan"), "--rate must be a finite number > 0, got nan"),
    (("{tiny}", "--clock", "-5"), "--clock HZ must be a finite number > 0"),
    (("{tiny}", "--start", "-1"), "--start must be a finite number of seconds >= 0"),
    (("{tiny}", "--duration", "0"), "--duration must be a finite number of seconds > 0"),
    (("{tiny}", "--start", "60"), "no message of the selected topics in the window [60, end) s (the bag spans 0 to 0.190 s)"),
    (("{tiny}", "--clock", "--topics", "/clock"), "nothing to play"),
    (("{user}", "--topics", "/my/notes", "--wait-for-subscribers"),
     "--wait-for-subscribers: none of the played topics is one the graph subscribes to (/my/notes); "
     "name the topics to wait for: --wait-for-subscribers TOPIC ..."),
    (("{tiny}", "--topics", "/cube/pose", "--wait-for-subscribers", "/odom"),
     "--wait-for-subscribers /odom: that topic is not played (played: /cube/pose)"),
], ids=["missing", "not-mcap", "no-mcap-in-dir", "topic", "rate-0", "rate-negative", "rate-nan", "clock-hz",
        "start-negative", "duration-0", "empty-window", "only-clock", "nothing-to-wait-for", "wait-for-unplayed"])
def test_bag_play_refuses_bad_input_with_one_line_and_exit_2(bags, args, says) -> None:
    line = one_line_error(cli(PLAY, *(a.format(**bags) for a in args)), PLAY)
    assert says in line


@pytest.mark.parametrize("args, says", [
    (("{tiny}", "--node", "no_such_node"), "is neither a node of the graph"),
    (("{tiny}", "--node", "plant_node"), "plant_node cannot be replayed: it owns simulated time"),
    (("{tiny}", "--node", "{text}"), "give --as NAME"),
    (("{tiny}", "--node", "{text}", "--as", "controller_node"), "is not executable"),
    (("{tiny}", "--node", "{text}", "--as", "my-node"), "is not a valid ROS node name"),
    (("{tiny}", "--node", "odometry_node", "--as", "x"), "--as is for an executable path"),
    (("{tiny}", "--node", "odometry_node", "--params", "{base}/none.yaml"), "does not exist"),
    (("{tiny}", "--node", "odometry_node", "--params", "{text}"), "must map node names to 'ros__parameters'"),
    (("{tiny}", "--node", "odometry_node", "--tol", "-1"), "--tol must be a finite number >= 0"),
    (("{no_config}", "--node", "odometry_node"), "the bag has no /task/config"),
    (("{text}", "--node", "odometry_node"), "is not an MCAP file"),
], ids=["unknown-node", "plant", "path-without-as", "not-executable", "bad-name", "as-with-graph-node",
        "params-missing", "params-malformed", "tol", "no-config", "bad-bag"])
def test_replay_refuses_bad_input_with_one_line_and_exit_2(bags, tmp_path, args, says) -> None:
    proc = cli(REPLAY, *(a.format(**bags) for a in args), "--out", tmp_path / "out")
    assert says in one_line_error(proc, REPLAY)


def test_replay_refuses_an_out_dir_that_holds_a_bag(bags, tmp_path) -> None:
    (tmp_path / "out" / "bag").mkdir(parents=True)
    proc = cli(REPLAY, bags["tiny"], "--node", "odometry_node", "--out", tmp_path / "out")
    assert "already exists; choose another --out" in one_line_error(proc, REPLAY)
