"""youbot-sim: run the pick-and-place task in closed loop without ROS and write the capstone files.

Exit codes: :data:`EXIT_CODES` (``--help`` lists them).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import sys
from pathlib import Path
from typing import Sequence

from youbot_cell.config import CellSimConfig
from youbot_core.cli_args import ArgumentParser, ExitCode, command, output_dir
from youbot_core.errors import YoubotError
from youbot_core.progress import on_terminal, progress_bar
from youbot_core.sim_config import shipped_config


PROG = "youbot-sim"
EXIT_CODES = {
    ExitCode.OK: "the cube was grasped and placed (a workcell: on the platform, the cell finished, no cell violation)",
    ExitCode.FAILED: "the task failed (the files are still written)",
}


def floats(text: str, n: int, name: str) -> list[float]:
    """'1,2,3' -> [1.0, 2.0, 3.0], exactly n values."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise YoubotError(f"{name} must be {n} comma-separated numbers, got {text!r}") from None
    if len(values) != n:
        raise YoubotError(f"{name} must be {n} comma-separated numbers, got {len(values)} in {text!r}")
    return values


def default_out_dir() -> Path:
    """runs/<UTC timestamp>/ under the current directory."""
    return Path("runs") / _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%d-%H%M%S")


#: The parameters a run ran with, beside its files (as youbot-launch writes them): what youbot-physics reads.
PARAMS_FILE = "params.yaml"


def write_params(out: Path, config: Path, cfg: CellSimConfig) -> Path:
    """``out/params.yaml``: the config file with its ``/**`` groups as this run had them (flags applied)."""
    import yaml

    from youbot_core.declared_params import ALL_NODES, uniform_sequences

    doc = yaml.safe_load(config.read_text(encoding="utf-8")) or {}
    groups: dict = {}
    for name, value in cfg.to_flat().items():
        group, _, leaf = name.partition(".")
        groups.setdefault(group, {})[leaf] = value
    doc[ALL_NODES] = {"ros__parameters": groups}
    out.mkdir(parents=True, exist_ok=True)
    path = out / PARAMS_FILE
    path.write_text(yaml.safe_dump(uniform_sequences(doc), sort_keys=False), encoding="utf-8")
    return path


def config_path(args: argparse.Namespace) -> Path:
    """The params file a run reads: ``--config``, or the shipped default.yaml."""
    return args.config if args.config is not None else shipped_config("default")


def run_label(config: Path | None) -> str:
    """What a plot's title calls this run: the tool and its config file's name (never the machine's path).

    >>> run_label(None), run_label(Path("/home/me/tasks/odd.yaml"))
    ('youbot-sim default.yaml', 'youbot-sim odd.yaml')
    """
    return f"{PROG} {config.name if config is not None else 'default.yaml'}"


def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0], exit_codes=EXIT_CODES)
    p.add_argument("--config", type=Path, default=None, help="ROS 2 params YAML (default: the shipped default.yaml)")
    p.add_argument("--kp", type=float, help="proportional gain (1/s)")
    p.add_argument("--ki", type=float, help="integral gain (1/s^2)")
    p.add_argument("--k", type=int, help="servo ticks per 0.01 s")
    p.add_argument("--cube-initial", metavar="X,Y,THETA", help="cube start on the floor (m, m, rad)")
    p.add_argument("--cube-goal", metavar="X,Y,THETA", help="cube goal on the floor (m, m, rad)")
    p.add_argument("--initial-config", metavar="PHI,X,Y,T1,T2,T3,T4,T5", help="robot start configuration")
    p.add_argument("--out", type=Path, default=None, help="output directory (default: runs/<timestamp>/)")
    p.add_argument("--quiet", action="store_true", help="no progress bar (there is none when stderr is not a terminal)")
    return p


def config_from_args(args: argparse.Namespace) -> CellSimConfig:
    """The config file overlaid by the command-line flags, all validated."""
    cfg = CellSimConfig.from_file(config_path(args))
    control = {k: v for k, v in (("kp", args.kp), ("ki", args.ki), ("k", args.k)) if v is not None}
    if control:
        cfg = cfg.override("control", **control)
    task = {}
    if args.cube_initial is not None:
        task["cube_initial"] = floats(args.cube_initial, 3, "--cube-initial")
    if args.cube_goal is not None:
        task["cube_goal"] = floats(args.cube_goal, 3, "--cube-goal")
    if args.initial_config is not None:
        task["initial_config"] = floats(args.initial_config, 8, "--initial-config")
    return cfg.override("task", **task) if task else cfg


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    from youbot_core.outputs import run_title, safe_stop_line, verdict_line, write_deliverables
    from youbot_mujoco.plant import check_engine, simulate

    args = build_parser().parse_args(argv)
    try:
        out = output_dir(args.out if args.out is not None else default_out_dir())
        cfg = config_from_args(args)
        check_engine(cfg)  # what the engine cannot run, refused before any file is written
        for warning in (cfg.gain_warning(), cfg.reach_warning(), cfg.length_warning()):
            if warning is not None:
                print(f"youbot-sim: {warning}", file=sys.stderr)
        try:
            write_params(out, config_path(args), cfg)
        except OSError as exc:
            raise YoubotError(f"cannot write results to {str(out)!r}: {exc.strerror}") from None
        if cfg.cell.enabled:  # a workcell: robot, lift and supervisor
            from youbot_cell.cell_sim import CellSetup
            from youbot_cell.cli_cell import run as run_cell

            if (warning := CellSetup.from_file(config_path(args), cfg).fit_warning()) is not None:
                print(f"youbot-sim: {warning}", file=sys.stderr)

            return run_cell(config_path(args), cfg, out, run_label(args.config))
        shown = not args.quiet and on_terminal()
        ticks = len(cfg.plan().rows) - 1 if shown else None  # the plan once more, only for a bar
        with progress_bar(ticks, "youbot-sim", "tick", enabled=shown) as bar:
            result = simulate(cfg, progress=bar.update)
    except YoubotError as exc:
        print(f"youbot-sim: error: {exc}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    summary = result.summary()
    try:
        paths = write_deliverables(out, result.scene6_rows, result.plan.rows, result.plan.dt, result.xerr,
                                   result.plan.segment_starts_s, summary,
                                   title=run_title(run_label(args.config), cfg.control, cfg.task))
    except OSError as exc:
        print(f"youbot-sim: error: cannot write results to {str(out)!r}: {exc.strerror}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    print(verdict_line("youbot-sim", summary))
    if (line := safe_stop_line("youbot-sim", summary)) is not None:
        print(line)
    print(f"youbot-sim: results in {paths['summary.json'].parent}/ "
          f"({', '.join(sorted([PARAMS_FILE, *(p.name for p in paths.values())]))})")
    return ExitCode.OK if summary["success"] else ExitCode.FAILED


if __name__ == "__main__":
    sys.exit(main())
