"""The compiled kernel equals its numpy specification to 1e-12 on every branch.

The specification is the readable code: control.feedback_step (with se3.log6, control.pseudoinverse,
control.posture_scale, the joint-limit holds) and next_state.next_state (with mecanum's odometry).
Randomized steps cover the common branches; targeted inputs a few ulp either side of each
threshold cover the rest: θ ≈ 0 and θ ≈ π in log6, ω ≈ 0 in odometry, the singular-value cut-off,
the QR certificate, a held joint, a saturated speed and a posture scale-down.

Agreement is measured as max |kernel − reference| / max(1, max |reference|): absolute below 1,
relative for the large speeds of the capstone's published case (up to 1400 rad/s).
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import math
import subprocess
import sys

import numpy as np
import pytest
from numba.core.dispatcher import Dispatcher

from youbot_core import kernel as K
from youbot_core import servo
from youbot_core.control import ControlLaw, FeedbackResult, feedback_step, pseudoinverse, to_column_order
from youbot_core.mecanum import SMALL_ROTATION, f6_matrix, f_matrix
from youbot_core.model import DEFAULT_JOINT_LIMITS, HAND, T_B0, end_effector_pose
from youbot_core.next_state import SATURATION_RTOL, next_state
from youbot_core.se3 import NEAR_PI, SMALL_ANGLE, exp6, log6, rp_to_trans

EPS = np.finfo(float).eps
TOL = 1e-12
MAX_SPEED = np.array([4.0] * 5 + [20.0] * 4)
COLUMNS = to_column_order(MAX_SPEED)
TEXTBOOK = ControlLaw(kp=2.0, ki=0.5, dt=0.01)
PRODUCT = ControlLaw(kp=2.0, ki=0.5, dt=0.01, joint_limits=DEFAULT_JOINT_LIMITS, pinv_tol=5e-3, wheel_weight=30.0,
                     posture_gain=3.0, speed_limits=COLUMNS)
#: A posture gain far beyond the product's: the null-space motion is scaled down on most steps.
STRONG_POSTURE = ControlLaw(kp=4.0, ki=1.0, dt=0.01, joint_limits=DEFAULT_JOINT_LIMITS, pinv_tol=5e-3,
                            wheel_weight=30.0, posture_gain=60.0, speed_limits=COLUMNS)
#: The product's law with the whole command scaled within the limits (control.speed_limiting "scale").
SCALED = ControlLaw(kp=2.0, ki=0.5, dt=0.01, joint_limits=DEFAULT_JOINT_LIMITS, pinv_tol=5e-3, wheel_weight=30.0,
                    posture_gain=3.0, speed_limits=COLUMNS, speed_limiting="scale")
COMPILED = servo.CompiledBackend(K)


def gap(a, b) -> float:
    """max |a − b| / max(1, max |b|)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def step_gap(law: ControlLaw, q, xd, xn, integral) -> tuple[float, FeedbackResult, FeedbackResult]:
    ref = feedback_step(law, q, xd, xn, integral)
    got = COMPILED.control_step(law, q, xd, xn, integral)
    assert got.limited_joints == ref.limited_joints
    assert got.dropped == ref.dropped
    worst = max(gap(got.controls, ref.controls), gap(got.xerr, ref.xerr), gap(got.vd, ref.vd), gap(got.v, ref.v),
                gap(got.je, ref.je), gap(got.integral, ref.integral), abs(got.posture_scale - ref.posture_scale),
                abs(got.speed_scale - ref.speed_scale))
    return worst, got, ref


def test_this_machine_runs_the_compiled_kernel() -> None:
    # numba and SciPy are pinned dependencies: the numpy fallback here would be a broken set-up.
    assert servo.backend().name == "compiled", servo.backend().reason


def test_this_process_loaded_the_kernel_from_the_cache_make_setup_filled() -> None:
    # A compile here would cost every test process a minute: make setup compiles once per machine.
    report = K.cache_report()
    assert sum(report["cache_misses"].values()) == 0, (
        f"the kernel was compiled in this test process, not loaded from {report['cache_dir']}: "
        "run `make setup` (python -m youbot_core.warm) after changing youbot_core/kernel.py")


# --- the packed vectors: declared once, checked at import ---------------------------------------------


