"""The gain check at start-up (issue 19 item 2, issue 32 item 7): consistent with the shipped anti-windup.

The check runs the sampled loop (youbot_core.gain_check): it warns exactly when the start error will
not settle in segment 1. Kp = 2, Ki = 0.3 with the shipped clamp settles (faster than Ki = 0): no
warning. Kp = 250 (Kp·dt = 2.5) and Ki = 1e6 (Ki·dt² = 100) make the sampled loop unstable, and
Kp = 0.3 is too slow: a warning each. The model is checked against the real batch simulator, and the
CLIs run as real subprocesses (youbot-sim's own cases are in tests/cli/test_cli_cases.py).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from youbot_core import SimConfig, shipped_config
from youbot_core.gain_check import LoopModel, gain_warning, sampled_poles, sampled_stable, warned_pairs
from youbot_core.metrics import settling_time
from youbot_core.simulate import simulate

BIN = Path(sys.executable).parent
WARN = "warning: Kp ="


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


@pytest.mark.parametrize("kp, ki", [(2.0, 0.0), (2.0, 0.3), (150.0, 10.0), (199.0, 0.0), (201.0, 0.0),
                                    (2.0, 39_000.0), (2.0, 40_000.0), (2.0, 1e6), (250.0, 0.0)])
def test_jurys_test_agrees_with_the_poles_of_the_sampled_loop(kp: float, ki: float) -> None:
    # e_{n+1} = e_n − dt (Kp e_n + Ki I_{n+1}), I_{n+1} = I_n + e_n dt: the companion matrix's eigenvalues.
    dt = 0.01
    a = np.array([[1.0 - kp * dt - ki * dt * dt, -ki * dt], [dt, 1.0]])
    eig = np.sort(np.abs(np.linalg.eigvals(a)))[::-1]
    np.testing.assert_allclose(sorted((abs(z) for z in sampled_poles(kp, ki, dt)), reverse=True), eig, atol=1e-9)
    error_stable = (abs(1.0 - kp * dt) < 1.0) if ki == 0.0 else bool(eig[0] < 1.0)
    assert sampled_stable(kp, ki, dt) == error_stable


def test_kp_zero_and_ki_zero_are_their_own_branches() -> None:
    cfg = SimConfig.from_file(shipped_config("default"))
    m = LoopModel.of(cfg)
    assert "no proportional gain" in gain_warning(0.0, 0.0, cfg.segment_1_s, m)
    assert "no proportional gain" in gain_warning(0.0, 2.0, cfg.segment_1_s, m)
    assert gain_warning(2.0, 0.0, cfg.segment_1_s, m) is None  # the shipped gains


@pytest.fixture(scope="module")
def default_cfg() -> SimConfig:
    return SimConfig.from_file(shipped_config("default"))


@pytest.mark.parametrize("kp, ki", [(2.0, 0.3), (2.0, 0.0), (0.3, 0.0), (250.0, 0.0), (2.0, 1e6)])
def test_the_check_warns_exactly_when_the_real_loop_does_not_settle_in_segment_1(default_cfg, kp, ki) -> None:
    # The oracle: the batch simulator's own settling time against the end of segment 1.
    cfg = default_cfg.override("control", kp=kp, ki=ki)
    settle = settling_time(simulate(cfg).xerr, cfg.dt)
    settled = settle is not None and settle <= cfg.segment_1_s
    assert (cfg.gain_warning() is None) == settled, (kp, ki, settle, cfg.gain_warning())


def test_the_clamped_integral_is_not_warned_for_and_the_textbook_one_is(default_cfg) -> None:
    # The case: Ki = 0.3 settles thanks to the clamp; without anti-windup it is the old slow pole.
    assert default_cfg.gain_warning(2.0, 0.3) is None
    none = default_cfg.override("control", anti_windup="none")
    w = none.gain_warning(2.0, 0.3)
    settle = settling_time(simulate(none.override("control", ki=0.3)).xerr, none.dt)
    assert (w is None) == (settle is not None and settle <= none.segment_1_s), (w, settle)


def test_a_sweep_is_warned_for_pair_by_pair_as_one_check_would(default_cfg) -> None:
    kps = np.array([0.3, 2.0, 2.0, 250.0, 2.0])
    kis = np.array([0.0, 0.0, 0.3, 0.0, 1e6])
    got = warned_pairs(kps, kis, default_cfg.segment_1_s, LoopModel.of(default_cfg))
    want = [default_cfg.gain_warning(float(p), float(i)) is not None for p, i in zip(kps, kis)]
    assert got.tolist() == want == [True, False, False, True, True]


def test_youbot_tune_counts_the_pairs_it_warns_for(tmp_path) -> None:
    one = cli("youbot-tune", "--kp-range", "0.3:0.3:1", "--ki-range", "0:0:1", "--out", tmp_path / "a")
    fine = cli("youbot-tune", "--kp-range", "2:2:1", "--ki-range", "0.3:0.3:1", "--out", tmp_path / "b")
    assert one.returncode == 0 and fine.returncode == 0, (one.stderr, fine.stderr)
    assert [line for line in one.stderr.splitlines() if WARN in line][0].startswith("youbot-tune: warning: Kp = 0.3")
    assert WARN not in fine.stderr, fine.stderr
    grid = cli("youbot-tune", "--kp-range", "0.3:2:2", "--ki-range", "0:0.3:2", "--out", tmp_path / "c")
    assert grid.returncode == 0, grid.stderr
    assert "warning: 2 of 4 pairs will not settle the start error in segment 1" in grid.stderr, grid.stderr


def test_youbot_launch_warns_for_kp_0_3_and_not_for_ki_0_3(tmp_path) -> None:
    # The check runs before the graph starts: an --out whose bag exists stops the launch right after it.
    for kp, ki in ((0.3, 0.0), (2.0, 0.3)):
        (tmp_path / f"{kp}-{ki}" / "bag").mkdir(parents=True)
    slow = cli("youbot-launch", "--config", config_with(tmp_path, 0.3, 0.0), "--out", tmp_path / "0.3-0.0",
               timeout=120)
    fine = cli("youbot-launch", "--config", config_with(tmp_path, 2.0, 0.3), "--out", tmp_path / "2.0-0.3",
               timeout=120)
    assert slow.returncode == 2 and "already exists" in slow.stderr, slow.stderr
    assert [line for line in slow.stderr.splitlines() if WARN in line][0].startswith("youbot-launch: warning: Kp = 0.3")
    assert fine.returncode == 2 and WARN not in fine.stderr, fine.stderr
