"""TrajectoryGenerator: exact row count, continuity, rest at every boundary, key poses, gripper, options."""

from __future__ import annotations


import numpy as np
import pytest

from youbot_core import InputError, TrajectoryOptions, UnreachableError, plan_trajectory, trajectory_generator
from youbot_core.se3 import log6, planar_pose, rotation_angle, row_to_se3, trans_inv
from youbot_core.task import Task
from youbot_core.trajectory import MIN_GRIPPER_TIME, PEAK_RATE, SEGMENT_GRIPPER, time_scaling

TASK = Task()
POSES = TASK.poses()


def plan(k: int = 1, **options):
    return plan_trajectory(*POSES, k=k, options=TrajectoryOptions(**options))


def segment_ticks(p) -> list[tuple[int, int]]:
    """(first row, row after the last) of each segment; the row after is the next key pose."""
    per = 0.01 / p.k
    starts = [round(s / per) for s in p.segment_starts_s] + [len(p.rows) - 1]
    return list(zip(starts[:-1], starts[1:]))


@pytest.mark.parametrize("k", [1, 2, 5, 10])
def test_row_count_is_exact(k: int) -> None:
    # One row per 0.01/k s from t = 0 to t = T inclusive: N = round(T·k/0.01) + 1.
    p = plan(k)
    assert p.rows.shape == (round(p.duration_s * k / 0.01) + 1, 13)


def test_trajectory_generator_returns_the_plan_rows() -> None:
    np.testing.assert_array_equal(trajectory_generator(*POSES, k=2), plan(2).rows)


def test_segment_durations_are_whole_frames() -> None:
    # Durations are rounded up to 0.01 s so boundaries fall on animation frames for every k.
    for d in plan().segment_durations_s:
        assert abs(d / 0.01 - round(d / 0.01)) < 1e-6


@pytest.mark.parametrize(("path", "scaling"), [("cartesian", "cubic"), ("cartesian", "quintic")])
def test_cartesian_steps_are_bounded_by_the_peak_speed(path: str, scaling: str) -> None:
    # On a straight line the speed peaks at PEAK_RATE·distance/T ≤ max_linear_speed (0.3 m/s),
    # so no step between rows exceeds 0.3 m/s · 0.01 s = 3 mm.
    p = plan(path=path, scaling=scaling)
    steps = np.linalg.norm(np.diff(p.rows[:, 9:12], axis=0), axis=1)
    assert steps.max() <= 0.3 * 0.01 * (1 + 1e-9)


def test_screw_steps_are_bounded_by_the_screw_speed() -> None:
    # On a screw X(s) = X0 exp([S]s) the origin moves at |v_S|·ṡ, with v_S the linear part of
    # S = log(X0⁻¹X1): the peak step per segment is |v_S|·PEAK_RATE/T·dt.
    p = plan(path="screw", scaling="quintic")
    for seg, (a, b) in enumerate(segment_ticks(p)):
        twist = log6(trans_inv(p.key_poses[seg]) @ p.key_poses[seg + 1])
        bound = np.linalg.norm(twist[3:]) * PEAK_RATE["quintic"] / p.segment_durations_s[seg] * 0.01
        steps = np.linalg.norm(np.diff(p.rows[a : b + 1, 9:12], axis=0), axis=1)
        assert steps.max() <= bound * (1 + 1e-6) + 1e-15, f"segment {seg + 1}"


@pytest.mark.parametrize("path", ["screw", "cartesian"])
def test_rotation_steps_are_bounded_by_the_peak_angular_speed(path: str) -> None:
    # Both paths turn as R0 exp([ω̂]θ s): the angular speed peaks at PEAK_RATE·θ/T ≤ 0.8 rad/s,
    # so no step between rows exceeds 0.8 rad/s · 0.01 s = 8 mrad.
    p = plan(path=path)
    R = p.rows[:, :9].reshape(-1, 3, 3)
    angles = [rotation_angle(a.T @ b) for a, b in zip(R, R[1:])]
    assert max(angles) <= 0.8 * 0.01 * (1 + 1e-6)


#: Bound on (first step)/(middle step) for a segment of n rows. Cubic: s(1/n) = 3/n² − 2/n³ and
#: the middle step is s'(1/2)/n = 1.5/n, ratio ≈ 2/n. Quintic: s(1/n) ≈ 10/n³ against 1.875/n,
#: ratio ≈ 5.33/n². A moving start (ṡ(0) ≠ 0) would give a ratio of order 1.
REST_RATIO = {"cubic": lambda n: 2.2 / n, "quintic": lambda n: 6.0 / n**2}