def test_each_layouts_offsets_follow_its_declaration_with_no_gap_or_overlap() -> None:
    for layout, length, vector_len in ((K.ROBOT_LAYOUT, K.ROBOT_LEN, len(K.ROBOT)), (K.LAW_LAYOUT, K.LAW_LEN, None),
                                       (K.PLANT_LAYOUT, K.PLANT_LEN, None)):
        ends = np.cumsum([0] + [f.size for f in layout.fields])
        assert [f.offset for f in layout.fields] == ends[:-1].tolist()
        assert length == ends[-1] == (vector_len or length)
        for f in layout.fields:  # the constant the compiled code reads is the field's offset
            assert getattr(K, layout.prefix + f.name.upper()) == f.offset


@pytest.mark.parametrize("law", [TEXTBOOK, PRODUCT, SCALED], ids=["textbook", "product", "speed_scaled"])
def test_the_law_vector_holds_each_setting_of_the_law_where_the_kernel_reads_it(law: ControlLaw) -> None:
    packed = K.pack_law(law)
    assert packed.shape == (K.LAW_LEN,)
    for name in ("dt", "pinv_tol", "wheel_weight", "posture_gain", "integral_window", "integral_limit"):
        assert packed[getattr(K, "L_" + name.upper())] == getattr(law, name)
    has_limits, has_speed_limits = law.joint_limits is not None, law.speed_limits is not None
    assert packed[K.L_HAS_LIMITS] == has_limits and packed[K.L_HAS_SPEED_LIMITS] == has_speed_limits
    limits = packed[K.L_LIMITS : K.L_LIMITS + 10].reshape(5, 2)  # (lower, upper) per joint
    np.testing.assert_array_equal(limits, law.joint_limits if has_limits else np.zeros((5, 2)))
    np.testing.assert_array_equal(packed[K.L_SPEED_LIMITS : K.L_SPEED_LIMITS + 9],
                                  law.speed_limits if has_speed_limits else np.zeros(9))
    np.testing.assert_array_equal(packed[K.L_F6 : K.L_F6 + 24].reshape(6, 4), f6_matrix(law.geom))
    assert packed[K.L_ANTI_WINDUP] == {"none": 0.0, "conditional": 1.0, "clamp": 2.0}[law.anti_windup]
    assert packed[K.L_SPEED_SCALING] == (law.speed_limiting == "scale")


def test_the_plant_and_robot_vectors_hold_the_constants_of_the_modules_that_define_them() -> None:
    plant = K.pack_plant(servo.PlantStep(0.01, MAX_SPEED))
    assert plant[K.P_DT] == 0.01 and plant[K.P_SATURATION_RTOL] == SATURATION_RTOL
    assert plant[K.P_SMALL_ROTATION] == SMALL_ROTATION
    np.testing.assert_array_equal(plant[K.P_MAX_SPEED : K.P_MAX_SPEED + 9], MAX_SPEED)
    np.testing.assert_array_equal(plant[K.P_F : K.P_F + 12].reshape(3, 4), f_matrix())
    robot = K.ROBOT_LAYOUT.unpack(K.ROBOT)
    np.testing.assert_array_equal(robot["t_b0"].reshape(4, 4), T_B0)
    assert robot["small_angle"] == SMALL_ANGLE and robot["near_pi"] == NEAR_PI and robot["hand"] == HAND


def test_the_kernel_takes_the_saturation_tolerance_from_the_plant_vector() -> None:
    # 4 ulp past a limit: within SATURATION_RTOL, so not counted; with the vector's tolerance set to 0 it is.
    q = np.zeros(12)
    controls = np.zeros(9)
    controls[5] = MAX_SPEED[5] + 4 * np.spacing(MAX_SPEED[5])
    plant = K.pack_plant(servo.PlantStep(0.01, MAX_SPEED))
    out = np.empty(12)
    assert not K.next_state_step(q, controls, plant, out)
    plant[K.P_SATURATION_RTOL] = 0.0
    assert K.next_state_step(q, controls, plant, out)


@dataclasses.dataclass(frozen=True, eq=False)
class LawWithANewSetting(ControlLaw):
    deadband: float = 0.0


NEW_SETTING_MESSAGE = (
    "kernel: LawWithANewSetting.deadband is neither packed in the law layout nor declared to travel separately: "
    "add a field for it to law's declaration in youbot_core/kernel.py (and read it in the compiled code), or name "
    "it in seal(separate=...)")


