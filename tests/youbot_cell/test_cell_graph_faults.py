"""The cell graph under attack: a test node acts as the operator on the running graph (the cell's and the
lift's services), and the recorded physical truth shows the safe outcome with no cross-interlock violation."""

from __future__ import annotations

import numpy as np
import pytest
from std_srvs.srv import SetBool

from youbot_cell.cell_report import cell_signals, lift_modes

from .cellgraph import Operator, analyse, cell_params, run_cell_graph


def after_entering(seconds: float):
    """A trigger: ``seconds`` after the robot was first seen inside the zone."""
    entered = {}

    def when(status, t: float) -> bool:
        if status.robot_inside and "t" not in entered:
            entered["t"] = t
        return "t" in entered and t >= entered["t"] + seconds
    return when


def truth_of(run_dir):
    summary, sig = analyse(run_dir / "bag")
    return summary, sig, cell_signals(sig.scene6[:, :12], sig.cell.truth, sig.cell.statuses, sig.cfg.cell)


def still_from(configs: np.ndarray, tick: int) -> bool:
    return bool(np.all(configs[tick:] == configs[tick]))


def diagnostics(sig_bag_dir, node: str, level: int) -> list[str]:
    from youbot_analysis.bag import read_bag

    bag = read_bag(sig_bag_dir)
    out = []
    for _, msg in bag.topics.get("/diagnostics", []):
        for st in msg.status:
            lv = st.level if isinstance(st.level, int) else int.from_bytes(bytes(st.level), "little")
            if st.name.startswith(node) and lv == level:
                out.append(st.message)
    return out


def test_a_lift_fault_while_the_robot_is_inside_holds_the_robot_with_an_error(tmp_path) -> None:
    params = cell_params(tmp_path, cell={"max_run_s": 22.0}, lift={"fault_name": "b2_stuck_open"})
    op = Operator(after_entering(1.0), [("/lift/fault", SetBool, SetBool.Request(data=True))])
    proc = run_cell_graph(params, tmp_path / "run", [op])
    assert op.fired_at_s is not None and op.responses and op.responses[0].success, (proc.stdout, proc.stderr)
    assert proc.returncode == 1 and "NOT placed" in proc.stdout  # the task cannot finish: that is the safe outcome
    summary, sig, truth = truth_of(tmp_path / "run")
    assert summary["cell_violations"] == 0
    assert "hold" in summary["cell"]["modes"] and summary["cell"]["faults"]
    hold = next(k for k, s in enumerate(sig.cell.statuses) if s.outputs.robot_hold)
    assert still_from(sig.scene6[:, :12], hold + 2)  # acted on one tick late, then still
    assert not np.any(truth.coils.y1[hold:] | truth.coils.yn1[hold:])
    assert any("stopped being ready" in m for m in diagnostics(tmp_path / "run" / "bag", "cell_node", 2))


def test_a_cell_estop_during_the_place_stops_both_machines_and_nothing_resumes_without_a_reset(
        tmp_path) -> None:
    params = cell_params(tmp_path, cell={"max_run_s": 24.0})
    press = Operator(after_entering(3.0), [("/cell/estop", SetBool, SetBool.Request(data=True))])
    release = Operator(after_entering(4.0), [("/cell/estop", SetBool, SetBool.Request(data=False))])  # no reset
    proc = run_cell_graph(params, tmp_path / "run", [press, release])
    assert press.responses and press.responses[0].success and release.responses, (proc.stdout, proc.stderr)
    summary, sig, truth = truth_of(tmp_path / "run")
    assert summary["cell_violations"] == 0 and not summary["success"]
    held = [k for k, s in enumerate(sig.cell.statuses) if s.outputs.robot_hold]
    first = held[0]
    assert held == list(range(first, len(sig.cell.statuses)))  # latched to the end: released, never reset
    assert still_from(sig.scene6[:, :12], first + 2)
    modes = lift_modes(sig.cell.truth)
    assert set(modes[first + 2:]) == {"ESTOP"} and not np.any(truth.coils.y1[first:] | truth.coils.yn1[first:])
    assert any("cell E-stop" in m for m in diagnostics(tmp_path / "run" / "bag", "cell_node", 2))


def test_a_permit_withdrawn_mid_approach_stops_the_robot_outside_the_zone(tmp_path) -> None:
    """The lift faults while the robot, its reference already past the gate, is 10 cm from the zone."""
    params = cell_params(tmp_path, cell={"max_run_s": 24.0}, lift={"fault_name": "b2_stuck_open"})
    op = Operator(lambda s, t: s.outputs.permit and not s.robot_inside and s.clearance_m < 0.1,
                  [("/lift/fault", SetBool, SetBool.Request(data=True))])
    run_cell_graph(params, tmp_path / "run", [op])
    assert op.fired_at_s is not None
    summary, sig, truth = truth_of(tmp_path / "run")
    assert summary["cell_violations"] == 0 and not summary["success"]
    assert np.all(truth.clearance_m > 0), "the robot entered the zone without the permit"
    assert summary["cell"]["entered_zone_s"] is None
    assert diagnostics(tmp_path / "run" / "bag", "controller_node", 1), "no zone_guard warning"
