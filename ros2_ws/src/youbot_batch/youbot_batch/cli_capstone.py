"""youbot-capstone: the capstone submission pack, from the three shipped configurations.

  youbot-capstone --out DIR

writes ``DIR/best/`` (``default.yaml``), ``DIR/overshoot/`` (``overshoot.yaml``) and
``DIR/newTask/`` (``newtask.yaml``), with a copy of each of those shipped configurations in
``DIR/configs/``. Each folder is one ``youbot-sim`` run (the batch simulator, no ROS), run in ``DIR``
on ``configs/<name>.yaml``, so every path the pack names is relative to it. A folder holds
``README.txt`` (controller, gains, task, what the run shows, from the run's own numbers),
``youbot_scene6.csv`` (13 columns for CoppeliaSim scene 6), ``xerr.csv`` (the capstone's X_err file:
6 numbers a row) and ``xerr.png`` (its plot), ``xerr_ticks.csv`` (every servo tick's X_err with its
time), ``reference_scene8.csv``, ``summary.json``, ``params.yaml``, and ``log.txt``: the exact
``youbot-sim`` command and everything it printed; ``physics/`` holds the run's physics check
(youbot-physics), whose verdict the folder's README states. ``DIR/README.txt`` says what is where.

Exit codes: :data:`EXIT_CODES` (``--help`` lists them).
"""

from __future__ import annotations

import contextlib
import io
import json
import shlex
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from youbot_core.cli_args import USER_ERRORS, ArgumentParser, ExitCode, command, error_line, output_dir
from youbot_core.errors import YoubotError
from youbot_core.metrics import SETTLE_THRESHOLD, overshoot_fraction, settling_phrase
from youbot_core.outputs import XERR_TICKS, read_xerr_ticks
from youbot_core.progress import progress_bar
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.trajectory import ReachExcursion, reach_excursion

PROG = "youbot-capstone"
#: The pack's folder of the shipped configurations its runs take (relative to the pack).
CONFIGS = "configs"
EXIT_CODES = {ExitCode.OK: "all three tasks placed the cube",
              ExitCode.FAILED: "one did not (the pack is still written)"}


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


def run_sim(pack: Path, sub: Submission) -> tuple[int, str, list[str]]:
    """youbot-sim on the pack's copy of ``sub``'s config into ``pack/sub.folder``, in this process and in the
    pack's folder, so that its command and everything it prints name paths relative to the pack:
    (exit code, what it printed, its argv)."""
    from youbot_batch.cli_sim import main as youbot_sim

    argv = ["--config", f"{CONFIGS}/{sub.config}.yaml", "--out", sub.folder, "--quiet"]
    printed = io.StringIO()
    with contextlib.chdir(pack), contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
        code = youbot_sim(argv)
    return code, printed.getvalue(), ["youbot-sim", *argv]


#: What the integral of each anti-windup method does, for a README.
ANTI_WINDUP_SAYS = {
    "none": "the textbook integral of the capstone's FeedbackControl: ∫X_err dt charges with the whole start "
            "error, which is what makes a PI controller overshoot",
    "clamp": "the product's default: each component of ∫X_err dt is clipped to ±{limit:g} (rad·s, m·s), so "
             "the integral's share of the twist is at most Ki·{limit:g}",
    "conditional": "the integral is held while |X_err| > {window:g} and integrates only below it",
}


def anti_windup_line(control) -> str:
    """The README's line on the integral: which anti-windup the run uses, and what that does."""
    says = ANTI_WINDUP_SAYS[control.anti_windup].format(limit=control.integral_limit, window=control.integral_window)
    return f"- Integral: anti_windup: {control.anti_windup} ({says})."


def reach_lines(excursion: ReachExcursion | None, xerr: np.ndarray, dt: float) -> list[str]:
    """The README's lines on a reference that leaves the arm's reach (``trajectory.reach_excursion``), with the
    bump it leaves in X_err: the largest |X_err| from where the reference leaves the reach until 1 s after
    it is back."""
    if excursion is None:
        return []
    first, last = excursion.first_row, excursion.last_row
    window = xerr[first: min(len(xerr), last + round(1.0 / dt) + 1)]
    norms = np.linalg.norm(window, axis=1) if len(window) else np.zeros(1)
    peak = int(np.argmax(norms))
    return [
        f"- From t = {first * dt:.2f} s to {last * dt:.2f} s the reference leaves the arm's reach: "
        f"{excursion.rows_out} of {excursion.rows} rows (segment {', '.join(excursion.segments)}; the wrist "
        f"{excursion.extreme}, the arm reaches z in [{excursion.reach_m[0]:.3f}, {excursion.reach_m[1]:.3f}] m; "
        "youbot-sim's warning in log.txt says the same). The robot cannot follow it there and lags it: that is "
        f"the bump in xerr.png, |X_err| up to {norms[peak]:.3g} (about {norms[peak] * 100:.1f} cm) at "
        f"t = {(first + peak) * dt:.2f} s, gone once the reference is back within reach.",
    ]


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
        f"- Limited joints (an arm joint at its limit): {summary['limited_joint_ticks']} ticks; speed saturations: {summary['speed_saturations']} ticks.",
    ]
    return lines


