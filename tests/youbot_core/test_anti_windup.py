"""PI control that does not wind up (issue 19): the anti-windup of ``control.anti_windup``.

- The kernel equals the numpy reference (ControlLaw.integrate) to 1e-12 on each branch: ``none``,
  ``conditional`` a few ulp either side of its window, ``clamp`` inside and at its bound, in whole
  control steps and in a closed-loop run with gains that integrate.
- With the product's default, a coarse grid over Kp ∈ [1, 4], Ki ∈ [0, 4] places the cube at every
  pair on the default and newtask configurations; with ``none`` the textbook law still fails in the
  band the issue reports (so the grid test can fail, and the anti-windup is what fixes it).
- ``none`` is the textbook law: feedback_control's default, and the overshoot deliverable's setting.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from youbot_core import ControlConfig, SimConfig, kernel as K, servo, shipped_config
from youbot_core.batch import simulate_batch, sweep_rows
from youbot_core.control import (
    ANTI_WINDUP, PRODUCT_ANTI_WINDUP, TEXTBOOK_ANTI_WINDUP, ControlLaw, feedback_control, feedback_step,
    to_column_order,
)
from youbot_core.errors import ConfigError, InputError
from youbot_core.model import DEFAULT_JOINT_LIMITS, end_effector_pose
from youbot_core.se3 import exp6

COMPILED = servo.CompiledBackend(K)
COLUMNS = to_column_order(np.array([4.0] * 5 + [20.0] * 4))
#: The coarse grid of issue 19 item 4, with the failure band it reports (Kp 1–1.5, Ki 0.1–0.4) inside.
GRID_KP = (1.0, 1.5, 2.0, 3.0, 4.0)
GRID_KI = (0.0, 0.2, 0.4, 1.0, 2.0, 3.0, 4.0)


def law(method: str, **kw) -> ControlLaw:
    return ControlLaw(kp=2.0, ki=1.0, dt=0.01, joint_limits=DEFAULT_JOINT_LIMITS, pinv_tol=5e-3, wheel_weight=30.0,
                      posture_gain=3.0, speed_limits=COLUMNS, anti_windup=method, **kw)


def integrate_both(lw: ControlLaw, integral, xerr) -> tuple[np.ndarray, np.ndarray, int]:
    """(reference ∫, kernel ∫, kernel's branch) for one update."""
    integral, xerr = np.asarray(integral, dtype=float), np.asarray(xerr, dtype=float)
    ref = lw.integrate(integral, xerr)
    got = integral.copy()
    branch = K.integrate_into(got, xerr, K.pack_law(lw))
    return ref, got, int(branch)


def test_none_is_the_textbook_integral() -> None:
    ref, got, branch = integrate_both(law("none"), np.full(6, 0.3), np.full(6, 2.0))
    np.testing.assert_array_equal(ref, np.full(6, 0.3) + np.full(6, 2.0) * 0.01)  # no window, no bound
    np.testing.assert_array_equal(got, ref)
    assert branch == 0


@pytest.mark.parametrize("ulps", [-4, -1, 0, 1, 4])
def test_conditional_a_few_ulp_either_side_of_the_window(ulps: int) -> None:
    # xerr along one axis: ‖X_err‖ is exactly |x| in both (sqrt of one square), so the ulp steps are exact.
    window = 0.02
    x = window
    for _ in range(abs(ulps)):
        x = math.nextafter(x, math.inf if ulps > 0 else -math.inf)
    xerr = np.array([0.0, 0.0, 0.0, x, 0.0, 0.0])
    start = np.array([0.001, -0.002, 0.0, 0.003, 0.0, 0.0])
    ref, got, branch = integrate_both(law("conditional", integral_window=window), start, xerr)
    np.testing.assert_array_equal(got, ref)
    if ulps > 0:  # above the window: held
        assert branch == 1
        np.testing.assert_array_equal(ref, start)
    else:  # at or below: integrates
        assert branch == 0
        np.testing.assert_array_equal(ref, start + xerr * 0.01)


def test_conditional_decides_on_the_norm_of_all_six_components() -> None:
    # Each component 0.009 is inside a 0.02 window, but ‖X_err‖ = 0.022 is not.
    ref, got, branch = integrate_both(law("conditional", integral_window=0.02), np.zeros(6), np.full(6, 0.009))
    assert branch == 1 and not ref.any() and not got.any()


@pytest.mark.parametrize("start, expect_branch", [(0.0, 0), (0.00995, 2), (-0.00995, 2)])
def test_clamp_inside_and_at_its_bound(start: float, expect_branch: int) -> None:
    lw = law("clamp", integral_limit=0.01)
    xerr = np.array([1.0, -1.0, 0.5, -0.5, 0.2, 0.0])
    ref, got, branch = integrate_both(lw, np.full(6, start), xerr)
    np.testing.assert_array_equal(got, ref)
    assert branch == expect_branch
    assert np.all(np.abs(ref) <= 0.01)
    if expect_branch == 2:
        assert 0.01 in np.abs(ref)


@pytest.mark.parametrize("ulps", [-2, 0, 1, 3])
def test_clamp_a_few_ulp_either_side_of_its_bound(ulps: int) -> None:
    # X_err = 0, so the integral before clamping is exactly the start: lim itself stays, lim + 1 ulp is clamped.
    lim = 0.01
    x = lim
    for _ in range(abs(ulps)):
        x = math.nextafter(x, math.inf if ulps > 0 else -math.inf)
    for sign in (1.0, -1.0):
        ref, got, branch = integrate_both(law("clamp", integral_limit=lim), np.full(6, sign * x), np.zeros(6))
        np.testing.assert_array_equal(got, ref)
        assert branch == (2 if ulps > 0 else 0)
        np.testing.assert_array_equal(ref, np.full(6, sign * min(x, lim)))


@pytest.mark.parametrize("method", ANTI_WINDUP)
def test_whole_control_steps_equal_the_reference_to_1e_12_with_each_method(method: str) -> None:
    rng = np.random.default_rng(19)
    lw = law(method, integral_window=0.05, integral_limit=0.004)
    branches = set()
    for i in range(200):
        q = np.concatenate([rng.uniform(-np.pi, np.pi, 1), rng.uniform(-2, 2, 2),
                            rng.uniform(DEFAULT_JOINT_LIMITS[:, 0], DEFAULT_JOINT_LIMITS[:, 1]), np.zeros(4)])
        spread = 0.2 if i % 2 else 0.01  # half the errors outside the 0.05 window, half inside
        xd = end_effector_pose(q) @ exp6(rng.uniform(-spread, spread, 6))
        xn = xd @ exp6(rng.uniform(-0.005, 0.005, 6))
        integral = rng.uniform(-0.005, 0.005, 6)
        ref = feedback_step(lw, q, xd, xn, integral)
        got = COMPILED.control_step(lw, q, xd, xn, integral)
        for a, b in ((got.integral, ref.integral), (got.v, ref.v), (got.controls, ref.controls)):
            assert np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b))) <= 1e-12
        branches.add(K.integrate_into(integral.copy(), ref.xerr, K.pack_law(lw)))
    assert branches == {"none": {0}, "conditional": {0, 1}, "clamp": {0, 2}}[method]