def test_a_law_setting_the_kernel_does_not_pack_is_refused_with_a_message_naming_it() -> None:
    with pytest.raises(K.LayoutError) as caught:
        K.LAW_LAYOUT.check_packs(LawWithANewSetting)
    assert str(caught.value) == NEW_SETTING_MESSAGE
    K.LAW_LAYOUT.check_packs(ControlLaw)  # the shipped law: every field packed, or a gain


def test_importing_the_kernel_fails_when_control_law_has_a_setting_the_kernel_does_not_pack() -> None:
    # A fresh interpreter, as a developer who added a field to ControlLaw would meet it: the import fails
    # (before anything compiles) with the one-line message, instead of the kernel ignoring the setting.
    script = (
        "import dataclasses\n"
        "import youbot_core.control as control\n"
        "@dataclasses.dataclass(frozen=True, eq=False)\n"
        "class LawWithANewSetting(control.ControlLaw):\n"
        "    deadband: float = 0.0\n"
        "control.ControlLaw = LawWithANewSetting\n"
        "import youbot_core.kernel\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert proc.stderr.strip().splitlines()[-1] == f"youbot_core.kernel.LayoutError: {NEW_SETTING_MESSAGE}"


def test_a_plant_step_field_the_kernel_does_not_pack_is_refused() -> None:
    @dataclasses.dataclass(frozen=True)
    class PlantWithFriction(servo.PlantStep):
        friction: float = 0.0

    with pytest.raises(K.LayoutError, match=r"PlantWithFriction\.friction is neither packed in the plant layout"):
        K.PLANT_LAYOUT.check_packs(PlantWithFriction)
    K.PLANT_LAYOUT.check_packs(servo.PlantStep)


def test_the_compiled_code_reads_no_name_imported_from_another_module() -> None:
    # numba freezes globals at compile time and its cache is keyed on kernel.py's bytes alone: a constant
    # read from another module would go stale in the cache when that module changes. Only numpy's, math's
    # and numba's functions may be named; every constant arrives in the robot, law or plant vector.
    tree = ast.parse(inspect.getsource(K))
    imported = {(alias.asname or alias.name).split(".")[0] for node in tree.body
                if isinstance(node, (ast.Import, ast.ImportFrom)) for alias in node.names}
    allowed = {"np", "math", "prange"}

    def names(code) -> set[str]:
        inner = [c for c in code.co_consts if inspect.iscode(c)]
        return set(code.co_names).union(*(names(c) for c in inner))

    jitted = {name: fn for name, fn in vars(K).items() if isinstance(fn, Dispatcher)}
    assert {"control_step", "_control", "_next_state", "run_parallel"} <= set(jitted)
    for name, fn in jitted.items():
        assert names(fn.py_func.__code__) & imported <= allowed, name


def test_a_wrong_dtype_or_layout_raises_type_error_at_the_call_instead_of_compiling() -> None:
    law, setup = K.pack_law(PRODUCT), (PRODUCT.kp, PRODUCT.ki, K.pack_law(PRODUCT), K.ROBOT)
    out = (np.empty(9), np.empty(6), np.empty(6), np.empty(6), np.empty((6, 9)))
    q, ref = np.zeros(12), (np.eye(4), np.eye(4))
    K.control_step(q, np.zeros(6), ref, setup, out)  # the declared types: runs
    for bad_setup in ((PRODUCT.kp, PRODUCT.ki, law.astype(np.float32), K.ROBOT),  # float32 law vector
                      (np.asfortranarray(PRODUCT.kp), PRODUCT.ki, law, K.ROBOT)):  # a Fortran-order gain
        with pytest.raises(TypeError, match="No matching definition"):
            K.control_step(q, np.zeros(6), ref, bad_setup, out)
    assert all(len(fn.signatures) == 1 for fn in K.ENTRY_POINTS.values())  # nothing compiled on the way


# --- randomized steps ----------------------------------------------------------------------------------


def random_step(rng: np.random.Generator, spread: float):
    """A configuration within the joint limits, a reference near its end-effector, a small integral."""
    lo, hi = DEFAULT_JOINT_LIMITS[:, 0], DEFAULT_JOINT_LIMITS[:, 1]
    q = np.concatenate([rng.uniform(-np.pi, np.pi, 1), rng.uniform(-2, 2, 2), rng.uniform(lo, hi), np.zeros(4)])
    if rng.uniform() < 0.3:  # a joint on one of its limits: the step often pushes it out, and it is held
        j = rng.integers(5)
        q[3 + j] = DEFAULT_JOINT_LIMITS[j, rng.integers(2)]
    xd = end_effector_pose(q) @ exp6(rng.uniform(-spread, spread, 6))
    xn = xd @ exp6(rng.uniform(-0.005, 0.005, 6))
    return q, xd, xn, rng.uniform(-0.05, 0.05, 6)


@pytest.mark.parametrize("law", [TEXTBOOK, PRODUCT, STRONG_POSTURE, SCALED],
                         ids=["textbook", "product", "strong_posture", "speed_scaled"])
def test_random_steps_equal_the_reference_to_1e_12(law: ControlLaw) -> None:
    rng = np.random.default_rng(2024)
    worst, held, scaled, speed_scaled = 0.0, 0, 0, 0
    for i in range(400):
        w, got, _ = step_gap(law, *random_step(rng, 0.6 if i % 2 else 0.05))
        worst = max(worst, w)
        held += bool(got.limited_joints)
        scaled += got.posture_scale < 1.0
        speed_scaled += got.speed_scale < 1.0
        if law is SCALED:  # never above a limit, so the plant never clips
            assert np.all(np.abs(got.controls) <= MAX_SPEED)
    assert worst <= TOL
    if law.joint_limits is not None:
        assert held > 20  # the hold rounds ran, and were compared
    if law is STRONG_POSTURE:
        assert scaled > 20
    if law is SCALED:
        assert speed_scaled > 20  # the large references ask for more than the limits allow
    else:
        assert speed_scaled == 0


def test_the_published_capstone_case_equals_the_reference() -> None:
    config = np.array([0, 0, 0, 0, 0, 0.2, -1.6, 0], dtype=float)
    xd = np.array([[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.5], [0, 0, 0, 1]], dtype=float)
    xn = np.array([[0, 0, 1, 0.6], [0, 1, 0, 0], [-1, 0, 0, 0.3], [0, 0, 0, 1]], dtype=float)
    law = ControlLaw(kp=np.eye(6), ki=0.0, dt=0.01)
    worst, got, _ = step_gap(law, config, xd, xn, np.zeros(6))
    assert worst <= TOL
    np.testing.assert_allclose(got.controls, [0, -654.3, 1400.9, -746.8, 0, 157.5, 157.5, 157.5, 157.5], atol=0.05)


# --- log6: θ ≈ 0, θ ≈ π, and either side of each threshold ------------------------------------------------


def rotation(axis, theta: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    W = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(theta) * W + (1 - math.cos(theta)) * (W @ W)


def kernel_log6(T: np.ndarray) -> tuple[np.ndarray, int]:
    out = np.empty(6)
    branch = K.log6_into(np.ascontiguousarray(T), K.ROBOT, out)
    return out, branch


def theta_of(R: np.ndarray) -> float:
    """θ exactly as se3.log3 computes it (the value its branch tests compare)."""
    vee = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2.0
    return math.atan2(float(np.linalg.norm(vee)), (float(np.trace(R)) - 1.0) / 2.0)


def rot_x_or_z(axis: str, theta: float) -> np.ndarray:
    """A rotation about x or z built from cos θ and sin θ alone: its computed θ is as exact as they are."""
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return R if axis == "z" else R[[2, 0, 1]][:, [2, 0, 1]]


def near_threshold(axis: str, around: float, inside, side: int) -> np.ndarray:
    """A rotation whose computed θ lies 1 to 8 ulp from a threshold, inside (side −1) or outside (+1) it."""
    ulp = math.ulp(around)
    for j in sorted(range(-400, 401), key=abs):
        R = rot_x_or_z(axis, around + j * ulp)
        theta = theta_of(R)
        gap_ulp = abs(theta - around) / ulp
        if 1 <= gap_ulp <= 8 and inside(theta) == (side < 0):
            return R
    raise AssertionError("no rotation found near the threshold")  # the search grid is too coarse


@pytest.mark.parametrize("axis", ["z", "x"])
@pytest.mark.parametrize("side", [-1, +1])
def test_log6_a_few_ulp_either_side_of_the_small_angle_threshold(axis: str, side: int) -> None:
    R = near_threshold(axis, SMALL_ANGLE, lambda th: th < SMALL_ANGLE, side)
    T = rp_to_trans(R, np.array([0.4, -1.2, 0.7]))
    got, taken = kernel_log6(T)
    assert taken == (1 if side < 0 else 0)  # the branch the reference takes on the same θ
    assert gap(got, log6(T)) <= TOL


@pytest.mark.parametrize("axis", ["z", "x"])
@pytest.mark.parametrize("side", [-1, +1])
def test_log6_a_few_ulp_either_side_of_the_near_pi_threshold(axis: str, side: int) -> None:
    R = near_threshold(axis, math.pi - NEAR_PI, lambda th: math.pi - th < NEAR_PI, side)
    T = rp_to_trans(R, np.array([0.4, -1.2, 0.7]))
    got, taken = kernel_log6(T)
    assert taken == (2 if side < 0 else 0)
    assert gap(got, log6(T)) <= TOL


@pytest.mark.parametrize(("theta", "branch"), [
    (0.0, 1), (1e-9, 1), (0.4, 0), (2.5, 0), (math.pi - 1e-6, 2), (math.pi - 1e-12, 2), (math.pi, 2)])
@pytest.mark.parametrize("axis", [(0.3, -0.5, 0.8), (0.0, 0.0, 1.0), (1.0, 1e-9, 0.0), (-0.2, 0.9, -0.4)])
def test_log6_equals_se3_log6_on_each_branch(theta: float, branch: int, axis) -> None:
    T = rp_to_trans(rotation(axis, theta), np.array([0.4, -1.2, 0.7]))
    got, taken = kernel_log6(T)
    assert taken == branch
    assert gap(got, log6(T)) <= TOL


# --- the solve: the singular-value cut-off, the QR certificate -------------------------------------------


def least_norm(js: np.ndarray, tol: float, v: np.ndarray, z0: np.ndarray):
    x, proj = np.empty(9), np.empty(9)
    dropped, certified = K.least_norm_into(np.ascontiguousarray(js), tol, (v, z0), (x, proj))
    return x, proj, dropped, certified


def wide(rng: np.random.Generator, singular_values) -> np.ndarray:
    U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    V, _ = np.linalg.qr(rng.normal(size=(9, 6)))
    return U @ np.diag(singular_values) @ V.T


@pytest.mark.parametrize("side", [-1, +1])
def test_a_singular_value_a_few_ulp_either_side_of_the_cutoff_is_dropped_exactly_as_pinv_drops_it(side: int) -> None:
    rng = np.random.default_rng(5)
    js = wide(rng, [3.0, 2.0, 1.5, 1.0, 0.7, 0.004])
    s = np.linalg.svd(js, compute_uv=False)
    tol = (s[5] / s[0]) * (1 - side * 4 * EPS)  # side +1: σ_6 a few ulp above tol·σ_max (kept); −1: below
    v, z0 = rng.normal(size=6), rng.normal(size=9)
    x, proj, dropped, certified = least_norm(js, tol, v, z0)
    P, ref_dropped = pseudoinverse(js, tol)
    assert not certified  # κ is far above CERTIFY/tol: the SVD decides
    assert dropped == ref_dropped == (1 if side < 0 else 0)
    assert gap(x, P @ v) <= TOL and gap(proj, P @ (js @ z0)) <= TOL


def test_a_rank_deficient_matrix_takes_the_svd_and_drops_what_pinv_drops() -> None:
    rng = np.random.default_rng(6)
    js = rng.normal(size=(6, 9))
    js[:, 4:9] = 0.0  # five held joints: rank 4
    v, z0 = rng.normal(size=6), rng.normal(size=9)
    x, proj, dropped, certified = least_norm(js, 1e-3, v, z0)
    P, ref_dropped = pseudoinverse(js, 1e-3)
    assert not certified and dropped == ref_dropped == 2
    assert gap(x, P @ v) <= TOL and gap(proj, P @ (js @ z0)) <= TOL


@pytest.mark.parametrize("side", [-1, +1])
def test_either_side_of_the_qr_certificate_both_branches_equal_pinv(side: int) -> None:
    rng = np.random.default_rng(7)
    js = wide(rng, [2.0, 1.8, 1.2, 1.0, 0.5, 0.1])
    R = np.linalg.qr(js.T, mode="r")
    kappa = np.linalg.norm(R) * np.linalg.norm(np.linalg.inv(R))
    tol = K.CERTIFY / kappa * (1 + side * 64 * EPS)  # side −1: κ_F just inside CERTIFY/tol (QR), +1: outside
    v, z0 = rng.normal(size=6), rng.normal(size=9)
    x, proj, dropped, certified = least_norm(js, tol, v, z0)
    assert certified == (side < 0) and dropped == 0
    P, _ = pseudoinverse(js, tol)
    assert gap(x, P @ v) <= TOL and gap(proj, P @ (js @ z0)) <= TOL


def test_a_dropped_singular_value_in_a_control_step_equals_the_reference() -> None:
    # The arm straight up (θ3 = θ4 = 0 is outside the limits): a stretched, singular arm, with holds.
    q = np.array([0.2, 0.1, -0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0])
    xd = end_effector_pose(q) @ exp6(np.array([0.0, 0.2, 0.0, 0.05, 0.0, -0.08]))
    law = ControlLaw(kp=2.0, ki=0.0, dt=0.01, joint_limits=DEFAULT_JOINT_LIMITS, pinv_tol=0.02, wheel_weight=30.0,
                     posture_gain=3.0, speed_limits=COLUMNS)
    worst, got, ref = step_gap(law, q, xd, xd, np.zeros(6))
    assert ref.dropped >= 1
    assert worst <= TOL


# --- holds, saturation, posture scale-down ---------------------------------------------------------------


def test_a_held_joint_stays_exactly_put_in_both() -> None:
    # The capstone's published case with joint 2 limited to ±1 rad: its column is zeroed, its speed 0.
    config = np.array([0, 0, 0, 0, 0, 0.2, -1.6, 0], dtype=float)
    xd = np.array([[0, 0, 1, 0.5], [0, 1, 0, 0], [-1, 0, 0, 0.5], [0, 0, 0, 1]], dtype=float)
    xn = np.array([[0, 0, 1, 0.6], [0, 1, 0, 0], [-1, 0, 0, 0.3], [0, 0, 0, 1]], dtype=float)
    limits = np.array([[-100.0, 100.0]] * 5)
    limits[1] = [-1.0, 1.0]
    law = ControlLaw(kp=1.0, ki=0.0, dt=0.01, joint_limits=limits)
    worst, got, ref = step_gap(law, config, xd, xn, np.zeros(6))
    assert 1 in got.limited_joints and got.controls[1] == ref.controls[1] == 0.0
    assert worst <= TOL


def test_a_posture_scale_down_equals_the_reference() -> None:
    q = np.array([0.3, -0.3, 0.2, 0.1, -0.2, -0.6, -1.4, 0.2, 0, 0, 0, 0])
    xd = end_effector_pose(q) @ exp6(np.array([0.05, -0.02, 0.03, 0.01, 0.02, -0.03]))
    law = ControlLaw(kp=2.0, ki=0.0, dt=0.01, joint_limits=np.array([[-10.0, 10.0]] * 5), wheel_weight=30.0,
                     posture_gain=300.0, speed_limits=COLUMNS)
    worst, got, ref = step_gap(law, q, xd, xd, np.zeros(6))
    assert 0.0 < ref.posture_scale < 1.0
    assert worst <= TOL
    assert np.max(np.abs(got.controls) - MAX_SPEED) <= 1e-12  # scaled to the limit, not past it


def kernel_next_state(q, controls):
    out, saturated = COMPILED.next_state(q, controls, servo.PlantStep(0.01, MAX_SPEED))
    return out, saturated


def test_a_saturated_speed_is_clipped_and_reported_as_the_reference_does() -> None:
    q = np.array([0.4, 1.0, -2.0, 0.1, -0.2, -0.6, -1.4, 0.2, 1.0, 2.0, 3.0, 4.0])
    controls = np.array([9.0, -0.5, 0.3, 0.0, -7.0, 25.0, -3.0, 40.0, 1.0])
    got, saturated = kernel_next_state(q, controls)
    assert saturated and gap(got, next_state(q, controls, 0.01, MAX_SPEED)) <= TOL
    got, saturated = kernel_next_state(q, np.clip(controls, -MAX_SPEED, MAX_SPEED))
    assert not saturated  # at the limit is not past it


@pytest.mark.parametrize(("excess", "counted"), [(4.0, False), (1e3, False), (1e6, True)], ids=["ulps", "1e3ulps", "1e6ulps"])
@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_a_speed_past_its_limit_by_round_off_is_clipped_but_not_counted_saturated(excess, counted, backend) -> None:
    """The law's posture scale lands a speed on its limit; the graph's Twist round trip moves it a few
    ulps: that is not a saturation (next_state.SATURATION_RTOL = 1e-12, about 4500 ulps), either way."""
    q = np.array([0.4, 1.0, -2.0, 0.1, -0.2, -0.6, -1.4, 0.2, 1.0, 2.0, 3.0, 4.0])
    limits = servo.PlantStep(0.01, MAX_SPEED).max_speed * np.ones(9)
    controls = np.zeros(9)
    controls[5] = limits[5] + excess * np.spacing(limits[5])  # a wheel: 20 rad/s plus `excess` ulps
    controls[1] = -limits[1] - excess * np.spacing(limits[1])  # an arm joint, negative side
    impl = COMPILED if backend == "compiled" else servo.NumpyBackend()
    got, saturated = impl.next_state(q, controls, servo.PlantStep(0.01, MAX_SPEED))
    assert saturated is counted
    assert gap(got, next_state(q, np.clip(controls, -limits, limits), 0.01, MAX_SPEED)) <= TOL  # the clip is exact


@pytest.mark.parametrize("side", [-1, +1])
def test_odometry_a_few_ulp_either_side_of_the_small_rotation_threshold(side: int) -> None:
    # Wheel increments c·(−1, 1, 1, −1) turn the chassis by ω = 4c·F[0, 1] in place; pick c so that the
    # reference's computed ω lies 1 to 8 ulp inside (−1) or outside (+1) |ω| < SMALL_ROTATION.
    F = f_matrix()
    c0 = SMALL_ROTATION / (4 * F[0, 1])
    ulp = math.ulp(SMALL_ROTATION)
    for j in sorted(range(-64, 65), key=abs):
        dw = (c0 + j * math.ulp(c0)) * np.array([-1.0, 1.0, 1.0, -1.0])
        w = float((F @ dw)[0])
        if 1 <= abs(w - SMALL_ROTATION) / ulp <= 8 and (w < SMALL_ROTATION) == (side < 0):
            break
    else:
        raise AssertionError("no increment found near the threshold")
    q = np.array([0.7, 1.0, -2.0, 0.1, -0.2, -0.6, -1.4, 0.2, 0, 0, 0, 0])
    controls = np.concatenate([np.zeros(5), dw / 0.01])
    got, _ = kernel_next_state(q, controls)
    assert gap(got, next_state(q, controls, 0.01, MAX_SPEED)) <= TOL


@pytest.mark.parametrize("factor", [0.0, 0.5, 2.0, 1e6])
def test_odometry_with_a_sideways_slide_equals_the_reference_on_both_branches(factor: float) -> None:
    F = f_matrix()
    c = factor * SMALL_ROTATION / (4 * F[0, 1])
    dw = c * np.array([-1.0, 1.0, 1.0, -1.0]) + np.array([0.1, -0.1, 0.1, -0.1]) + 0.05  # spin, slide, drive
    q = np.array([0.7, 1.0, -2.0, 0.1, -0.2, -0.6, -1.4, 0.2, 0, 0, 0, 0])
    controls = np.concatenate([np.zeros(5), dw / 0.01])
    got, _ = kernel_next_state(q, controls)
    assert gap(got, next_state(q, controls, 0.01, MAX_SPEED)) <= TOL


# --- whole runs -------------------------------------------------------------------------------------------


def test_a_default_task_run_equals_the_numpy_backend_to_1e_10() -> None:
    # Every step of the shipped default task (2120 ticks) through both backends' loops.
    from youbot_core import SimConfig, shipped_config

    cfg = SimConfig.from_file(shipped_config("default"))
    plan = cfg.plan()
    law = ControlLaw.from_config(cfg.control, cfg.plant)
    plant = servo.PlantStep(plan.dt, cfg.plant.max_speed)
    start = cfg.task.initial_robot_config()
    runs = []
    for backend in (COMPILED, servo.NumpyBackend()):
        run = servo.Run(plan.rows, law, plant, np.array([cfg.control.kp]), np.array([cfg.control.ki]), start)
        backend.run(run, 0, len(plan.rows) - 1, np.zeros(1, dtype=bool))
        runs.append(run)
    a, b = runs
    assert b.limited.any() and not b.saturated.any()
    np.testing.assert_array_equal(a.limited, b.limited)
    np.testing.assert_array_equal(a.dropped, b.dropped)
    assert np.max(np.abs(a.configs - b.configs)) <= 1e-10
    assert np.max(np.abs(a.xerr - b.xerr)) <= 1e-10
