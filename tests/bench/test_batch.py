"""youbot_core.batch equals simulate() member by member, on the default task and on a task that takes
the rare branches (θ ≈ π in log6, a dropped singular value, a posture scale-down); youbot-tune."""

from __future__ import annotations

import csv
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from PIL import Image

from youbot_core import InputError, SimConfig, shipped_config, simulate
from youbot_core.batch import simulate_batch, sweep_rows
from youbot_core.metrics import overshoot_fraction
from youbot_core.se3 import NEAR_PI

CFG = SimConfig.from_file(shipped_config("default"))
#: The default gains; Ki = 6 (the shipped 'overshoot' config, ~36% overshoot); a stiff Kp = 8.
PAIRS = [(2.0, 0.0), (2.0, 6.0), (8.0, 1.0)]
#: The robot turned by π − 5e-4 from the reference with its elbow straight (θ3 = 0, outside its range):
#: X_err starts 5e-4 rad short of a half turn, the wheels saturate, the stretched arm is singular.
#: The textbook integral (anti_windup: none): the wound-up integral of Kp = 5, Ki = 6 is what drives
#: the arm into the dropped singular value (the clamp's branch is tested in tests/youbot_core/test_anti_windup.py).
RARE = CFG.override("control", anti_windup="none").override(
    "task", initial_config=[math.pi - 5e-4, 0.0, 0.0, 0.0, 0.2, 0.0, -math.pi / 2 - 0.2, 0.0])
RARE_PAIRS = [(2.0, 0.0), (8.0, 1.0), (5.0, 6.0)]
RARE_TICKS = 300


@pytest.fixture(scope="module")
def batch():
    kp, ki = zip(*PAIRS)
    return simulate_batch(CFG, kp, ki, keep_configs=True)


@pytest.fixture(scope="module")
def singles():
    return [simulate(CFG.override("control", kp=p, ki=i)) for p, i in PAIRS]


@pytest.fixture(scope="module")
def rare():
    kp, ki = zip(*RARE_PAIRS)
    return simulate_batch(RARE, kp, ki, keep_configs=True, max_ticks=RARE_TICKS)


def assert_member_equals(result, b: int, single) -> None:
    member = result.member(b)
    n = member.xerr.shape[0]
    np.testing.assert_allclose(member.configs, single.configs[: n + 1], atol=1e-9, rtol=0)
    np.testing.assert_allclose(member.xerr, single.xerr[:n], atol=1e-9, rtol=0)
    np.testing.assert_array_equal(member.limited, single.limited[:n])
    np.testing.assert_array_equal(member.saturated, single.saturated[:n])
    np.testing.assert_allclose(member.gripper, single.gripper[: n + 1], atol=0, rtol=0)


def test_every_member_equals_its_single_run_to_1e_9(batch, singles) -> None:
    for b, r in enumerate(singles):
        assert_member_equals(batch, b, r)


def test_joint_limits_bind_in_the_compared_runs(batch, singles) -> None:
    # Otherwise the equality above would not exercise the column-zeroing rounds.
    assert all(r.limited.any() for r in singles)
    assert batch.run.limited.any(axis=(1, 2)).all()


def test_the_rare_branches_are_taken_in_the_rare_batch(rare) -> None:
    theta = np.linalg.norm(rare.run.xerr[:, :, :3], axis=2)
    assert np.any(math.pi - theta < NEAR_PI)  # log6's θ ≈ π branch
    assert np.any(rare.run.dropped > 0)  # a singular value of J_e S dropped
    assert np.any(rare.run.posture_scaled)  # the null-space motion scaled under the speed limits
    assert np.any(rare.run.limited) and np.any(rare.run.saturated)


def test_every_rare_member_equals_its_single_run_to_1e_9(rare) -> None:
    from youbot_core.simulate import run_closed_loop

    for b, (p, i) in enumerate(RARE_PAIRS):
        single = run_closed_loop(RARE.override("control", kp=p, ki=i), [p], [i], max_ticks=RARE_TICKS)
        np.testing.assert_allclose(rare.run.configs[b], single.run.configs[0], atol=1e-9, rtol=0)
        np.testing.assert_allclose(rare.run.xerr[b], single.run.xerr[0], atol=1e-9, rtol=0)
        np.testing.assert_array_equal(rare.run.dropped[b], single.run.dropped[0])
        np.testing.assert_array_equal(rare.run.posture_scaled[b], single.run.posture_scaled[0])


def test_summaries_equal_the_single_runs(batch, singles) -> None:
    for b, r in enumerate(singles):
        ours, theirs = batch.summary(b), r.summary()
        assert set(ours) - set(theirs) == {"overshoot"}
        for key, value in theirs.items():
            if isinstance(value, float):
                assert ours[key] == pytest.approx(value, abs=1e-9), key
            elif key in ("cube_final", "cube_goal"):
                np.testing.assert_allclose(ours[key], value, atol=1e-9)
            else:
                assert ours[key] == value, key
        assert batch.member(b).plant_result == r.plant_result


