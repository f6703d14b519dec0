"""One servo path: every entry point (simulate, simulate_batch, the controller node, the plant node) steps
the robot through youbot_core.servo and the plant through PlantSession; the numpy fallback; the law.

The proof is twofold. Counting wrappers on the servo backend's functions and on
PlantSession.gripper_event, installed in this process, count what each entry point calls (the
whole graph runs in-process on a short task); the numpy reference steps, which only the fallback
backend may call, count zero. And an import scan: no entry point imports a reference step
itself.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from youbot_core import ControlConfig, SimConfig, servo, shipped_config, simulate
from youbot_core.batch import simulate_batch
from youbot_core.control import (
    PRODUCT_ANTI_WINDUP,
    PRODUCT_PINV_TOL,
    PRODUCT_POSTURE_GAIN,
    PRODUCT_WHEEL_WEIGHT,
    TEXTBOOK_ANTI_WINDUP,
    TEXTBOOK_PINV_TOL,
    TEXTBOOK_POSTURE_GAIN,
    TEXTBOOK_WHEEL_WEIGHT,
    ControlLaw,
    feedback_control,
)
from youbot_core.errors import InputError
from youbot_core.plant_session import PlantSession
from youbot_core.robot_plant import PlantConfig

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "ros2_ws" / "src"
ENTRY_MODULES = {
    "simulate": SRC / "youbot_core" / "youbot_core" / "simulate.py",
    "simulate_batch": SRC / "youbot_core" / "youbot_core" / "batch.py",
    "plant session": SRC / "youbot_core" / "youbot_core" / "plant_session.py",
    "plant_node": SRC / "youbot_sim" / "youbot_sim" / "plant_node.py",
    "controller_node": SRC / "youbot_control" / "youbot_control" / "controller_node.py",
}
#: The reference steps: what the servo's numpy backend calls, and nothing else may.
REFERENCE_STEPS = {"feedback_step", "feedback_control", "redundancy_solve", "next_state", "odometry_step"}


@pytest.fixture
def counted(monkeypatch) -> Counter:
    """Count calls of the backend's functions, PlantSession.gripper_event and the reference steps."""
    calls: Counter = Counter()
    backend = servo.backend()

    def wrap(name, fn):
        def counting(*args, **kwargs):
            calls[name] += 1
            return fn(*args, **kwargs)
        return counting

    for name in ("control_step", "next_state", "run"):
        monkeypatch.setattr(backend, name, wrap(name, getattr(backend, name)))
    monkeypatch.setattr(PlantSession, "gripper_event", wrap("gripper_event", PlantSession.gripper_event))
    monkeypatch.setattr(servo, "feedback_step", wrap("reference feedback_step", servo.feedback_step))
    monkeypatch.setattr(servo, "next_state_reference", wrap("reference next_state", servo.next_state_reference))
    return calls


def short_config(tmp_path: Path) -> Path:
    from tests.youbot_bringup.test_inprocess import short_task_config

    return short_task_config(tmp_path / "short.yaml")


def test_simulate_runs_the_servo_loop_and_the_plant_session(counted, tmp_path) -> None:
    cfg = SimConfig.from_file(short_config(tmp_path))
    result = simulate(cfg)
    n = len(result.plan.rows)
    events = int(np.count_nonzero(np.diff(result.plan.rows[:, 12]))) + 1  # the gripper edges and the last tick
    assert counted == Counter(run=events, gripper_event=events), counted
    assert result.summary()["success"]


def test_simulate_batch_runs_the_same_loop(counted, tmp_path) -> None:
    cfg = SimConfig.from_file(short_config(tmp_path))
    result = simulate_batch(cfg, [2.0, 5.0], [0.0, 1.0], max_ticks=120)
    assert counted["run"] >= 1 and counted["gripper_event"] == 2 * counted["run"]
    assert set(counted) == {"run", "gripper_event"}
    assert result.run.xerr.shape == (2, 120, 6)


