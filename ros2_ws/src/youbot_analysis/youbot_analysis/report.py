"""summary.json and report.md from a run's signals.

summary.json is youbot_core.simulate.summarize on the recorded arrays, so its keys and
meanings are youbot-sim's; a bag with lift topics adds one key, ``lift``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.cube import CubeState
from youbot_core.robot_plant import PlantState
from youbot_core.metrics import SETTLE_THRESHOLD, overshoot, settling_time
from youbot_core.simulate import summarize
from youbot_ros import topics

from youbot_analysis.bag import Bag
from youbot_analysis.signals import LiftSignals, RunSignals

COMPONENTS = ("ωx", "ωy", "ωz", "vx", "vy", "vz")
UNITS = ("rad", "rad", "rad", "m", "m", "m")
#: Phase of the lift cycle -> the command that starts it (the automatic sequence's commands).
LIFT_PHASE_COMMAND = {"clamp": "clamp", "raise": "raise", "hold": "stop", "lower": "lower", "release": "release"}


def run_summary(sig: RunSignals) -> dict:
    """youbot-sim's summary.json for the recorded run (a workcell: the batch cell's, with its
    ``cell`` section and ``cell_violations`` from youbot_cell.cell_report on the recorded arrays)."""
    cube = CubeState(sig.cube[-1], attached=sig.grasped and not sig.placed, grasped_ever=sig.grasped,
                     released=sig.placed)
    final = PlantState(sig.scene6[-1, :12], float(sig.scene6[-1, 12]), cube)
    if sig.cell is not None:
        return cell_run_summary(sig, final)
    summary = summarize(sig.cfg, sig.plan, sig.xerr, sig.limited, sig.saturated, final,
                        (sig.plant_result or {}).get("safe_stop"))
    if sig.lift is not None:
        summary["lift"] = lift_summary(sig.lift)
    return summary


def cell_run_summary(sig: RunSignals, final: PlantState) -> dict:
    """A recorded workcell run's summary: as :meth:`youbot_cell.cell_sim.CellRun.summary`."""
    from dataclasses import replace

    from youbot_cell.cell_report import cell_report, segment_starts_s

    cell, cfg = sig.cell, sig.cfg
    starts = segment_starts_s(cell.plan, cell.rows(), sig.dt)
    goal = cfg.task.cube_goal
    surface = (cfg.cell.platform_height_m(float(cell.truth[-1, 0])) if cfg.cell.on_platform(goal[0], goal[1])
               else 0.0)
    summary = summarize(cfg, replace(sig.plan, segment_starts_s=tuple(starts)), sig.xerr, sig.limited, sig.saturated,
                        final, (sig.plant_result or {}).get("safe_stop"), goal_surface_m=surface)
    ended = (sig.plant_result or {}).get("ended", "unknown")
    report, _ = cell_report(cell.plan, sig.scene6[:, :12], cell.statuses, cell.truth, cfg.cell, sig.dt, ended)
    if sig.lift is not None:
        summary["lift"] = lift_summary(sig.lift)
    return {**summary, **report}


# --- lift ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class StateSpan:
    state: str
    start_s: float
    end_s: float


def state_spans(times: NDArray[np.float64], states: list[str], end_s: float | None = None) -> list[StateSpan]:
    """Consecutive runs of one lift state (published on change); the last one lasts until
    ``end_s`` (s), the run's end, if that is later than its message.

    >>> [(s.state, s.end_s) for s in state_spans(np.array([0.0, 1.0, 2.0]), ["A", "A", "B"], end_s=4.0)]
    [('A', 2.0), ('B', 4.0)]
    """
    spans: list[StateSpan] = []
    for t, s in zip(times, states):
        if spans and spans[-1].state == s:
            continue
        if spans:
            spans[-1] = StateSpan(spans[-1].state, spans[-1].start_s, float(t))
        spans.append(StateSpan(s, float(t), float(t)))
    if spans and len(times):
        end = float(times[-1]) if end_s is None else max(float(times[-1]), end_s)
        spans[-1] = StateSpan(spans[-1].state, spans[-1].start_s, end)
    return spans


def lift_cycle(lift: LiftSignals) -> dict[str, float | None]:
    """Durations (s) of clamp, raise, hold, lower and release, from the /lift/state timeline.

    clamp: CLAMPING until CLAMPED; raise, lower: the RAISING and LOWERING spans; hold: CLAMPED
    between the end of raising and the start of lowering; release: from the end of lowering
    (clamped at home) until UNCLAMPED.
    """
    spans = state_spans(*lift.states, end_s=lift.end_s)
    out: dict[str, float | None] = {p: None for p in LIFT_PHASE_COMMAND}

    def first(state: str, after: float = -np.inf) -> StateSpan | None:
        return next((s for s in spans if s.state == state and s.start_s >= after), None)

    if (c := first("CLAMPING")) is not None:
        out["clamp"] = round(c.end_s - c.start_s, 9)
    raising = [s for s in spans if s.state == "RAISING"]
    lowering = [s for s in spans if s.state == "LOWERING"]
    if raising:
        out["raise"] = round(sum(s.end_s - s.start_s for s in raising), 9)
    if lowering:
        out["lower"] = round(sum(s.end_s - s.start_s for s in lowering), 9)
    if raising and lowering and lowering[0].start_s >= raising[-1].end_s:
        out["hold"] = round(lowering[0].start_s - raising[-1].end_s, 9)
    if lowering and (u := first("UNCLAMPED", lowering[-1].end_s)) is not None:
        out["release"] = round(u.start_s - lowering[-1].end_s, 9)
    return out


