"""youbot_core.batch equals simulate() member by member; the stacked helpers equal their scalar originals."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

from youbot_core import InputError, SimConfig, shipped_config, simulate
from youbot_core.batch import log6_stacked, odometry_stacked, simulate_batch, sweep_rows
from youbot_core.metrics import overshoot_fraction
from youbot_core.fast import pinv_solve, pinv_solve_stacked
from youbot_core.mecanum import f_matrix, odometry_step
from youbot_core.se3 import exp6, log6

CFG = SimConfig.from_file(shipped_config("default"))
#: The default gains; Ki = 6 (the shipped 'overshoot' config, ~36% overshoot); a stiff Kp = 8.
PAIRS = [(2.0, 0.0), (2.0, 6.0), (8.0, 1.0)]


@pytest.fixture(scope="module")
def batch():
    kp, ki = zip(*PAIRS)
    return simulate_batch(CFG, kp, ki, keep_configs=True)


@pytest.fixture(scope="module")
def singles():
    return [simulate(CFG.override("control", kp=p, ki=i)) for p, i in PAIRS]


def test_every_member_equals_its_single_run_to_1e_9(batch, singles) -> None:
    for b, r in enumerate(singles):
        np.testing.assert_allclose(batch.configs[b], r.configs, atol=1e-9, rtol=0)
        np.testing.assert_allclose(batch.xerr[b], r.xerr, atol=1e-9, rtol=0)
        np.testing.assert_array_equal(batch.limited[b], r.limited)
        np.testing.assert_array_equal(batch.saturated[b], r.saturated)


def test_joint_limits_bind_in_the_compared_runs(batch, singles) -> None:
    # Otherwise the equality above would not exercise the column-zeroing rounds.
    assert all(r.limited.any() for r in singles)
    assert batch.limited.any(axis=(1, 2)).all()


def test_summaries_equal_the_single_runs(batch, singles) -> None:
    for b, r in enumerate(singles):
        ours, theirs = batch.summary(b), r.summary()
        for key, value in theirs.items():
            if isinstance(value, float):
                assert ours[key] == pytest.approx(value, abs=1e-9), key
            elif key in ("cube_final", "cube_goal"):
                np.testing.assert_allclose(ours[key], value, atol=1e-9)
            else:
                assert ours[key] == value, key


def test_overshoot_is_large_for_ki_6_and_zero_for_the_default(batch) -> None:
    default, ringing = batch.summary(0)["overshoot"], batch.summary(1)["overshoot"]
    assert max(default) < 0.01
    assert min(ringing) > 0.3  # the shipped config says "about 36% per component"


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


# --- stacked helpers against the scalar functions, every branch ------------------------------------------


def test_log6_stacked_equals_log6_on_every_branch() -> None:
    twists = [
        [0.3, -0.2, 0.5, 0.1, 0.2, -0.3],  # generic
        [1e-8, 0, 2e-8, 0.1, 0, 0],  # θ ≈ 0
        [0, 0, 0, 1, 2, 3],  # pure translation
        [0, np.pi - 1e-5, 0, 0.1, 0, 0.2],  # θ ≈ π
    ]
    T = np.array([exp6(np.array(t)) for t in twists])
    np.testing.assert_allclose(log6_stacked(T), [log6(t) for t in T], atol=1e-12, rtol=0)


def test_odometry_stacked_equals_odometry_step_straight_and_arc() -> None:
    q = np.array([[0.3, 1.0, -2.0], [0.0, 0.0, 0.0], [-1.0, 0.5, 0.5]])
    dw = np.array([[0.1, 0.1, 0.1, 0.1], [-0.2, 0.2, 0.2, -0.2], [0.3, -0.1, 0.2, 0.05]])
    expect = [odometry_step(a, b) for a, b in zip(q, dw)]
    np.testing.assert_allclose(odometry_stacked(q, dw, f_matrix()), expect, atol=1e-15)


def test_pinv_solve_equals_numpy_pinv_full_rank_rank_deficient_and_near_cutoff() -> None:
    rng = np.random.default_rng(3)
    J_full = rng.normal(size=(6, 9))
    J_rank5 = J_full.copy()
    J_rank5[5] = J_rank5[4]  # two equal rows: rank 5, J Jᵀ singular
    U, _, Vt = np.linalg.svd(J_full, full_matrices=False)
    J_cut = U @ np.diag([1, 1, 1, 1, 1, 0.999e-3]) @ Vt  # a singular value just under rcond·σ_max
    J_zero_cols = J_full.copy()
    J_zero_cols[:, 4:8] = 0.0  # four held joints: rank 5
    v = rng.normal(size=6)
    for J in (J_full, J_rank5, J_cut, J_zero_cols):
        expect = np.linalg.pinv(J, rcond=1e-3) @ v
        np.testing.assert_allclose(pinv_solve(J, v, 1e-3), expect, atol=1e-9, rtol=0)
    stack = np.array([J_full, J_rank5, J_cut, J_zero_cols])
    vs = np.tile(v, (4, 1))
    np.testing.assert_allclose(pinv_solve_stacked(stack, vs, 1e-3),
                               [np.linalg.pinv(J, rcond=1e-3) @ v for J in stack], atol=1e-9, rtol=0)


# --- youbot-tune -------------------------------------------------------------------------------------------


def test_youbot_tune_writes_csv_and_heatmap(tmp_path) -> None:
    out = tmp_path / "tune"
    proc = subprocess.run([sys.executable, "-m", "youbot_core.cli_tune", "--kp-range", "1:3:2", "--ki-range", "0:1:1",
                           "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with (out / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [(float(r["kp"]), float(r["ki"])) for r in rows] == [(1.0, 0.0), (3.0, 0.0)]
    assert (out / "heatmap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, message", [
    (["--kp-range", "1:2"], "--kp-range must be a:b:n"),
    (["--ki-range", "3:1:4"], "--ki-range must have 0 <= a <= b"),
    (["--config", "/nonexistent.yaml"], "nonexistent"),
])
def test_youbot_tune_bad_input_exits_2_with_one_line(args, message, tmp_path) -> None:
    proc = subprocess.run([sys.executable, "-m", "youbot_core.cli_tune", *args, "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert message in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
