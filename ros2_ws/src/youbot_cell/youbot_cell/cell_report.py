"""A cell run's report from per-tick arrays: the rows followed, the physical truth, the ``cell`` summary, the timeline.

The batch cell (:mod:`youbot_cell.cell_sim`) and ``youbot-analyze`` on a recorded cell run both
build these from the same per-tick data, so the two reports are the same function of the same
numbers: the robot's true configuration, the supervisor's statuses (``cell/status``) and the
lift's physical truth (``lift/ground_truth``: :data:`youbot_ros.topics.LIFT_GROUND_TRUTH_FIELDS`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from lift_hydraulics.cell_link import LIFT_MODES
from youbot_cell.config import CellConfig
from youbot_ros.topics import LIFT_GROUND_TRUTH_FIELDS
from youbot_cell.cell_inputs import lift_zone, robot_outline
from youbot_cell.cell_invariants import CellSignals, ValveCoils, cell_violations
from youbot_cell.cell_plan import CellPlan
from youbot_cell.cell_step import NOTHING_GIVEN, CellStatus
from youbot_cell.timeline import Timeline
from youbot_cell.zone import clearance

_TRUTH = {name: i for i, name in enumerate(LIFT_GROUND_TRUTH_FIELDS)}


def acted_on(statuses: Sequence[CellStatus]) -> list[CellStatus]:
    """Per tick k, the status the consumers acted on: that of tick k−1 (nothing given at tick 0)."""
    return [NOTHING_GIVEN, *statuses[:-1]]


def followed_rows(plan: CellPlan, statuses: Sequence[CellStatus]) -> NDArray[np.int64]:
    """The reference row of each tick as the trajectory node gates it: r_0 = 0 and r_{k+1} =
    next_row(r_k) on the status tick k acted on (that of k−1)."""
    rows = np.zeros(len(statuses), dtype=np.int64)
    given = acted_on(statuses)
    for k in range(1, len(statuses)):
        rows[k] = plan.following(int(rows[k - 1]), given[k - 1].outputs)
    return rows


def segment_starts_s(plan: CellPlan, rows: NDArray[np.int64], dt: float) -> list[float]:
    """When each segment began in this run (s; a wait at the gate included)."""
    starts = [plan.plan.segment_start_tick(name) for name in plan.plan.segment_names]
    return [round(int(np.searchsorted(rows, start, side="left")) * dt, 9) for start in starts]


def cell_signals(configs: NDArray[np.float64], truth: NDArray[np.float64], statuses: Sequence[CellStatus],
                 cfg: CellConfig) -> CellSignals:
    """The physical truth per tick: ``configs`` (N, 12) the robot's true configurations, ``truth`` (N, 8)
    the lift's ground truth, ``statuses`` the cell's (for the holds the robot acted on)."""
    zone, outline = lift_zone(cfg), robot_outline(cfg)
    col = {name: truth[:, i] for name, i in _TRUTH.items()}
    return CellSignals(
        clearance_m=np.array([clearance(q, zone, outline).robot_m for q in configs]),
        coils=ValveCoils(**{name: col[name] > 0.5 for name in ("y1", "yn1", "y2", "yn2")}),
        clamped=col["clamped"] > 0.5, position_m=col["position_m"].copy(), velocity_m_s=col["velocity_m_s"].copy(),
        hold=np.array([s.outputs.robot_hold for s in acted_on(statuses)], dtype=bool),
        moved=np.any(configs[1:] != configs[:-1], axis=1))


def lift_modes(truth: NDArray[np.float64]) -> list[str]:
    """The interlock's mode per tick, from the ground truth's mode index."""
    return [LIFT_MODES[int(i)].value for i in truth[:, _TRUTH["mode"]]]


def cell_section(plan: CellPlan, rows: NDArray[np.int64], statuses: Sequence[CellStatus], truth: NDArray[np.float64],
                 dt: float, ended: str) -> dict:
    """summary.json's ``cell`` section."""
    inside = np.array([s.robot_inside for s in statuses], dtype=bool)
    entered = int(np.argmax(inside)) if inside.any() else None
    left = None
    if entered is not None and not inside[entered:].all():
        left = entered + int(np.argmax(~inside[entered:]))
    waited = int(np.count_nonzero((rows[1:] == rows[:-1]) & np.isin(rows[:-1], plan.gates)))
    last = truth[-1]
    return {
        "ended": ended,
        "duration_s": round((len(rows) - 1) * dt, 9),
        "segment_starts_s": segment_starts_s(plan, rows, dt),
        "waited_at_gate_s": round(waited * dt, 9),
        "entered_zone_s": None if entered is None else round(entered * dt, 9),
        "left_zone_s": None if left is None else round(left * dt, 9),
        "modes": sorted({s.mode.value for s in statuses}),
        "faults": sorted({s.outputs.fault for s in statuses if s.outputs.fault}),
        "lift_state": LIFT_MODES[int(last[_TRUTH["mode"]])].value,
        "clamps_released": bool(last[_TRUTH["clamped"]] < 0.5 and last[_TRUTH["y2"]] < 0.5),
    }