def lift_events(lift: LiftSignals) -> list[dict]:
    """Commands (sequence phase changes), refusals, faults and E-stops with their sim time (s)."""
    events: list[dict] = []
    phase = refused = fault = ""
    for t, values, _level in lift.diagnostics:
        seq = values.get("sequence", "")
        if seq != phase:
            if seq in LIFT_PHASE_COMMAND:
                events.append({"t": round(t, 9), "kind": "command", "detail": LIFT_PHASE_COMMAND[seq]})
            phase = seq
        r = values.get("refused", "")
        if r and r != refused:
            events.append({"t": round(t, 9), "kind": "refusal", "detail": r})
        refused = r
        f = values.get("fault", "")
        if f and f != fault:
            events.append({"t": round(t, 9), "kind": "fault", "detail": f})
        fault = f
    prev = ""
    for t, s in zip(*lift.states):
        if s == "ESTOP" and prev != "ESTOP":
            events.append({"t": round(float(t), 9), "kind": "estop", "detail": "E-stop"})
        prev = s
    return sorted(events, key=lambda e: e["t"])


def lift_summary(lift: LiftSignals) -> dict:
    """The ``lift`` key of summary.json."""
    final = lift.states[1][-1] if lift.states[1] else None
    return {"cycle_s": lift_cycle(lift), "events": lift_events(lift), "final_state": final}


# --- report.md --------------------------------------------------------------------------------

def _stats(values_s: NDArray[np.float64]) -> str:
    v = values_s * 1e3
    return (f"mean {np.mean(v):.3f} ms, std {np.std(v):.3f} ms, min {np.min(v):.3f} ms, "
            f"p99 {np.percentile(v, 99):.3f} ms, max {np.max(v):.3f} ms")


def is_realtime(sig: RunSignals) -> bool:
    """A lockstep recording logs every message at its header stamp; a realtime one at its receive time."""
    return any(np.any(v != 0) for v in sig.latency_ns.values())


def physics_section(verdict: dict | None, line: str) -> list[str]:
    """report.md's lines about the physics check (``youbot-analyze --physics``): its verdict line and figures,
    or why it did not run.

    >>> physics_section(None, "youbot-physics: not run (...)")
    ['', '## Physics (MuJoCo)', '', '- youbot-physics: not run (...)']
    """
    lines = ["", "## Physics (MuJoCo)", ""]
    if verdict is None:
        return lines + [f"- {line}"]
    lines += [f"- **{line.split(': ', 1)[1]}**",
              f"- grasp window {verdict['grasp_window_s']} s, carry {verdict['carry_s']} s; "
              f"largest finger force {verdict['max_finger_force_n']:.2f} N",
              "- physics/physics.json (the verdict, every model parameter), physics/physics.png (the cube's height, "
              "its slip in the gripper frame, the finger forces)"]
    for c in verdict["collisions"][:20]:
        lines.append(f"- forbidden collision {c['kind']}: {c['bodies'][0]} / {c['bodies'][1]} from {c['start_s']:.2f} s "
                     f"to {c['end_s']:.2f} s, {c['max_depth_m'] * 1000:.1f} mm deep")
    return lines


