"""youbot-physics: replay a recorded run in MuJoCo and check the grasp, the carry, the place and collisions.

  youbot-physics RUN_DIR [--out DIR] [--frames]

RUN_DIR: a run directory of youbot-sim, a youbot-capstone folder (youbot_scene6.csv and params.yaml), a
youbot-launch run directory (its bag/), or a bag (rosbag2 directory or .mcap). Writes physics.json,
physics.png and physics_model.xml (the MuJoCo model it ran) to DIR (default: RUN_DIR/physics/), and with
--frames physics.gif. Prints one verdict line.

Exit codes: :data:`EXIT_CODES` (``--help`` lists them).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Sequence

from youbot_core.cli_args import USER_ERRORS, ArgumentParser, ExitCode, command, error_line, output_dir
from youbot_core.errors import YoubotError

PROG = "youbot-physics"
EXIT_CODES = {ExitCode.OK: "the cube is placed and nothing collided that must not",
              ExitCode.FAILED: "it is not, or something did"}


def build_parser() -> ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0], exit_codes=EXIT_CODES)
    p.add_argument("run", type=Path, help="run directory (youbot-sim, youbot-launch, youbot-capstone) or a bag")
    p.add_argument("--out", type=Path, default=None, help="output directory (default: RUN/physics/)")
    p.add_argument("--frames", action="store_true", help="also draw physics.gif with MuJoCo's renderer (EGL)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def default_out(run: Path) -> Path:
    """RUN/physics for a directory, <file>_physics beside a file."""
    return run / "physics" if run.is_dir() else run.with_name(run.stem + "_physics")


def writable_dir(out: Path) -> Path:
    """``out`` created and writable, else YoubotError naming it."""
    output_dir(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".youbot-physics-write-test"
        probe.write_text("", encoding="utf-8")
        probe.unlink()
    except OSError as exc:
        raise YoubotError(f"--out {str(out)!r} is not writable: {exc.strerror}") from None
    return out


def check_and_write(run, out: Path, *, frames: bool = False, progress: bool = False, title: str = "") -> tuple[dict, str, list[str]]:
    """Replay ``run`` (a :class:`youbot_physics.check.RunInput`), write physics.json, physics.png and the model
    (and with ``frames`` physics.gif) into ``out``: (the verdict, its line, notes such as why no frames)."""
    import mujoco

    from youbot_core.progress import progress_bar
    from youbot_physics import frames as frames_mod
    from youbot_physics.check import judge, replay, series
    from youbot_mujoco.config import PhysicsConfig, steps_per_row
    from youbot_physics.report import FRAMES_GIF, MODEL_XML, PHYSICS_JSON, PHYSICS_PNG, plot, verdict_line, write_json

    physics = PhysicsConfig()
    notes: list[str] = []
    recorder = None
    if frames:
        from youbot_physics.check import world_spec
        from youbot_mujoco.engine import build_xml

        renderer, why = frames_mod.open_renderer(mujoco.MjModel.from_xml_string(build_xml(world_spec(run, physics))))
        if renderer is None:
            notes.append(f"{PROG}: --frames: no frames: {why}")
        else:
            recorder = frames_mod.FrameRecorder(renderer, round(frames_mod.FRAME_EVERY_S / run.dt))
    total = len(run.rows) - 1 + round(physics.settle_s / run.dt)
    with progress_bar(total, PROG, "row", enabled=progress) as bar:
        rep = replay(run, physics, on_sample=recorder, progress=bar.update)
    verdict = judge(run, rep)
    line = verdict_line(PROG, verdict)
    (out / MODEL_XML).write_text(rep.world.xml, encoding="utf-8")
    doc = {
        "source": run.source,
        "verdict": verdict,
        "physics": physics.record(),
        "model": {"mujoco": mujoco.__version__, "step_s": rep.step_s, "steps_per_row": steps_per_row(run.dt, physics),
                  "row_s": run.dt, "rows": int(len(run.rows)), "model_file": MODEL_XML,
                  "servo_gains": {n: {"kp": float(g[0]), "kv": float(g[1])} for n, g in rep.world.gains.items()}},
    }
    write_json(out / PHYSICS_JSON, doc)
    plot(out / PHYSICS_PNG, series(run, rep, verdict), verdict, title or f"youbot-physics: {run.source}")
    if recorder is not None:
        if recorder.frames:
            frames_mod.save_gif(out / FRAMES_GIF, recorder.frames, frames_mod.FRAME_EVERY_S)
        recorder.close()
    return verdict, line, notes


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.frames:
        from youbot_physics.frames import prefer_egl

        prefer_egl()
    try:
        from youbot_core.progress import on_terminal
        from youbot_physics.inputs import read_run

        out = output_dir(args.out if args.out is not None else default_out(args.run))  # before the run is read
        run = read_run(args.run)
        writable_dir(out)
        verdict, line, notes = check_and_write(run, out, frames=args.frames, progress=not args.quiet and on_terminal())
    except USER_ERRORS as exc:
        print(error_line(PROG, exc), file=sys.stderr)
        return ExitCode.BAD_INPUT
    print(line)
    for note in notes:
        print(note)
    print(f"{PROG}: wrote {out}/ (physics.json, physics.png{', physics.gif' if (out / 'physics.gif').exists() and args.frames else ''})")
    return ExitCode.OK if verdict["success"] else ExitCode.FAILED


if __name__ == "__main__":
    sys.exit(main())
