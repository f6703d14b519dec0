"""Bad input to youbot-replay: exit 2 with one line naming what is wrong (youbot-bag-play's: tests/youbot_bag).

Everything here fails before a node starts, on small bags written in tmp_path.
"""

from __future__ import annotations

import pytest

import rclpy  # noqa: F401 - tests.required checks it imports

from .replay_helpers import bad_input_bags, cli, one_line_error

REPLAY = "youbot-replay"


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> dict:
    return bad_input_bags(tmp_path_factory.mktemp("bags"))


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
    (("{tiny}", "--node", "odometry_node", "--settle", "0"), "--settle must be a finite number of seconds > 0, got 0.0"),
    (("{tiny}", "--node", "odometry_node", "--settle", "inf"), "--settle must be a finite number of seconds > 0, got inf"),
    (("{no_config}", "--node", "odometry_node"), "the bag has no /task/config"),
    (("{text}", "--node", "odometry_node"), "is not an MCAP file"),
], ids=["unknown-node", "plant", "path-without-as", "not-executable", "bad-name", "as-with-graph-node",
        "params-missing", "params-malformed", "tol", "settle-zero", "settle-inf", "no-config", "bad-bag"])
def test_replay_refuses_bad_input_with_one_line_and_exit_2(bags, tmp_path, args, says) -> None:
    proc = cli(REPLAY, *(a.format(**bags) for a in args), "--out", tmp_path / "out")
    assert says in one_line_error(proc, REPLAY)


def test_replay_refuses_an_out_dir_that_holds_a_bag(bags, tmp_path) -> None:
    (tmp_path / "out" / "bag").mkdir(parents=True)
    proc = cli(REPLAY, bags["tiny"], "--node", "odometry_node", "--out", tmp_path / "out")
    assert "already exists; choose another --out" in one_line_error(proc, REPLAY)