@pytest.mark.parametrize("scaling", ["cubic", "quintic"])
@pytest.mark.parametrize("k", [1, 10])
def test_every_segment_starts_and_ends_at_rest(scaling: str, k: int) -> None:
    # Finite differences of the 12 pose numbers: ṡ(0) = ṡ(1) = 0, so the first and last steps of
    # each moving segment are a vanishing fraction of its middle step.
    p = plan(k, scaling=scaling)
    for seg, (a, b) in enumerate(segment_ticks(p)):
        if seg in (2, 6):
            continue  # the gripper segments do not move at all (tested below)
        n = b - a
        d = np.linalg.norm(np.diff(p.rows[a : b + 1, :12], axis=0), axis=1)
        mid = d[n // 2]
        assert d[0] < REST_RATIO[scaling](n) * mid, f"segment {seg + 1} start"
        assert d[-1] < REST_RATIO[scaling](n) * mid, f"segment {seg + 1} end"


@pytest.mark.parametrize("path", ["screw", "cartesian"])
def test_every_segment_reaches_its_target_key_pose(path: str) -> None:
    p = plan(path=path)
    for seg, (_, b) in enumerate(segment_ticks(p)):
        np.testing.assert_allclose(row_to_se3(p.rows[b]), p.key_poses[seg + 1], atol=1e-12, err_msg=f"seg {seg + 1}")


def test_first_row_is_the_initial_pose_and_the_key_poses_are_the_task() -> None:
    p = plan()
    np.testing.assert_array_equal(row_to_se3(p.rows[0]), TASK.tse_initial())
    np.testing.assert_allclose(p.key_poses[2], TASK.tsc_initial() @ TASK.tce_grasp(), atol=1e-15)
    np.testing.assert_allclose(p.key_poses[6], TASK.tsc_final() @ TASK.tce_grasp(), atol=1e-15)


@pytest.mark.parametrize("k", [1, 3])
def test_gripper_value_per_segment(k: int) -> None:
    # 0 open, 1 closed: open, open, close, closed, closed, closed, open, open.
    p = plan(k)
    for seg, (a, b) in enumerate(segment_ticks(p)):
        np.testing.assert_array_equal(p.rows[a:b, 12], SEGMENT_GRIPPER[seg])
    assert p.rows[-1, 12] == 0


@pytest.mark.parametrize("gripper_time", [MIN_GRIPPER_TIME, 1.0])
def test_gripper_segments_hold_still_for_at_least_0_625_s(gripper_time: float) -> None:
    p = plan(2, gripper_time=gripper_time)
    for seg in (2, 6):
        a, b = segment_ticks(p)[seg]
        assert p.segment_durations_s[seg] >= MIN_GRIPPER_TIME
        assert (b - a) * p.dt >= MIN_GRIPPER_TIME - 1e-12
        np.testing.assert_allclose(p.rows[a : b + 1, :12], np.tile(p.rows[a, :12], (b - a + 1, 1)), atol=1e-12)


def test_gripper_time_below_0_625_s_is_rejected() -> None:
    from youbot_core.errors import ConfigError
    from youbot_core.declared_params import from_mapping

    with pytest.raises(ConfigError, match=r"trajectory.gripper_time' = 0.5 is out of range: must be >= 0.625"):
        from_mapping(TrajectoryOptions, {"gripper_time": 0.5}, prefix="trajectory.")


def test_cartesian_path_moves_the_origin_along_a_straight_line() -> None:
    # Every position of a segment lies on the chord p0 → p1 at fraction s(t/T).
    p = plan(path="cartesian", scaling="cubic")
    for seg, (a, b) in enumerate(segment_ticks(p)):
        p0, p1 = p.key_poses[seg][:3, 3], p.key_poses[seg + 1][:3, 3]
        chord = p1 - p0
        if np.linalg.norm(chord) < 1e-9:
            continue
        s = time_scaling(np.arange(b - a) / (b - a), "cubic")
        np.testing.assert_allclose(p.rows[a:b, 9:12], p0 + s[:, None] * chord, atol=1e-12)


def test_screw_path_is_not_straight_when_it_rotates() -> None:
    # Segment 1 rotates by ~90° about an offset axis: the screw origin leaves the chord by > 1 cm.
    p = plan(path="screw")
    a, b = segment_ticks(p)[0]
    p0, p1 = p.key_poses[0][:3, 3], p.key_poses[1][:3, 3]
    u = (p1 - p0) / np.linalg.norm(p1 - p0)
    off = p.rows[a:b, 9:12] - p0
    deviation = np.linalg.norm(off - (off @ u)[:, None] * u, axis=1)
    assert deviation.max() > 0.01


def test_time_scalings_closed_form() -> None:
    # At τ = 1/4: cubic 3/16 − 2/64 = 0.15625, quintic 10/64 − 15/256 + 6/1024 = 0.103515625.
    np.testing.assert_allclose(time_scaling(0.25, "cubic"), 0.15625, atol=1e-15)
    np.testing.assert_allclose(time_scaling(0.25, "quintic"), 0.103515625, atol=1e-15)


def test_quintic_takes_longer_than_cubic_for_the_same_peak_speed() -> None:
    # Peak ṡ·T is 1.875 (quintic) vs 1.5 (cubic): a speed-limited segment lasts 1.25× longer.
    cubic, quintic = plan(scaling="cubic"), plan(scaling="quintic")
    ratio = quintic.segment_durations_s[4] / cubic.segment_durations_s[4]
    assert ratio == pytest.approx(1.875 / 1.5, abs=0.01)
    assert len(quintic.rows) > len(cubic.rows)


# --- bad input ------------------------------------------------------------------------------------


@pytest.mark.parametrize("k", [0, -1, 1.5, True, "2"])
def test_k_must_be_a_positive_integer(k: object) -> None:
    with pytest.raises(InputError, match=r"k must be an integer >= 1 .*got " + repr(k).replace(".", r"\.")):
        plan_trajectory(*POSES, k=k)


def test_a_plan_takes_five_poses() -> None:
    with pytest.raises(InputError, match="a plan takes the 5 poses tse_initial, .*; got 4"):
        plan_trajectory(*POSES[:4])


def test_non_se3_input_is_rejected() -> None:
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(InputError, match="tsc_final is not in SE\\(3\\)"):
        plan_trajectory(POSES[0], POSES[1], bad, POSES[3], POSES[4])


def test_a_cube_one_metre_up_is_unreachable() -> None:
    # The wrist reaches z ≤ 0.536 m; a cube centre at z = 1.025 puts the grasp wrist near 1.18 m.
    flying = planar_pose(1.0, 0.0, 0.0, 1.025)
    with pytest.raises(UnreachableError, match=r"grasp at the cube's start is unreachable: the wrist would be at z"):
        plan_trajectory(POSES[0], flying, POSES[2], POSES[3], POSES[4])


def test_unknown_option_is_rejected() -> None:
    from youbot_core.errors import ConfigError

    with pytest.raises(ConfigError, match="unknown parameter 'max_speed'"):
        trajectory_generator(*POSES, max_speed=1.0)


def test_bad_path_choice_is_rejected() -> None:
    from youbot_core.errors import ConfigError

    with pytest.raises(ConfigError, match=r"parameter 'path' = 'spline' is not allowed: must be one of"):
        trajectory_generator(*POSES, path="spline")


def test_reach_warning_counts_the_rows_out_of_reach_and_names_their_segment() -> None:
    """Every row's wrist height, derived here from the rows: the warning counts those outside the arm's
    band. The shipped newtask's standoff screw rises 9 mm above it (the README cites this)."""
    from youbot_core.model import WRIST_OFFSET, WRIST_Z_RANGE
    from youbot_core.se3 import row_to_se3
    from youbot_core.sim_config import SimConfig, shipped_config
    from youbot_core.trajectory import reach_warning

    cfg = SimConfig.from_file(shipped_config("newtask"))
    plan = cfg.plan()
    low, high = WRIST_Z_RANGE
    z = np.array([T[2, 3] - WRIST_OFFSET * T[2, 2] for T in map(row_to_se3, plan.rows)])
    out = (z < low) | (z > high)
    assert {plan.segment_names[plan.segment_of_tick(i)] for i in np.flatnonzero(out)} == {"standoff"}
    warning = cfg.reach_warning()
    assert warning == reach_warning(plan)
    assert f"on {out.sum()} of {len(plan.rows)} rows (segment standoff; the wrist up to z = {z.max():.3f} m" in warning
    assert (out.sum(), len(plan.rows), round(1000 * (z.max() - high))) == (146, 2413, 9)
    assert SimConfig.from_file(shipped_config("default")).reach_warning() is None  # the default stays within