def folder_readme(sub: Submission, cfg: SimConfig, summary: dict, xerr: np.ndarray, command: list[str]) -> str:
    """A folder's README.txt: controller, task, what the run shows (from ``summary`` and the per-tick ``xerr``),
    its files, and the command that made it (paths relative to the pack)."""
    c, t = cfg.control, cfg.task
    window = round(summary["segment_starts_s"][1] / summary["dt_s"]) if len(summary["segment_starts_s"]) > 1 else None
    return "\n".join([
        f"{sub.folder}: {sub.purpose}.",
        "",
        "Controller",
        "- Feedforward + PI task-space control (Modern Robotics capstone, FeedbackControl):",
        "  V = [Ad_(X^-1 Xd)] Vd + Kp X_err + Ki * integral(X_err), (u, theta_dot) = J_e^+ V.",
        f"- Gains: Kp = {c.kp:g} 1/s, Ki = {c.ki:g} 1/s^2 (the same on all six error components).",
        anti_windup_line(c),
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
        *reach_lines(reach_excursion(cfg.plan()), xerr, summary["dt_s"]),
        "",
        "Files (one row per 0.01 s in the capstone's files, whatever k)",
        "- youbot_scene6.csv: the robot's trajectory for CoppeliaSim scene 6 (phi, x, y, J1..J5, W1..W4, gripper).",
        "- xerr.csv: the X_err file, 6 numbers a row (wx, wy, wz in rad; vx, vy, vz in m) at t = 0, 0.01, ... s, no "
        "header: numpy.loadtxt(..., delimiter=',') or csvread reads it as it is; xerr.png: its plot.",
        "- xerr_ticks.csv: X_err at every servo tick with its time (header t,wx,wy,wz,vx,vy,vz).",
        "- reference_scene8.csv: the end-effector reference (scene 8); summary.json: the numbers above.",
        "- params.yaml: the parameters the run ran with; log.txt: the command below and everything it printed.",
        "",
        f"Made by: {shlex.join(command)}, in the pack's folder (the one holding {CONFIGS}/ and {sub.folder}/).",
        "",
    ])


def physics_check(pack: Path, folder: str) -> tuple[dict, str]:
    """The physics check of a folder (youbot-physics, its files in ``folder/physics/``), run in the pack's folder
    so that what it records names the folder relatively: (verdict, its line)."""
    from youbot_physics.hooks import check_run_dir

    with contextlib.chdir(pack):
        return check_run_dir(Path(folder), Path(folder) / "physics")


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
        f"{CONFIGS}/ holds the three configurations as shipped; every path in the pack is relative to this folder.",
        "",
    ]
    for sub, summary in rows:
        settle = summary["settling_time_s"]
        lines.append(f"{sub.folder + '/':11s} {sub.config}.yaml, {sub.purpose}.")
        physics = summary.get("_physics")
        shown = ("not run" if physics is None else "placed" if physics["success"] else "NOT placed")
        lines.append(f"{'':11s} This run: cube {'placed' if summary['placed'] else 'NOT placed'}, settling time "
                     f"{'never' if settle is None else f'{settle:.2f} s'}; in MuJoCo (physics/): {shown}.")
    lines += ["", "Made by: youbot-capstone, which ran each folder's youbot-sim command (its log.txt) here."]
    return "\n".join(lines) + "\n"


def build_parser() -> ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0], exit_codes=EXIT_CODES)
    p.add_argument("--out", type=Path, required=True, help="directory for best/, overshoot/ and newTask/")
    return p


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    out: Path = args.out
    try:
        output_dir(out)
    except USER_ERRORS as exc:
        print(error_line(PROG, exc), file=sys.stderr)
        return ExitCode.BAD_INPUT
    rows = []
    code = ExitCode.OK
    try:
        (out / CONFIGS).mkdir(parents=True, exist_ok=True)
        with progress_bar(len(SUBMISSIONS), PROG, "run") as bar:
            for sub in SUBMISSIONS:
                bar.set_description(f"{PROG}: {sub.folder}")
                folder = out / sub.folder
                config = out / CONFIGS / f"{sub.config}.yaml"
                shutil.copyfile(shipped_config(sub.config), config)
                sim_code, printed, command = run_sim(out, sub)
                (folder / "log.txt").write_text(f"$ {shlex.join(command)}\n{printed}(exit code {sim_code})\n",
                                                encoding="utf-8")
                if sim_code == ExitCode.BAD_INPUT:
                    raise YoubotError(f"youbot-sim refused {CONFIGS}/{config.name}: {printed.strip()}")
                summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
                _, xerr = read_xerr_ticks(folder / XERR_TICKS)
                verdict, line = physics_check(out, sub.folder)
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
              f"{settling_phrase(summary['settling_time_s'])}; physics: "
              f"{'not run' if physics is None else 'placed' if physics['success'] else 'NOT placed'}")
    print(f"{PROG}: wrote {out}/README.txt")
    return code


if __name__ == "__main__":
    sys.exit(main())