def render_report(bag: Bag, sig: RunSignals, summary: dict, physics: tuple[dict | None, str] | None = None) -> str:
    """report.md (``physics``: the physics check's (verdict, line), when asked for)."""
    s = summary
    lines = [f"# Run analysis: `{bag.path}`", ""]
    if bag.recovered:
        lines += [f"**Recovered data**: this bag was rebuilt by youbot-bag-recover after a crash: {bag.recovered}.", ""]
    if bag.truncated:
        lines += [f"**The bag is truncated** (recorder killed?): {bag.truncation_reason}. "
                  f"Analysed as far as it is readable: {len(sig.scene6)} of {len(sig.reference)} ticks.", ""]
    verdict = "SUCCESS" if s["success"] else "FAILED"
    lines += [
        "## Outcome", "",
        f"- **{verdict}**: grasped = {s['grasped']}, placed = {s['placed']}",
        f"- placement error: {s['cube_goal_position_error_m'] * 1000:.3f} mm, "
        f"{s['cube_goal_yaw_error_rad']:.3e} rad (tolerance {sig.cfg.task.place_tolerance_m * 1000:g} mm, "
        f"{sig.cfg.task.place_tolerance_rad:g} rad)",
        f"- cube final (x, y, yaw): {', '.join(f'{v:.6f}' for v in s['cube_final'])}; goal "
        f"{', '.join(f'{v:.6f}' for v in s['cube_goal'])}",
        f"- {s['steps']} steps, {s['duration_s']:.2f} s of sim time, k = {s['k']} (dt = {s['dt_s']:g} s)",
        f"- configuration: {sig.config_source}; {sig.plan_note}",
    ]
    pr = sig.plant_result
    if pr is not None:
        diffs = [key for key in ("grasped", "placed", "success") if key in pr and pr[key] != s[key]]
        lines.append("- /plant/result agrees on grasped/placed/success" if not diffs else
                     f"- **/plant/result disagrees** on {', '.join(diffs)}: plant says "
                     f"{ {k: pr[k] for k in diffs} }, the cube track says { {k: s[k] for k in diffs} }")
    else:
        lines.append("- no /plant/result in the bag (run did not finish?): outcome from the cube track only")
    settle = s["settling_time_s"]
    lines += ["", "## Convergence", "",
              f"‖X_err‖ settling time (threshold {SETTLE_THRESHOLD}): "
              f"{'never settles' if settle is None else f'{settle} s'}; settled in segment 1: "
              f"{s['settled_in_segment_1']}; max ‖X_err‖ {s['xerr_max_norm']:.4f}, final {s['xerr_final_norm']:.2e}.",
              *(["", f"X_err was not recorded at {n} of {s['steps']} steps (a realtime controller missed them): "
                     "NaN in xerr.csv, gaps in xerr.png; the figures above are of the recorded steps."]
                if (n := s.get("xerr_missing_steps", 0)) else []),
              *(["", f"**Gain check** {w}."] if (w := sig.cfg.gain_warning()) else []),
              "", "| component | initial | settling time (s) | overshoot | overshoot (% of initial) |",
              "|---|---|---|---|---|"]
    for j, (name, unit) in enumerate(zip(COMPONENTS, UNITS)):
        e = sig.xerr[:, j]
        ts = settling_time(sig.xerr[:, j:j + 1], sig.dt)
        ov = float(overshoot(e))
        pct = f"{100 * ov / abs(e[0]):.1f}" if e[0] != 0 else "–"
        lines.append(f"| {name} | {e[0]:+.4f} {unit} | {'never' if ts is None else ts} | {ov:.3g} {unit} | {pct} |")
    rejected = ", ".join(f"{k} {v}" for k, v in sorted(sig.rejected.items())) or "none"
    lines += ["", "## Limits", "",
              f"- limited joints (ticks with an arm joint at its limit): {s['limited_joint_ticks']}",
              f"- speed saturations (ticks with a clipped speed): {s['speed_saturations']}",
              f"- rejected inputs: {rejected}"]
    lines += ["", "## Lift", ""]
    if sig.lift is None:
        lines.append("No lift topics in this bag.")
    else:
        cyc = s["lift"]["cycle_s"]
        lines.append("| phase | duration (s) |")
        lines.append("|---|---|")
        lines += [f"| {p} | {'–' if v is None else f'{v:.2f}'} |" for p, v in cyc.items()]
        events = s["lift"]["events"]
        lines += ["", f"Final state {s['lift']['final_state']}; {len(events)} events:"]
        lines += [f"- {e['t']:.2f} s {e['kind']}: {e['detail']}" for e in events[:50]]
        if len(events) > 50:
            lines.append(f"- ... {len(events) - 50} more in summary.json")
    lines += ["", "## Messages per topic", "", "| topic | type | messages |", "|---|---|---|"]
    lines += [f"| {t} | {bag.msgtypes.get(t, '?')} | {bag.count(t)} |" for t in sorted(bag.topics)]
    lines += ["", "## Timing", ""]
    if is_realtime(sig):
        if len(sig.clock_log_ns) > 2:
            lines.append(f"- tick period (/clock receive times): {_stats(np.diff(sig.clock_log_ns) * 1e-9)} "
                         f"(nominal {sig.dt * 1e3:g} ms)")
        lines += ["", "| topic | latency header stamp -> log time |", "|---|---|"]
        lines += [f"| {t} | {_stats(v * 1e-9)} |" for t, v in sorted(sig.latency_ns.items()) if len(v)]
        reference = topics.spec(topics.REFERENCE).path
        if len(sig.latency_ns.get(reference, ())) and not sig.cfg.cell.enabled:
            lines += ["", "The trajectory sends each tick's reference on the clock of the tick before, so the "
                      f"latency of {reference} is about a tick period less than that of the clock it answers "
                      "(below zero when the graph keeps up)."]
    else:
        lines.append("Lockstep recording: every message is logged at its header stamp (sim time), so there is "
                     "no wall-clock tick period or latency to report.")
    if physics is not None:
        lines += physics_section(*physics)
    return "\n".join(lines) + "\n"
