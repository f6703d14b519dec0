"""youbot-bag-play's pure parts (the QoS it publishes with, windows, the schedule) and its bad input:
exit 2 with one line naming what is wrong, before a node starts, on small bags written in tmp_path.
Playing into live subscribers is tests/youbot_bringup/test_replay_short_run.py."""

from __future__ import annotations

import pytest

from youbot_bag import bag_play, bag_qos
from youbot_bag.bag_play import PlayError, read_raw, window
from youbot_ros import qos

from tests.youbot_bringup.replay_helpers import bad_input_bags, cli, one_line_error

PLAY = "youbot-bag-play"


def test_the_bag_qos_wins_and_the_registry_fills_in_for_a_bag_without(tiny) -> None:
    with_qos, without = read_raw(tiny["chunked"]), read_raw(tiny["no_qos"])
    for bag, source in ((with_qos, "bag"), (without, "graph")):
        config, clock = bag.channels["/task/config"], bag.channels["/clock"]
        assert config.qos_source == clock.qos_source == source
        assert config.profile == qos.LATCHED and clock.profile == qos.STREAM
        assert bag_qos.is_latched(config.profile) and not bag_qos.is_latched(clock.profile)


def test_a_window_keeps_recorded_order_within_a_stamp_and_the_latched_head(tiny) -> None:
    bag = read_raw(tiny["chunked"])
    # At t = 0 the recording has /task/config, /clock, /cube/pose in that order: kept.
    assert [m.topic for m in bag.messages[:3]] == ["/task/config", "/clock", "/cube/pose"]
    win = window(bag, ["/clock", "/task/config"], start_s=0.05, duration_s=0.03,
                 latched=lambda t: bag_qos.is_latched(bag.channels[t].profile))
    assert [(m.time_ns, m.topic) for m in win] == [(50_000_000, "/task/config"), (50_000_000, "/clock"),
                                                   (60_000_000, "/clock"), (70_000_000, "/clock")]
    with pytest.raises(PlayError, match=r"no message of the selected topics in the window \[1, 1.5\) s"):
        window(bag, ["/clock"], start_s=1.0, duration_s=0.5)


def test_the_schedule_divides_recorded_spacing_by_the_rate_and_clock_steps_throttle() -> None:
    assert [bag_play.due_s(t, 0, 4.0) for t in (0, 10_000_000, 1_000_000_000)] == [0.0, 0.0025, 0.25]
    assert bag_play.clock_step(None) is None and bag_play.clock_step(bag_play.EVERY_LOG_TIME) == 1
    assert bag_play.clock_step(40.0) == 25_000_000
    sent, last = [], None
    for t in range(0, 100_000_000, 10_000_000):  # ticks every 10 ms, clock at 40 Hz of recorded time
        if bag_play.clock_due(t, last, bag_play.clock_step(40.0)):
            sent.append(t)
            last = t
    assert sent == [0, 30_000_000, 60_000_000, 90_000_000]


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> dict:
    return bad_input_bags(tmp_path_factory.mktemp("bags"))


@pytest.mark.parametrize("args, says", [
    (("{base}/missing",), "no such file or directory"),
    (("{text}",), "is not an MCAP file"),
    (("{empty_dir}",), "not a bag: no .mcap file and no metadata.yaml in the directory"),
    (("{tiny}", "--topics", "/odom"), "topic /odom is not in the bag"),
    (("{tiny}", "--rate", "0"), "--rate must be a finite number >= 0.001 (a thousandth of the recorded pace), got 0.0"),
    (("{tiny}", "--rate", "-2"), "--rate must be a finite number >= 0.001 (a thousandth of the recorded pace), got -2.0"),
    (("{tiny}", "--rate", "nan"), "--rate must be a finite number >= 0.001 (a thousandth of the recorded pace), got nan"),
    (("{tiny}", "--rate", "1e-15"), "--rate must be a finite number >= 0.001 (a thousandth of the recorded pace), got 1e-15"),
    (("{tiny}", "--clock", "-5"), "--clock HZ must be a finite number > 0"),
    (("{tiny}", "--clock", "0"), "--clock HZ must be a finite number > 0 (or no HZ: every new log time), got 0.0"),
    (("{tiny}", "--rate", "fast"), "argument --rate: invalid float value: 'fast' (see youbot-bag-play --help)"),
    (("{tiny}", "--no-such-option"), "unrecognized arguments: --no-such-option"),
    (("{tiny}", "--foxglove", "localhost:99999"), "--foxglove 'localhost:99999': the port must be an integer 0..65535"),
    (("{tiny}", "--start", "-1"), "--start must be a finite number of seconds >= 0"),
    (("{tiny}", "--duration", "0"), "--duration must be a finite number of seconds > 0"),
    (("{tiny}", "--start", "60"), "no message of the selected topics in the window [60, end) s (the bag spans 0 to 0.190 s)"),
    (("{tiny}", "--clock", "--topics", "/clock"), "nothing to play"),
    (("{user}", "--topics", "/my/notes", "--wait-for-subscribers"),
     "--wait-for-subscribers: none of the played topics is one the graph subscribes to (/my/notes); "
     "name the topics to wait for: --wait-for-subscribers TOPIC ..."),
    (("{tiny}", "--topics", "/cube/pose", "--wait-for-subscribers", "/odom"),
     "--wait-for-subscribers /odom: that topic is not played (played: /cube/pose)"),
], ids=["missing", "not-mcap", "no-mcap-in-dir", "topic", "rate-0", "rate-negative", "rate-nan", "rate-tiny", "clock-hz",
        "clock-0", "argparse-value", "argparse-unknown", "foxglove-port",
        "start-negative", "duration-0", "empty-window", "only-clock", "nothing-to-wait-for", "wait-for-unplayed"])
def test_bag_play_refuses_bad_input_with_one_line_and_exit_2(bags, args, says) -> None:
    line = one_line_error(cli(PLAY, *(a.format(**bags) for a in args)), PLAY)
    assert says in line


def test_bag_play_states_its_exit_codes_in_help_and_refuses_a_port_in_use(bags) -> None:
    """--help says what each exit code means (one line per refusal is the rest of the contract); a --foxglove
    port someone listens on already is refused before anything is played."""
    import socket

    out = cli(PLAY, "--help")
    assert out.returncode == 0
    text = " ".join(out.stdout.split())
    assert "Exit codes: 0 played to the end; 130 stopped by Ctrl-C" in text and "2 bad input" in text
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        line = one_line_error(cli(PLAY, bags["tiny"], "--foxglove", f"127.0.0.1:{port}"), PLAY)
    assert f"--foxglove '127.0.0.1:{port}': cannot listen on 127.0.0.1:{port}" in line
