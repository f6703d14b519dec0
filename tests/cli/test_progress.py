"""Long commands draw a progress bar on a terminal and print only their result lines when piped.

Each tool runs twice as a real subprocess: stderr on a pseudo-terminal (a bar is drawn: tqdm
redraws it with carriage returns), then piped (no carriage return, nothing but the result
lines on stdout and nothing on stderr).
"""

from __future__ import annotations

import pytest

from tests.youbot_bringup.test_inprocess import short_task_config

from .conftest import has_bar, run


def both(name: str, *args: str, cwd) -> tuple:
    (cwd / "tty").mkdir()
    (cwd / "pipe").mkdir()
    return run(name, *args, cwd=cwd / "tty", tty=True), run(name, *args, cwd=cwd / "pipe")


def assert_quiet(piped, result_prefix: str) -> None:
    assert not has_bar(piped.stderr) and not has_bar(piped.stdout), piped.stderr[-500:]
    assert piped.stderr == "", piped.stderr[-500:]
    assert all(line.startswith(result_prefix) for line in piped.stdout.splitlines()), piped.stdout


def test_youbot_sim_shows_ticks_on_a_terminal_and_is_quiet_piped(tmp_path):
    config = short_task_config(tmp_path / "short.yaml")
    tty, piped = both("youbot-sim", "--config", str(config), "--out", "s", cwd=tmp_path)
    assert tty.code == piped.code == 0, piped.stderr
    assert has_bar(tty.stderr) and "youbot-sim" in tty.stderr and "/516" in tty.stderr  # ticks of the task
    assert_quiet(piped, "youbot-sim:")


def test_youbot_tune_shows_ticks_on_a_terminal_and_is_quiet_piped(tmp_path):
    tty, piped = both("youbot-tune", "--kp-range", "1:2:2", "--ki-range", "0:0:1", "--out", "t", cwd=tmp_path)
    assert tty.code == piped.code == 0, piped.stderr
    assert has_bar(tty.stderr) and "youbot-tune (2 pairs)" in tty.stderr and "tick" in tty.stderr
    assert_quiet(piped, "youbot-tune:")


def test_youbot_analyze_shows_its_stages_on_a_terminal_and_is_quiet_piped(tmp_path):
    from tests.youbot_analysis.bagfixture import write_sim_bag
    from youbot_core.sim_config import SimConfig
    from youbot_core.simulate import simulate

    cfg = SimConfig.from_file(short_task_config(tmp_path / "short.yaml"))
    bag = write_sim_bag(tmp_path / "bag", cfg, simulate(cfg), lift={"seq_hold_s": 0.5, "working_height_m": 0.1})
    tty, piped = both("youbot-analyze", str(bag), "--out", "analysis", cwd=tmp_path)
    assert tty.code == piped.code == 0, piped.stderr
    assert has_bar(tty.stderr) and "drawing animation.gif" in tty.stderr
    assert_quiet(piped, "youbot-analyze:")
    assert (tmp_path / "pipe" / "analysis" / "animation.gif").is_file()


def test_youbot_launch_shows_sim_time_against_the_task_on_a_terminal_and_is_quiet_piped(tmp_path):
    config = short_task_config(tmp_path / "short.yaml")
    tty, piped = both("youbot-launch", "--config", str(config), "--no-lift", "--out", "run", cwd=tmp_path)
    assert tty.code == piped.code == 0, piped.stderr
    assert has_bar(tty.stderr) and "sim s" in tty.stderr
    assert "5.16 sim s" in tty.stderr  # the bar's total is the task's length (517 ticks)
    assert_quiet(piped, "youbot-launch:")


@pytest.mark.parametrize("benchmark", ["B1"])
def test_bench_names_the_running_benchmark_on_a_terminal_and_is_quiet_piped(tmp_path, benchmark):
    tty, piped = both("bench/run.py", "--quick", "--only", benchmark, "--out", "results", cwd=tmp_path)
    assert tty.code == piped.code == 0, piped.stderr
    assert has_bar(tty.stderr) and "bench: b1_control_step" in tty.stderr
    assert not has_bar(piped.stderr) and piped.stderr == ""
    assert [line.split(":")[0] for line in piped.stdout.splitlines()] == [benchmark, "bench"]
