"""youbot-capstone: the capstone submission pack, from the three shipped configurations.

  youbot-capstone --out DIR

writes ``DIR/best/`` (``default.yaml``), ``DIR/overshoot/`` (``overshoot.yaml``) and
``DIR/newTask/`` (``newtask.yaml``). Each folder is one ``youbot-sim`` run (the batch simulator,
no ROS) and holds ``README.txt`` (controller, gains, task, what the run shows, from the run's own
numbers), ``youbot_scene6.csv`` (13 columns for CoppeliaSim scene 6), ``xerr.csv`` (the X_err
data) and ``xerr.png`` (its plot), ``reference_scene8.csv``, ``summary.json``, ``params.yaml``, and ``log.txt``:
the exact ``youbot-sim`` command and everything it printed; ``physics/`` holds the run's physics check
(youbot-physics), whose verdict the folder's README states.
``DIR/README.txt`` says what is where.

Exit codes: 0 all three tasks placed the cube; 1 one did not (the pack is still written); 2 bad input.
"""

from __future__ import annotations

import contextlib
import io
import json
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from youbot_core.cli_args import USER_ERRORS, ArgumentParser, ExitCode, error_line
from youbot_core.errors import YoubotError
from youbot_core.metrics import SETTLE_THRESHOLD, overshoot_fraction
from youbot_core.progress import progress_bar
from youbot_core.sim_config import SimConfig, shipped_config

PROG = "youbot-capstone"


@dataclass(frozen=True)
class Submission:
    """One folder of the pack: its name, the shipped config it runs, and what it is meant to show."""

    folder: str
    config: str
    purpose: str


#: The capstone's three folders, in its order.
SUBMISSIONS = (
    Submission("best", "default", "a well-tuned feedforward + P controller: no overshoot, settled inside segment 1"),
    Submission("overshoot", "overshoot", "a less well tuned feedforward + PI controller: overshoot and ringing "
                                         "before the error settles; the cube is still placed"),
    Submission("newTask", "newtask", "the controller on a different task: another cube start and goal"),
)


def _fmt(values) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in values) + ")"


def run_sim(config: Path, out: Path) -> tuple[int, str, list[str]]:
    """youbot-sim on ``config`` into ``out``, in this process: (exit code, what it printed, its argv)."""
    from youbot_batch.cli_sim import main as youbot_sim

    argv = ["--config", str(config), "--out", str(out), "--quiet"]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
        code = youbot_sim(argv)
    return code, printed.getvalue(), ["youbot-sim", *argv]


def shows(summary: dict, xerr: np.ndarray, window: int) -> list[str]:
    """What a run shows, in sentences built from its numbers."""
    settle = summary["settling_time_s"]
    over = float(np.max(overshoot_fraction(xerr, window))) if len(xerr) else 0.0
    lines = [
        f"- X_err: largest norm {summary['xerr_max_norm']:.3g}, final norm {summary['xerr_final_norm']:.2e}.",
        ("- It never settles below |X_err| = {:g}.".format(SETTLE_THRESHOLD) if settle is None else
         f"- |X_err| stays below {SETTLE_THRESHOLD:g} from t = {settle:.2f} s"
         f"{' (inside segment 1)' if summary['settled_in_segment_1'] else ' (after segment 1)'}."),
        (f"- The error overshoots zero by up to {over * 100:.0f} % of its initial value in segment 1."
         if over > 0.01 else "- The error does not overshoot zero in segment 1 (less than 1 % of its initial value)."),
        f"- Cube {'grasped' if summary['grasped'] else 'NOT grasped'}, "
        f"{'placed' if summary['placed'] else 'NOT placed'}: {summary['cube_goal_position_error_m'] * 1000:.2f} mm "
        f"and {np.degrees(summary['cube_goal_yaw_error_rad']):.3f} deg from the goal.",
        f"- Joint-limit holds: {summary['joint_limit_hits']} ticks; speed saturations: {summary['speed_saturations']} ticks.",
    ]
    return lines


def folder_readme(sub: Submission, cfg: SimConfig, summary: dict, xerr: np.ndarray, command: list[str]) -> str:
    c, t = cfg.control, cfg.task
    window = round(summary["segment_starts_s"][1] / summary["dt_s"]) if len(summary["segment_starts_s"]) > 1 else None
    return "\n".join([
        f"{sub.folder}: {sub.purpose}.",
        "",
        "Controller",
        "- Feedforward + PI task-space control (Modern Robotics capstone, FeedbackControl):",
        "  V = [Ad_(X^-1 Xd)] Vd + Kp X_err + Ki * integral(X_err), (u, theta_dot) = J_e^+ V.",
        f"- Gains: Kp = {c.kp:g} 1/s, Ki = {c.ki:g} 1/s^2 (the same on all six error components).",
        f"- Servo rate {100 * c.k} Hz (k = {c.k}); joint-limit avoidance {'on' if c.joint_limit_avoidance else 'off'}; "
        f"wheel weight {c.wheel_weight:g}, posture gain {c.posture_gain:g}, pinv tolerance {c.pinv_tol:g} "
        "(the capstone's plain law is weight 1, posture 0).",
        f"- Speed limits: arm {cfg.plant.max_arm_speed:g} rad/s, wheels {cfg.plant.max_wheel_speed:g} rad/s.",
        "",
        "Task",
        f"- Cube start (x, y, yaw): {_fmt(t.cube_initial)} m, m, rad; goal: {_fmt(t.cube_goal)}.",
        f"- Robot start (phi, x, y, theta1..5): {_fmt(t.initial_config)}.",
        f"- Reference start T_se (r11..r33, px, py, pz): {_fmt(t.reference_initial)}.",
        f"- {summary['steps']} steps, {summary['duration_s']:.2f} s.",
        "",
        "What the run shows",
        *shows(summary, xerr, window),
        "",
        "Files",
        "- youbot_scene6.csv: the robot's trajectory for CoppeliaSim scene 6 (phi, x, y, J1..J5, W1..W4, gripper).",
        "- xerr.csv: X_err per step (t, wx, wy, wz, vx, vy, vz); xerr.png: its plot.",
        "- reference_scene8.csv: the end-effector reference (scene 8); summary.json: the numbers above.",
        "- log.txt: the command below and everything it printed.",
        "",
        f"Made by: {shlex.join(command)}",
        "",
    ])