def test_overshoot_is_large_for_ki_6_with_the_textbook_integral_and_zero_for_the_default(batch) -> None:
    # The shipped 'overshoot' config keeps the textbook integral (anti_windup: none) for this.
    textbook = simulate_batch(CFG.override("control", anti_windup="none"), [2.0], [6.0])
    default, ringing = batch.summary(0)["overshoot"], textbook.summary(0)["overshoot"]
    assert max(default) < 0.01
    assert min(ringing) > 0.3  # the shipped config says "about 36% per component"
    # The default anti-windup (a clamped integral) keeps most of the start error out of the integral:
    # every component overshoots less than any component does with the textbook integral.
    assert max(batch.summary(1)["overshoot"]) < min(ringing)


def test_overshoot_definition() -> None:
    # Component 0 starts +1 and dips to −0.3 (30%); component 1 starts −2, peaks at +0.5 (25%);
    # component 2 starts at 0: no initial sign, 0 by definition; component 3 starts below the
    # floor (1e-3): its ratio would be noise over noise, 0 by definition.
    e = np.zeros((3, 6))
    e[:, 0], e[:, 1], e[:, 2], e[:, 3] = [1.0, -0.3, 0.1], [-2.0, 0.5, 0.0], [0.0, 1.0, -1.0], [1e-4, -1e-3, 0.0]
    np.testing.assert_allclose(overshoot_fraction(e, 3), [0.3, 0.25, 0, 0, 0, 0])
    np.testing.assert_allclose(overshoot_fraction(e, 1), 0.0)  # a window of one tick cannot cross


def test_sweep_rows_have_settling_overshoot_and_final_error(batch) -> None:
    rows = sweep_rows(batch)
    assert [(r["kp"], r["ki"]) for r in rows] == PAIRS
    assert rows[0]["settling_time_s"] == batch.summary(0)["settling_time_s"]
    assert {"overshoot_vx", "xerr_final_norm", "success"} <= set(rows[0])


def test_bad_gain_lists_raise_input_error() -> None:
    with pytest.raises(InputError, match="equal-length"):
        simulate_batch(CFG, [1.0, 2.0], [0.0])
    with pytest.raises(InputError, match=">= 0"):
        simulate_batch(CFG, [-1.0], [0.0])
    with pytest.raises(InputError, match="max_ticks must be >= 1, got 0"):
        simulate_batch(CFG, [1.0], [0.0], max_ticks=0)


# --- youbot-tune -------------------------------------------------------------------------------------------


def test_youbot_tune_writes_csv_and_heatmap(tmp_path) -> None:
    out = tmp_path / "tune"
    proc = subprocess.run([sys.executable, "-m", "youbot_batch.cli_tune", "--kp-range", "1:3:2", "--ki-range", "0:1:1",
                           "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with (out / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [(float(r["kp"]), float(r["ki"])) for r in rows] == [(1.0, 0.0), (3.0, 0.0)]
    assert (out / "heatmap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_youbot_tune_says_why_pairs_failed_and_crosses_them_on_the_heatmap(tmp_path) -> None:
    # The textbook integral at Kp = 1, Ki = 0.2 misses the grasp on the default task; Kp = 2, Ki = 0 places it.
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["control"]["anti_windup"] = "none"
    config = tmp_path / "textbook.yaml"
    config.write_text(yaml.safe_dump(doc), encoding="utf-8")
    pngs = {}
    for name, kp_range, ki_range in (("fail", "1:2:2", "0.2:0.2:1"), ("ok", "2:2:1", "0:0:1")):
        proc = subprocess.run([sys.executable, "-m", "youbot_batch.cli_tune", "--config", str(config),
                               "--kp-range", kp_range, "--ki-range", ki_range, "--out", str(tmp_path / name)],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr
        pngs[name] = np.asarray(Image.open(tmp_path / name / "heatmap.png").convert("RGB")).astype(int)
    with (tmp_path / "fail" / "sweep.csv").open() as f:
        rows = {(float(r["kp"]), float(r["ki"])): r for r in csv.DictReader(f)}
    assert rows[(1.0, 0.2)]["success"] == "False" and rows[(1.0, 0.2)]["failure"].startswith("grasp missed")
    assert rows[(2.0, 0.2)]["success"] == "True" and rows[(2.0, 0.2)]["failure"] == ""

    def red(img):  # the crosses are pure red; viridis, the white curve and the axes have none
        return int(np.count_nonzero((img[..., 0] > 200) & (img[..., 1] < 60) & (img[..., 2] < 60)))

    assert red(pngs["fail"]) > 50 and red(pngs["ok"]) == 0


@pytest.mark.parametrize("args, message", [
    (["--kp-range", "1:2"], "--kp-range must be a:b:n"),
    (["--ki-range", "3:1:4"], "--ki-range must have 0 <= a <= b"),
    (["--config", "/nonexistent.yaml"], "nonexistent"),
])
def test_youbot_tune_bad_input_exits_2_with_one_line(args, message, tmp_path) -> None:
    proc = subprocess.run([sys.executable, "-m", "youbot_batch.cli_tune", *args, "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert message in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