def test_a_closed_loop_run_with_an_integral_equals_the_numpy_backend_to_1e_10() -> None:
    # Kp = 1, Ki = 0.3 on the default task with its (clamped) integral, 600 ticks through both loops.
    cfg = SimConfig.from_file(shipped_config("default"))
    assert cfg.control.anti_windup == PRODUCT_ANTI_WINDUP
    plan = cfg.plan()
    lw = ControlLaw.from_config(cfg.control, cfg.plant)
    runs = []
    for backend in (COMPILED, servo.NumpyBackend()):
        run = servo.Run(plan.rows, lw, servo.PlantStep(plan.dt, cfg.plant.max_speed), np.array([1.0]),
                        np.array([0.3]), cfg.task.initial_robot_config())
        backend.run(run, 0, 600, np.zeros(1, dtype=bool))
        runs.append(run)
    a, b = runs
    assert np.any(b.integral != 0.0)
    assert np.max(np.abs(a.configs[:, :601] - b.configs[:, :601])) <= 1e-10
    assert np.max(np.abs(a.integral - b.integral)) <= 1e-12


# --- the defaults, and the textbook law kept -----------------------------------------------------------


def test_the_textbook_law_is_feedback_controls_default_and_the_products_is_configs() -> None:
    assert TEXTBOOK_ANTI_WINDUP == "none" and ControlLaw(kp=1.0, ki=1.0, dt=0.01).anti_windup == "none"
    assert ControlConfig().anti_windup == PRODUCT_ANTI_WINDUP == "clamp"
    xd = [[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.5], [0, 0, 0, 1]]
    xn = [[0, 0, 1, 0.6], [0, 1, 0, 0], [-1, 0, 0, 0.3], [0, 0, 0, 1]]
    q = [0, 0, 0, 0, 0, 0.2, -1.6, 0]
    # A large error with an integral gain: the textbook integrates all of it, the anti-windup methods do not.
    textbook = feedback_control(q, xd, xn, 1.0, 1.0, 0.01)
    np.testing.assert_allclose(textbook.integral, textbook.xerr * 0.01)
    assert np.max(np.abs(textbook.integral)) > 0.0015  # ‖X_err‖ ≈ 0.22: one tick adds up to 0.0017
    assert not feedback_control(q, xd, xn, 1.0, 1.0, 0.01, anti_windup="conditional").integral.any()
    clamped = feedback_control(q, xd, xn, 1.0, 1.0, 0.01, anti_windup="clamp", integral_limit=0.001)
    np.testing.assert_allclose(clamped.integral, np.clip(textbook.integral, -0.001, 0.001))
    assert np.max(np.abs(clamped.integral)) == 0.001


