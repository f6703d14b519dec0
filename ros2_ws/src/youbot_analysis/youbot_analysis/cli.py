"""youbot-analyze: turn a recorded run (rosbag2 directory or .mcap) into the capstone files, plots and a report.

  youbot-analyze BAG [--out DIR] [--no-animation] [--physics]  capstone files, joints.png, lift.png, animation.gif,
                                                   report.md; --physics: the run replayed in MuJoCo (physics/)
  youbot-analyze --compare BAG_A BAG_B [--tol T]   per topic and signal: max |a-b|, first divergence, verdict

On a terminal a progress bar names the stage; piped, only the result lines.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from youbot_core.cli_args import USER_ERRORS, ArgumentParser, ExitCode, command, error_line, output_dir
from youbot_core.errors import YoubotError

PROG = "youbot-analyze"
EXIT_CODES = {
    ExitCode.OK: "analysis: the report is written, whatever the task outcome; --compare: every signal within --tol",
    ExitCode.FAILED: "--compare: some signal differs beyond --tol",
    ExitCode.BAD_INPUT: "bad input (missing path, empty, corrupt, a required topic missing, --out not a directory): "
                        "one line",
}


def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0],
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="\n".join(__doc__.splitlines()[1:]), exit_codes=EXIT_CODES)
    p.add_argument("bag", type=Path, nargs="?", help="rosbag2 directory or .mcap file")
    p.add_argument("--out", type=Path, default=None, help="output directory (default: <BAG>_analysis/)")
    p.add_argument("--compare", type=Path, nargs=2, metavar=("BAG_A", "BAG_B"), help="compare two runs")
    p.add_argument("--tol", type=float, default=1e-9, help="--compare: absolute tolerance (default 1e-9)")
    p.add_argument("--verbose", action="store_true", help="--compare: list identical signals too")
    p.add_argument("--no-animation", action="store_true", help="do not draw animation.gif (the slowest output)")
    p.add_argument("--physics", action="store_true",
                   help="also replay the run in MuJoCo (youbot-physics) into OUT/physics/ and report it in report.md")
    return p


def default_out(bag: Path) -> Path:
    """<bag>_analysis next to the bag (the .mcap suffix dropped)."""
    base = bag.resolve()
    return base.with_name((base.stem if base.is_file() else base.name) + "_analysis")


def run_label(bag: Path) -> str:
    """What the plots' titles call a recorded run: the bag's last two path parts, never the machine's whole path.

    >>> run_label(Path("/home/me/runs/20261224-101500/bag")), run_label(Path("/tmp/x/run.mcap"))
    ('youbot-analyze 20261224-101500/bag', 'youbot-analyze x/run.mcap')
    """
    return f"{PROG} {'/'.join(bag.resolve().parts[-2:])}"


def _deliverables(out: Path, sig, summary: dict, label: str) -> dict[str, Path]:
    """The capstone files (CSVs, xerr.png, summary.json), and a workcell's timeline."""
    from youbot_core.outputs import run_title, write_deliverables

    if sig.cell is None:
        return write_deliverables(out, sig.scene6, sig.reference, sig.dt, sig.xerr, sig.plan.segment_starts_s, summary,
                                  title=run_title(label, sig.cfg.control, sig.cfg.task))
    # A workcell: the rows the gated reference followed, the segments as they ran.
    from youbot_cell.cell_report import cell_signals, timeline
    from youbot_cell.timeline import plot_timeline

    paths = write_deliverables(out, sig.scene6, sig.cell.plan.plan.rows[sig.cell.rows()], sig.dt, sig.xerr,
                               summary["segment_starts_s"], summary, segment_names=sig.cell.plan.plan.segment_names,
                               title=run_title(f"{label} (workcell)", sig.cfg.control, sig.cfg.task))
    truth = cell_signals(sig.scene6[:, :12], sig.cell.truth, sig.cell.statuses, sig.cfg.cell)
    paths["cell_timeline.png"] = out / "cell_timeline.png"
    plot_timeline(paths["cell_timeline.png"], timeline(sig.cell.plan, sig.cell.statuses, sig.cell.truth, truth, sig.dt),
                  title=f"Workcell timeline: {label}")
    return paths


def _draw_in_background(out: Path, sig, lift_events: list | None, step) -> None:
    """The child's half of the outputs: lift.png (when the run has a lift), then animation.gif, a step per frame."""
    from youbot_analysis.animation import render_animation
    from youbot_analysis.plots import plot_lift

    if lift_events is not None:
        plot_lift(out / "lift.png", sig.lift, lift_events)
    render_animation(out / "animation.gif", sig, progress=step)


#: youbot_physics' entry points (youbot_physics.hooks): this package cannot import the package above it.
PHYSICS_CHECKS, PHYSICS_SIGNALS = "youbot_physics.checks", "signals"


def physics_check(sig, source: str, out: Path) -> tuple[dict | None, str]:
    """youbot-physics on the extracted run, into ``out``: (verdict, its line), or (None, why it did not run)."""
    from importlib.metadata import entry_points

    found = list(entry_points(group=PHYSICS_CHECKS, name=PHYSICS_SIGNALS))
    if not found:
        return None, "youbot-physics: not run (the youbot_physics package is not installed; make setup installs it)"
    return found[0].load()(sig, source, out)


