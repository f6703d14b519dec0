"""The gain check at start-up (issue 19 item 2): one core function, one line from each tool.

The closed-loop poles of s² + Kp·s + Ki = 0 against segment 1: Kp = 2, Ki = 0.3 has a 6.1 s time
constant (poles −0.163 and −1.837), which is more than a third of the default segment 1, so every
tool warns; Kp = 2, Ki = 1 is critically damped (a double pole at −1, τ = 1 s) and none does.
The CLIs run as real subprocesses.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from youbot_core import SimConfig, shipped_config
from youbot_core.gain_check import SLOW_FRACTION, gain_warning, slow_time_constant

BIN = Path(sys.executable).parent
SLOW = "slow closed-loop pole"


def cli(name: str, *args, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    return subprocess.run([str(BIN / name), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          env=env)


def config_with(tmp_path: Path, kp: float, ki: float) -> Path:
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["control"].update(kp=kp, ki=ki)
    path = tmp_path / f"kp{kp}_ki{ki}.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


@pytest.mark.parametrize("kp, ki", [(2.0, 0.3), (1.0, 0.1), (4.0, 1.0), (3.0, 2.25), (2.0, 6.0)])
def test_the_time_constant_is_that_of_the_slowest_root(kp: float, ki: float) -> None:
    roots = np.roots([1.0, kp, ki])
    assert math.isclose(slow_time_constant(kp, ki), 1.0 / np.min(-roots.real), rel_tol=1e-9)


def test_ki_zero_and_kp_zero_have_their_own_branches() -> None:
    # Ki = 0: the root s = 0 is an integral with no gain; the error is first order, τ = 1/Kp.
    assert slow_time_constant(2.0, 0.0) == 0.5
    assert slow_time_constant(0.0, 0.0) == math.inf and slow_time_constant(0.0, 2.0) == math.inf
    assert "infinite" in gain_warning(0.0, 2.0, 4.0) and "Raise Kp" in gain_warning(0.0, 0.0, 4.0)


def test_the_threshold_is_the_stated_fraction_of_segment_1() -> None:
    tau = slow_time_constant(2.0, 0.3)
    assert gain_warning(2.0, 0.3, tau / SLOW_FRACTION) is None  # exactly at the fraction: no warning
    assert gain_warning(2.0, 0.3, tau / SLOW_FRACTION * 0.999) is not None


def test_the_default_segment_1_puts_the_two_pairs_of_the_issue_either_side() -> None:
    cfg = SimConfig.from_file(shipped_config("default"))
    assert cfg.segment_1_s == cfg.plan().segment_durations_s[0] == 6.85  # the README's figure
    assert slow_time_constant(2.0, 1.0) <= SLOW_FRACTION * cfg.segment_1_s < slow_time_constant(2.0, 0.3)
    warning = cfg.gain_warning(2.0, 0.3)
    assert "Kp = 2, Ki = 0.3" in warning and "6.12 s" in warning and "Ki = Kp²/4 = 1" in warning
    assert cfg.gain_warning() is None  # the shipped gains, Kp = 2, Ki = 0


@pytest.fixture(scope="module")
def sim_runs(tmp_path_factory) -> dict[float, subprocess.CompletedProcess]:
    out = tmp_path_factory.mktemp("gains")
    return {ki: cli("youbot-sim", "--quiet", "--kp", "2", "--ki", ki, "--out", out / str(ki)) for ki in (0.3, 1.0)}


def test_youbot_sim_warns_for_ki_0_3_and_not_for_ki_1(sim_runs) -> None:
    slow, fast = sim_runs[0.3], sim_runs[1.0]
    lines = [line for line in slow.stderr.splitlines() if SLOW in line]
    assert len(lines) == 1 and lines[0].startswith("youbot-sim: warning: Kp = 2, Ki = 0.3"), slow.stderr
    assert SLOW not in fast.stderr, fast.stderr
    # A warning, not a refusal: both run the task (and, with the default anti-windup, place the cube).
    assert slow.returncode == 0 and fast.returncode == 0, (slow.stdout, fast.stdout)


def test_youbot_tune_warns_for_ki_0_3_and_not_for_ki_1(tmp_path) -> None:
    slow = cli("youbot-tune", "--kp-range", "2:2:1", "--ki-range", "0.3:0.3:1", "--out", tmp_path / "a")
    fast = cli("youbot-tune", "--kp-range", "2:2:1", "--ki-range", "1:1:1", "--out", tmp_path / "b")
    assert slow.returncode == 0 and fast.returncode == 0, (slow.stderr, fast.stderr)
    assert [line for line in slow.stderr.splitlines() if SLOW in line][0].startswith("youbot-tune: warning: Kp = 2")
    assert SLOW not in fast.stderr
    grid = cli("youbot-tune", "--kp-range", "2:2:1", "--ki-range", "0:1:11", "--out", tmp_path / "c")
    # A grid gets one line counting its slow pairs: at Kp = 2, the Ki in (0, Ki*) with τ above the fraction.
    limit = SLOW_FRACTION * SimConfig.from_file(shipped_config("default")).segment_1_s
    n_slow = sum(slow_time_constant(2.0, ki) > limit for ki in np.linspace(0.0, 1.0, 11))
    assert 1 < n_slow < 11
    assert f"warning: {n_slow} of 11 pairs give a slow closed-loop pole" in grid.stderr, grid.stderr


def test_youbot_launch_warns_for_ki_0_3_and_not_for_ki_1(tmp_path) -> None:
    # The check runs before the graph starts: an --out whose bag exists stops the launch right after it.
    for ki in (0.3, 1.0):
        (tmp_path / str(ki) / "bag").mkdir(parents=True)
    slow = cli("youbot-launch", "--config", config_with(tmp_path, 2.0, 0.3), "--out", tmp_path / "0.3", timeout=120)
    fast = cli("youbot-launch", "--config", config_with(tmp_path, 2.0, 1.0), "--out", tmp_path / "1.0", timeout=120)
    assert slow.returncode == 2 and "already exists" in slow.stderr, slow.stderr
    assert [line for line in slow.stderr.splitlines() if SLOW in line][0].startswith("youbot-launch: warning: Kp = 2")
    assert fast.returncode == 2 and SLOW not in fast.stderr, fast.stderr