def test_the_overshoot_deliverable_keeps_the_textbook_integral() -> None:
    cfg = SimConfig.from_file(shipped_config("overshoot"))
    assert cfg.control.anti_windup == "none" and cfg.control.ki == 6.0
    assert "anti_windup: none" in shipped_config("overshoot").read_text()


def test_a_bad_method_is_refused_naming_the_choices() -> None:
    with pytest.raises(ConfigError, match="anti_windup"):
        SimConfig().override("control", anti_windup="backcalc")
    with pytest.raises(InputError, match="none, conditional, clamp"):
        ControlLaw(kp=1.0, ki=0.0, dt=0.01, anti_windup="backcalc")


# --- the coarse grid (issue 19 item 4) -------------------------------------------------------------------


def grid_rows(name: str, method: str | None = None) -> list[dict]:
    cfg = SimConfig.from_file(shipped_config(name))
    if method is not None:
        cfg = cfg.override("control", anti_windup=method)
    KP, KI = np.meshgrid(GRID_KP, GRID_KI)
    return sweep_rows(simulate_batch(cfg, KP.ravel(), KI.ravel()))


@pytest.mark.parametrize("name", ["default", "newtask"])
def test_every_pair_of_the_coarse_grid_places_the_cube_with_the_default_anti_windup(name: str) -> None:
    rows = grid_rows(name)
    failed = [(r["kp"], r["ki"], r["failure"]) for r in rows if not r["success"]]
    assert not failed, f"{name}: {len(failed)} of {len(rows)} pairs failed: {failed}"


def test_without_anti_windup_the_textbook_band_fails_on_the_default_task() -> None:
    # The band (Kp 1–1.5, Ki 0.1–0.4): the integral of the start error drags the gripper off the cube.
    rows = grid_rows("default", "none")
    failed = {(r["kp"], r["ki"]): r["failure"] for r in rows if not r["success"]}
    assert set(failed) == {(1.0, 0.2), (1.5, 0.2), (1.0, 0.4), (1.5, 0.4)}, failed
    assert failed[(1.0, 0.2)].startswith("grasp missed"), failed