def test_the_nodes_step_through_the_servo_and_the_session(counted, tmp_path) -> None:
    import rclpy  # noqa: F401 - tests.required checks it imports

    from youbot_bringup.graph import LOCKSTEP, NODES
    from youbot_core.cli_args import ExitCode
    from youbot_bringup.inprocess import run_graph
    from youbot_bringup.launcher import write_params

    config = short_config(tmp_path)
    robot = [n for n in NODES if n.name != "lift_node"]
    result_file = tmp_path / "result.json"
    params = write_params(config, tmp_path, k=None, mode=LOCKSTEP, result_file=result_file, nodes=robot,
                          recording=False)
    code = run_graph(params, None, robot, timeout_s=180.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert code == ExitCode.OK
    steps = len(SimConfig.from_file(config).plan().rows) - 1
    # The controller node: one control step per tick; the plant node: one NextState and one gripper
    # event per tick, through PlantSession.advance. No compiled loop, no reference step.
    assert counted == Counter(control_step=steps, next_state=steps, gripper_event=steps), counted
    node_result = json.loads(result_file.read_text(encoding="utf-8"))
    sim_result = simulate(SimConfig.from_file(config)).plant_result
    # The same session code gives both: equal keys, equal verdict (the graph equals the batch to 1e-9).
    assert set(node_result) - {"wall_time_s"} == set(sim_result)
    for key in ("ticks", "grasped", "placed", "success", "speed_saturations", "rejected_inputs"):
        assert node_result[key] == sim_result[key], key
    np.testing.assert_allclose(node_result["cube_final"], sim_result["cube_final"], atol=1e-9)


@pytest.mark.parametrize("name", sorted(ENTRY_MODULES))
def test_no_entry_point_imports_a_reference_step(name: str) -> None:
    tree = ast.parse(ENTRY_MODULES[name].read_text(encoding="utf-8"))
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            imported |= {alias.name for alias in node.names}
        elif isinstance(node, ast.Import):
            imported |= {alias.name for alias in node.names}
    assert imported & REFERENCE_STEPS == set()


def test_with_the_kernel_forced_to_numpy_the_run_is_the_same(tmp_path) -> None:
    # The fallback path end to end, in a fresh process: no warning (numpy was asked for), the same run.
    config = short_config(tmp_path)
    code = ("import json, sys; from youbot_core import SimConfig, servo, simulate; "
            f"r = simulate(SimConfig.from_file({str(config)!r})); "
            "json.dump({'backend': servo.backend().name, 'configs': r.configs.tolist()}, sys.stdout)")
    proc = subprocess.run([sys.executable, "-c", code], env={**os.environ, "YOUBOT_KERNEL": "numpy"},
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    out = json.loads(proc.stdout)
    assert out["backend"] == "numpy"
    compiled = simulate(SimConfig.from_file(config))
    assert servo.backend().name == "compiled"
    np.testing.assert_allclose(np.array(out["configs"]), compiled.configs, atol=1e-10, rtol=0)


def broken_numba(tmp_path: Path, error: str) -> dict:
    """An environment whose ``import numba`` raises ``error`` (as a missing or unusable numba would)."""
    shim = tmp_path / "shim" / "numba"
    shim.mkdir(parents=True)
    (shim / "__init__.py").write_text(f"raise {error}\n", encoding="utf-8")
    path = os.pathsep.join([str(tmp_path / "shim"), os.environ.get("PYTHONPATH", "")])
    return {**os.environ, "PYTHONPATH": path}


@pytest.mark.parametrize("error, shown", [
    ("ImportError('No module named numba (test)')", "ImportError: No module named numba (test)"),
    ("RuntimeError('cannot cache function: no locator available (test)')",
     "RuntimeError: cannot cache function: no locator available (test)"),
])
def test_a_kernel_that_cannot_load_falls_back_to_numpy_with_one_line(tmp_path, error: str, shown: str) -> None:
    env = broken_numba(tmp_path, error)
    proc = subprocess.run([sys.executable, "-m", "youbot_batch.cli_sim", "--quiet", "--out", str(tmp_path / "o")],
                          env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    warning = [line for line in proc.stderr.splitlines() if line.strip()]
    assert warning == [f"youbot_core: compiled kernel unavailable ({shown}); running the numpy reference (slower)"]
    summary = json.loads((tmp_path / "o" / "summary.json").read_text(encoding="utf-8"))
    expected = simulate(SimConfig.from_file(shipped_config("default"))).summary()
    assert summary["success"] and summary["steps"] == expected["steps"]
    assert summary["cube_goal_position_error_m"] == pytest.approx(expected["cube_goal_position_error_m"], abs=1e-9)


def test_kernel_compiled_required_and_unavailable_is_a_one_line_error(tmp_path) -> None:
    env = {**broken_numba(tmp_path, "ImportError('No module named numba (test)')"), "YOUBOT_KERNEL": "compiled"}
    proc = subprocess.run([sys.executable, "-m", "youbot_batch.cli_sim", "--quiet", "--out", str(tmp_path / "o")],
                          env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert proc.stderr.strip() == ("youbot-sim: error: YOUBOT_KERNEL=compiled, but the compiled kernel cannot load "
                                   "(ImportError: No module named numba (test))")


def test_an_unknown_kernel_choice_warns_and_uses_auto() -> None:
    code = "from youbot_core import servo; print(servo.backend().name)"
    proc = subprocess.run([sys.executable, "-c", code], env={**os.environ, "YOUBOT_KERNEL": "fast"},
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip() == "compiled"
    assert proc.stderr.strip() == "youbot_core: YOUBOT_KERNEL='fast' is not one of auto, compiled, numpy; using 'auto'"


# --- the law ----------------------------------------------------------------------------------------------


def test_control_law_from_config_carries_every_setting_of_both_groups() -> None:
    control = ControlConfig(kp=3.0, ki=0.5, k=2, pinv_tol=0.01, wheel_weight=12.0, posture_gain=1.5,
                            anti_windup="conditional", integral_window=0.03, integral_limit=0.07)
    plant = PlantConfig(max_arm_speed=3.0, max_wheel_speed=15.0)
    law = ControlLaw.from_config(control, plant)
    assert (law.anti_windup, law.integral_window, law.integral_limit) == ("conditional", 0.03, 0.07)
    np.testing.assert_array_equal(law.kp, 3.0 * np.eye(6))
    np.testing.assert_array_equal(law.ki, 0.5 * np.eye(6))
    assert law.dt == 0.005 and law.pinv_tol == 0.01 and law.wheel_weight == 12.0 and law.posture_gain == 1.5
    np.testing.assert_array_equal(law.joint_limits, control.joint_limits)
    np.testing.assert_array_equal(law.speed_limits, [15.0] * 4 + [3.0] * 5)  # J_e's column order
    off = ControlLaw.from_config(ControlConfig(joint_limit_avoidance=False), plant)
    assert off.joint_limits is None


def test_the_two_sets_of_defaults_are_defined_once_each() -> None:
    # ControlConfig (the product) reads PRODUCT_*; feedback_control's keywords (the textbook) TEXTBOOK_*.
    c = ControlConfig()
    assert (c.pinv_tol, c.wheel_weight, c.posture_gain) == (PRODUCT_PINV_TOL, PRODUCT_WHEEL_WEIGHT, PRODUCT_POSTURE_GAIN)
    kw = feedback_control.__kwdefaults__
    assert (kw["pinv_tol"], kw["wheel_weight"], kw["posture_gain"]) == (
        TEXTBOOK_PINV_TOL, TEXTBOOK_WHEEL_WEIGHT, TEXTBOOK_POSTURE_GAIN)
    assert (TEXTBOOK_PINV_TOL, TEXTBOOK_WHEEL_WEIGHT, TEXTBOOK_POSTURE_GAIN) == (1e-3, 1.0, 0.0)
    assert c.anti_windup == PRODUCT_ANTI_WINDUP and kw["anti_windup"] == TEXTBOOK_ANTI_WINDUP == "none"


@pytest.mark.parametrize("kwargs, message", [
    ({"kp": np.eye(5)}, "kp must be a scalar or a 6x6 matrix, got shape (5, 5)"),
    ({"dt": 0.0}, "dt must be > 0, got 0.0"),
    ({"pinv_tol": -1.0}, "pinv_tol must be > 0, got -1.0"),
    ({"posture_gain": float("nan")}, "posture_gain must be a finite number >= 0, got nan"),
    ({"speed_limits": [1.0] * 8}, "speed_limits must have 9 values, got 8"),
    ({"speed_limits": [0.0] * 9}, "speed_limits must be > 0 rad/s"),
    ({"joint_limits": [[1.0, 0.0]] * 5}, "joint_limits must be a finite 5x2 array"),
])
def test_a_bad_law_raises_input_error_naming_the_value(kwargs: dict, message: str) -> None:
    args = {"kp": 1.0, "ki": 0.0, "dt": 0.01, **kwargs}
    with pytest.raises(InputError) as info:
        ControlLaw(**args)
    assert message in str(info.value)