def analyze(bag_path: Path, out: Path, *, animation: bool = True, physics: bool = False) -> tuple[dict, dict[str, Path]]:
    """Read, extract, write everything; returns (summary, name -> path)."""
    from youbot_core.progress import progress_bar

    from youbot_analysis.animation import frame_indices
    from youbot_analysis.background import BackgroundJob
    from youbot_analysis.bag import read_bag
    from youbot_analysis.plots import plot_joints, plot_lift, pyplot
    from youbot_analysis.report import render_report, run_summary
    from youbot_analysis.signals import extract

    # animation.gif and lift.png are drawn by a child on the other core: forked now, it imports
    # matplotlib while this process reads the bag, then draws while this one writes everything else
    # (the two halves take about as long: B9 in make bench).
    output_dir(out)  # before the bag is read: a bad --out is refused at once
    background = BackgroundJob(lambda job, step: _draw_in_background(out, *job, step), "animation.gif and lift.png",
                               prepare=pyplot) if animation else None
    try:
        with progress_bar(5, PROG, "step") as bar:
            bar.set_description(f"{PROG}: reading the bag")
            bag = read_bag(bag_path)
            bar.update(1)
            bar.set_description(f"{PROG}: extracting the signals")
            sig = extract(bag)
            summary = run_summary(sig)
            out.mkdir(parents=True, exist_ok=True)
            if background is not None:
                bar.total += len(frame_indices(sig.times)) - 1  # one step per frame
                background.send((sig, summary["lift"]["events"] if sig.lift is not None else None))
            bar.update(1)
            bar.set_description(f"{PROG}: writing the capstone files")
            paths = _deliverables(out, sig, summary, run_label(bag_path))
            bar.update(1)
            bar.set_description(f"{PROG}: plotting")
            paths["joints.png"] = plot_joints(out / "joints.png", sig)
            if sig.lift is not None and background is None:
                paths["lift.png"] = plot_lift(out / "lift.png", sig.lift, summary["lift"]["events"])
            checked = None
            if physics:
                bar.set_description(f"{PROG}: the physics check")
                checked = physics_check(sig, str(bag_path), out / "physics")
                summary = {**summary, "_physics": checked}
            paths["report.md"] = out / "report.md"
            paths["report.md"].write_text(render_report(bag, sig, summary, checked), encoding="utf-8")
            bar.update(1)
            if background is not None:
                bar.set_description(f"{PROG}: drawing animation.gif")
                background.join(bar.update)
                paths["animation.gif"] = out / "animation.gif"
                if sig.lift is not None:
                    paths["lift.png"] = out / "lift.png"
            bar.update(1)
    finally:
        if background is not None:
            background.cancel()
    return {**summary, "_truncated": bag.truncated, "_recovered": bag.recovered}, paths


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.compare is not None:
            from youbot_analysis.bag import read_bag
            from youbot_analysis.compare import DIFFERENT, compare_bags, render

            if args.bag is not None:
                raise YoubotError("give either BAG or --compare BAG_A BAG_B, not both")
            if not args.tol >= 0:
                raise YoubotError(f"--tol must be >= 0, got {args.tol}")
            a, b = (read_bag(p) for p in args.compare)
            diffs = compare_bags(a, b, args.tol)
            print(render(diffs, args.tol, verbose=args.verbose))
            return ExitCode.FAILED if any(d.verdict == DIFFERENT for d in diffs) else ExitCode.OK
        if args.bag is None:
            raise YoubotError("give a BAG to analyse, or --compare BAG_A BAG_B")
        out = args.out if args.out is not None else default_out(args.bag)
        summary, paths = analyze(args.bag, out, animation=not args.no_animation, physics=args.physics)
    except USER_ERRORS as exc:
        print(error_line(PROG, exc), file=sys.stderr)
        return ExitCode.BAD_INPUT
    trunc = " (bag TRUNCATED: analysed as far as readable)" if summary["_truncated"] else ""
    if summary["_recovered"]:
        trunc += " (RECOVERED data: rebuilt by youbot-bag-recover after a crash)"
    from youbot_core.outputs import safe_stop_line, verdict_line

    if "cell" in summary:
        from youbot_cell.cell_report import cell_clause, unfinished_line

        ok = summary["success"] and summary["cell_violations"] == 0
        print(verdict_line(PROG, {**summary, "success": ok}, note=trunc, cell=cell_clause(summary)))
        lines = [safe_stop_line(PROG, summary), unfinished_line(PROG, summary)]
    else:
        print(verdict_line(PROG, summary, note=trunc))
        lines = [safe_stop_line(PROG, summary)]
    for line in lines:
        if line is not None:
            print(line)
    if "lift" in summary:
        cyc = ", ".join(f"{k} {'–' if v is None else f'{v:.2f}'} s" for k, v in summary["lift"]["cycle_s"].items())
        print(f"{PROG}: lift cycle: {cyc}")
    if summary.get("_physics") is not None:
        print(summary["_physics"][1])
    print(f"{PROG}: report {paths['report.md']}")
    print(f"{PROG}: plots {', '.join(str(p) for n, p in sorted(paths.items()) if n.endswith('.png'))}")
    if "animation.gif" in paths:
        print(f"{PROG}: animation {paths['animation.gif']}")
    return ExitCode.OK


if __name__ == "__main__":
    sys.exit(main())
