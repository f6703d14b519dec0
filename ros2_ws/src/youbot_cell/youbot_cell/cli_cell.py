"""``youbot-sim`` on a workcell config: the batch cell, and its files.

``youbot-sim --config cell.yaml`` comes here (``cell.enabled: true``). Besides the capstone
files of a robot-only run (``youbot_scene6.csv``, ``reference_scene8.csv``, ``xerr.csv``,
``xerr.png``, ``summary.json`` with a ``cell`` section and ``cell_violations``, ``params.yaml``) it writes
``result.json`` (the plant's result, as ``/plant/result``), ``lift_ground_truth.csv`` (the lift's truth per
tick, as ``/lift/ground_truth``) and ``cell_timeline.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from youbot_core.cli_args import ExitCode
from youbot_core.outputs import run_title, safe_stop_line, verdict_line, write_deliverables
from youbot_cell.config import CellSimConfig
from youbot_cell.cell_report import cell_clause, unfinished_line
from youbot_cell.cell_sim import CellSetup, simulate_cell
from youbot_cell.timeline import plot_timeline
from youbot_ros.topics import LIFT_GROUND_TRUTH_FIELDS


#: The lift's truth per tick (``lift/ground_truth``'s fields, after the time), what youbot-physics moves the platform by.
LIFT_TRUTH_FILE = "lift_ground_truth.csv"


def write_lift_truth(path: Path, dt: float, truth: np.ndarray) -> None:
    """``t,position_m,velocity_m_s,...`` per tick, at full precision."""
    np.savetxt(path, np.column_stack([np.arange(len(truth)) * dt, truth]), delimiter=",", fmt="%.17g",
               header=",".join(("t", *LIFT_GROUND_TRUTH_FIELDS)), comments="")


def run(config_path: Path, sim: CellSimConfig, out: Path, label: str = "youbot-sim") -> int:
    """Run the batch cell for ``sim`` (read from ``config_path``, overrides applied); 0 success, 1 failure.
    ``label`` names the run in the plots' titles."""
    run_ = simulate_cell(CellSetup.from_file(config_path, sim))
    summary = run_.summary()
    xerr = np.asarray(run_.trace.xerr)
    try:
        paths = write_deliverables(out, run_.scene6_rows(), run_.reference_rows(), run_.dt, xerr,
                                   run_.segment_starts_s(), summary, segment_names=run_.plan.plan.segment_names,
                                   title=run_title(f"{label} (workcell)", sim.control, sim.task))
        (out / "result.json").write_text(json.dumps(run_.result) + "\n", encoding="utf-8")
        write_lift_truth(out / LIFT_TRUTH_FILE, run_.dt, run_.truth())
        plot_timeline(out / "cell_timeline.png", run_.timeline(), title=f"Workcell timeline: {label}")
    except OSError as exc:
        print(f"youbot-sim: error: cannot write results to {str(out)!r}: {exc.strerror}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    ok = run_.result["success"] and summary["cell_violations"] == 0
    print(verdict_line("youbot-sim", {**summary, "success": ok}, cell=cell_clause(summary)))
    for line in (safe_stop_line("youbot-sim", summary), unfinished_line("youbot-sim", summary)):
        if line is not None:
            print(line)
    print(f"youbot-sim: results in {paths['summary.json'].parent}/")
    return ExitCode.OK if ok else ExitCode.FAILED