def cell_report(plan: CellPlan, configs: NDArray[np.float64], statuses: Sequence[CellStatus],
                truth: NDArray[np.float64], cfg: CellConfig, dt: float, ended: str) -> tuple[dict, CellSignals]:
    """(the ``cell`` section plus ``cell_violations``, the truth it was checked on)."""
    rows = followed_rows(plan, statuses)
    sig = cell_signals(configs, truth, statuses, cfg)
    return {"cell": cell_section(plan, rows, statuses, truth, dt, ended),
            "cell_violations": len(cell_violations(sig, cfg))}, sig


def timeline(plan: CellPlan, statuses: Sequence[CellStatus], truth: NDArray[np.float64], sig: CellSignals,
             dt: float) -> Timeline:
    """The timeline figure's arrays."""
    rows = followed_rows(plan, statuses)
    return Timeline(t=np.arange(len(statuses)) * dt, truth=sig, permit=np.array([s.outputs.permit for s in statuses]),
                    robot_clear=np.array([s.outputs.robot_clear for s in statuses]),
                    robot_hold=np.array([s.outputs.robot_hold for s in statuses]), phase=lift_modes(truth),
                    segment_names=plan.plan.segment_names, segment_starts_s=segment_starts_s(plan, rows, dt))


def cell_clause(summary: dict) -> str:
    """The workcell's part of the verdict line (youbot_core.outputs.verdict_line), from a cell run's summary.

    >>> print(cell_clause({"cell": {"entered_zone_s": 15.91, "left_zone_s": 25.63, "waited_at_gate_s": 2.0,
    ...     "lift_state": "UNCLAMPED", "clamps_released": True, "ended": "done", "duration_s": 40.0},
    ...     "cell_violations": 0, "cube_final_height_m": 0.2251, "cube_goal_height_m": 0.225}))
    robot in the zone 15.91 s to 25.63 s, waited 2.0 s at the gate; lift UNCLAMPED, clamps released; 0 cell violations; cube height 0.2251 m (goal 0.2250 m)
    """
    c = summary["cell"]
    return (f"{zone_visit(c)}, waited {c['waited_at_gate_s']} s at the gate; lift {c['lift_state']}, clamps "
            f"{'released' if c['clamps_released'] else 'holding'}; {summary['cell_violations']} cell violations; "
            f"cube height {summary['cube_final_height_m']:.4f} m (goal {summary['cube_goal_height_m']:.4f} m)")


def unfinished_line(prog: str, summary: dict) -> str | None:
    """The line under the verdict when ``cell.max_run_s`` cut a cell run short (None when it finished)."""
    c = summary["cell"]
    if c["ended"] == "done":
        return None
    return (f"{prog}: the cell did not finish by cell.max_run_s = {c['duration_s']:.2f} s (lift {c['lift_state']}; "
            f"{zone_visit(c)})")


def zone_visit(cell: dict) -> str:
    """How the robot used the lift zone, for a CLI line, from a summary's ``cell`` section.

    >>> zone_visit({"entered_zone_s": 15.91, "left_zone_s": 25.63})
    'robot in the zone 15.91 s to 25.63 s'
    >>> zone_visit({"entered_zone_s": 15.91, "left_zone_s": None})
    'robot in the zone from 15.91 s, still in it at the end'
    >>> zone_visit({"entered_zone_s": None, "left_zone_s": None})
    'robot never in the zone'
    """
    entered, left = cell["entered_zone_s"], cell["left_zone_s"]
    if entered is None:
        return "robot never in the zone"
    if left is None:
        return f"robot in the zone from {entered} s, still in it at the end"
    return f"robot in the zone {entered} s to {left} s"