def physics_check(folder: Path) -> tuple[dict, str]:
    """The physics check of a folder (youbot-physics, its files in ``folder/physics/``): (verdict, its line)."""
    from youbot_physics.hooks import check_run_dir

    return check_run_dir(folder, folder / "physics")


def physics_readme(verdict: dict, line: str) -> str:
    """The folder README's lines about its physics check."""
    return ("Physics check (youbot-physics: the run replayed in MuJoCo, the cube held by contact alone)\n"
            f"- {line.split(': ', 1)[1]}\n"
            "- physics/physics.json: the verdict and every parameter of the model; physics/physics.png: the cube's "
            "height, its slip in the gripper frame and the finger forces over time.\n")


def top_readme(rows: list[tuple[Submission, dict]]) -> str:
    lines = [
        "The capstone submission pack (Modern Robotics, mobile manipulation), written by youbot-capstone.",
        "",
        "Each folder is one run of the batch simulator (youbot-sim) on a configuration shipped with",
        "youbot_core (config/*.yaml): its README.txt explains the controller, the gains, the task and",
        "what the run shows; log.txt holds the exact command and its output. To play a run, load its",
        "youbot_scene6.csv in CoppeliaSim scene 6.",
        "",
    ]
    for sub, summary in rows:
        settle = summary["settling_time_s"]
        lines.append(f"{sub.folder + '/':11s} {sub.config}.yaml, {sub.purpose}.")
        physics = summary.get("_physics")
        shown = ("not run" if physics is None else "placed" if physics["success"] else "NOT placed")
        lines.append(f"{'':11s} This run: cube {'placed' if summary['placed'] else 'NOT placed'}, settling time "
                     f"{'never' if settle is None else f'{settle:.2f} s'}; in MuJoCo (physics/): {shown}.")
    return "\n".join(lines) + "\n"


def build_parser() -> ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, required=True, help="directory for best/, overshoot/ and newTask/")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    out: Path = args.out
    if out.exists() and not out.is_dir():
        print(f"{PROG}: error: --out {str(out)!r} exists and is not a directory", file=sys.stderr)
        return ExitCode.BAD_INPUT
    rows = []
    code = ExitCode.OK
    try:
        out.mkdir(parents=True, exist_ok=True)
        with progress_bar(len(SUBMISSIONS), PROG, "run") as bar:
            for sub in SUBMISSIONS:
                bar.set_description(f"{PROG}: {sub.folder}")
                folder = out / sub.folder
                config = shipped_config(sub.config)
                sim_code, printed, command = run_sim(config, folder)
                (folder / "log.txt").write_text(f"$ {shlex.join(command)}\n{printed}(exit code {sim_code})\n",
                                                encoding="utf-8")
                if sim_code == ExitCode.BAD_INPUT:
                    raise YoubotError(f"youbot-sim refused {config}: {printed.strip()}")
                summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
                xerr = np.loadtxt(folder / "xerr.csv", delimiter=",", skiprows=1, ndmin=2)[:, 1:]
                verdict, line = physics_check(folder)
                summary = {**summary, "_physics": verdict}
                (folder / "README.txt").write_text(
                    folder_readme(sub, SimConfig.from_file(config), summary, xerr, command) + "\n"
                    + physics_readme(verdict, line), encoding="utf-8")
                rows.append((sub, summary))
                code = max(code, ExitCode.OK if sim_code == 0 else ExitCode.FAILED)
                bar.update(1)
        (out / "README.txt").write_text(top_readme(rows), encoding="utf-8")
    except USER_ERRORS as exc:
        print(error_line(PROG, exc), file=sys.stderr)
        return ExitCode.BAD_INPUT
    for sub, summary in rows:
        physics = summary.get("_physics")
        print(f"{PROG}: {out / sub.folder}/: {'placed' if summary['placed'] else 'NOT placed'}, "
              f"settling time {summary['settling_time_s']} s; physics: "
              f"{'not run' if physics is None else 'placed' if physics['success'] else 'NOT placed'}")
    print(f"{PROG}: wrote {out}/README.txt")
    return code


if __name__ == "__main__":
    sys.exit(main())
