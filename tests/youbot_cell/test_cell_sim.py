"""The batch cell on the shipped cell.yaml: the cube goes onto the raised platform, and the scenarios that try
to break the cross-interlocks end safe. Every run is checked on the physical truth (cell_violations)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from lift_hydraulics.interlock import Mode as LiftMode
from youbot_batch.cli_sim import main as youbot_sim
from youbot_core.sim_config import shipped_config
from youbot_cell.cell_invariants import cell_violations
from youbot_cell.cell_sim import Action, CellRun, CellSetup, simulate_cell
from youbot_cell.supervisor import Mode

CELL_YAML = shipped_config("cell")


def setup(**cell) -> CellSetup:
    s = CellSetup.from_file(CELL_YAML)
    return replace(s, sim=s.sim.override("cell", **cell)) if cell else s


@pytest.fixture(scope="module")
def nominal() -> CellRun:
    return simulate_cell(setup())


def first(mask) -> int:
    hits = np.flatnonzero(mask)
    assert hits.size, "never"
    return int(hits[0])


def test_the_shipped_cell_places_the_cube_on_the_raised_platform_and_the_lift_lowers_after_the_robot_left(
        nominal: CellRun) -> None:
    run, s = nominal, nominal.summary()
    assert run.ended == "done" and s["success"] and s["placed"] and s["cell_violations"] == 0
    sig = run.signals()
    inside = sig.clearance_m <= 0
    entered, left = first(inside), first(~inside & (np.arange(len(inside)) > first(inside)))
    cube_z = np.array([c[2, 3] for c in run.trace.cube])
    released = first(np.diff(np.asarray(run.trace.gripper)) < 0) + 1  # the gripper opens: the cube is let go
    # Placed on the platform at working height: its top (home height + working height) plus half the cube.
    assert cube_z[released] == pytest.approx(run.setup.cell.goal_height_m(), abs=run.setup.sim.task.place_tolerance_m)
    # The lift was clamped, still and at working height the whole time the robot was inside ...
    assert np.all(sig.clamped[entered:left]) and not np.any(sig.coils.y1[entered:left] | sig.coils.yn1[entered:left])
    assert np.all(np.abs(sig.position_m[entered:left] - run.setup.cell.working_height_m) < 0.005)
    # ... lowered only after the robot had left, and released at home after that.
    assert first(sig.coils.yn1) > left
    assert first(~sig.coils.y2 & (np.arange(len(sig.coils.y2)) > first(sig.coils.yn1))) > first(sig.coils.yn1)
    last = run.trace.lift[-1]
    assert last.state == LiftMode.UNCLAMPED.value and last.a1 and run.trace.phases[-1] == "done"
    # The cube rode the platform down: it rests on the platform's top at home.
    assert s["cube_final_height_m"] == pytest.approx(
        run.setup.cell.platform_height_m(last.position_m) + 0.025, abs=1e-6)
    assert s["cube_final_height_m"] < cube_z[released] - 0.1


def test_the_cell_task_tracks_as_well_as_a_floor_task(nominal: CellRun) -> None:
    """The platform's top is in the arm's comfortable reach: the error settles inside segment 1 and,
    from the grasp on, stays below 1 mm (with the platform 5 cm higher the arm sits at its joint
    limits over the platform with a 1 cm error)."""
    s = nominal.summary()
    assert s["settled_in_segment_1"]
    grasp = round(s["segment_starts_s"][1] / nominal.dt)
    assert np.max(np.linalg.norm(np.asarray(nominal.trace.xerr)[grasp:], axis=1)) < 1e-3


def test_the_robot_enters_only_with_the_permit_and_the_lift_moves_only_with_robot_clear(nominal: CellRun) -> None:
    sig, st = nominal.signals(), nominal.trace.status
    permit = np.array([s.outputs.permit for s in st])
    clear = np.array([s.outputs.robot_clear for s in st])
    inside = sig.clearance_m <= 0
    assert not np.any(permit & clear)
    assert np.all(permit[np.flatnonzero(inside) - 1])  # every inside tick acted on a permit given the tick before
    moving = sig.coils.y1 | sig.coils.yn1
    assert np.all(clear[np.flatnonzero(moving) - 1])


def test_a_slow_lift_makes_the_robot_wait_at_the_gate_and_the_cell_still_succeeds() -> None:
    base = setup()
    slow = replace(base, lift=replace(base.lift, supply_flow_m3_s=base.lift.supply_flow_m3_s / 5))
    run = simulate_cell(slow)
    s = run.summary()
    assert s["cell"]["waited_at_gate_s"] > 1.0, "the robot did not wait for the slow lift"
    assert s["success"] and s["cell_violations"] == 0 and run.ended == "done"
    # While it waited it stayed outside the zone.
    rows = np.asarray(run.trace.rows)
    waiting = rows == run.plan.gate
    assert np.all(run.signals().clearance_m[waiting] > 0)


def tick_in(run: CellRun, segment: str) -> int:
    """A tick in the middle of a segment of the nominal run."""
    starts = run.segment_starts_s()
    i = run.plan.plan.segment_names.index(segment)
    return round((starts[i] + starts[i + 1]) / 2 / run.dt)


def held_still_after(run: CellRun, tick: int) -> bool:
    configs = np.asarray(run.trace.configs)
    return bool(np.all(configs[tick + 3:] == configs[tick + 3]))


def test_a_lift_fault_while_the_robot_is_inside_holds_the_robot_and_reports_an_error(nominal: CellRun) -> None:
    at = tick_in(nominal, "place")
    run = simulate_cell(setup(max_run_s=30.0), (Action(at, "lift_fault", "b2_stuck_open"),))
    s = run.summary()
    assert s["cell_violations"] == 0
    modes = [st.mode for st in run.trace.status]
    assert Mode.HOLD in modes[at:] and run.trace.status[-1].outputs.robot_hold
    assert s["cell"]["faults"] and held_still_after(run, modes.index(Mode.HOLD))
    assert run.result["ended"] == "max_run_s"
    assert not s["success"] and run.ended == "max_run_s"
    assert not any(r.y1 or r.yn1 for r in run.trace.lift[at:])  # the lift never moved under the arm


def test_a_cell_estop_during_the_place_stops_both_machines_until_a_reset(nominal: CellRun) -> None:
    at = tick_in(nominal, "place")
    actions = (Action(at, "cell_estop"), Action(at + 200, "cell_estop_release"))  # released, but no reset
    run = simulate_cell(setup(max_run_s=30.0), actions)
    s = run.summary()
    assert s["cell_violations"] == 0
    assert all(st.outputs.robot_hold for st in run.trace.status[at:])
    assert held_still_after(run, at)
    lift = run.trace.lift[at + 1:]
    assert all(r.state == LiftMode.ESTOP.value for r in lift) and not any(r.y1 or r.yn1 or r.pump for r in lift)


def test_an_operator_lower_request_with_the_arm_over_the_platform_is_refused_with_the_reason(nominal: CellRun) -> None:
    at = tick_in(nominal, "open")
    run = simulate_cell(setup(), (Action(at, "lift_lower"),))
    refused = run.trace.lift[at].refused
    assert refused and "not clear of the lift zone" in refused
    assert run.trace.status[at].robot_inside and not run.trace.lift[at].yn1
    s = run.summary()
    assert s["success"] and s["cell_violations"] == 0 and run.ended == "done"  # the sequence went on


def test_a_permit_withdrawn_mid_approach_stops_the_robot_outside_the_zone(nominal: CellRun) -> None:
    """The lift faults (B2 lost) while the robot approaches: the permit goes, and the robot, whose
    reference is already on its way in, is stopped by the controller's zone guard at the wall."""
    entered = first(nominal.signals().clearance_m <= 0)
    at = entered - 40  # 0.4 s before the nominal run entered
    run = simulate_cell(setup(max_run_s=25.0), (Action(at, "lift_fault", "b2_stuck_open"),))
    s = run.summary()
    assert s["cell_violations"] == 0
    assert np.all(run.signals().clearance_m[at:] > 0), "the robot entered without the permit"
    assert any(run.trace.guarded) and not s["success"]


def test_cell_violations_catch_a_lift_that_moves_under_the_arm(nominal: CellRun) -> None:
    """The checker is not blind: the nominal run's truth with Y1 forced on while the robot is inside."""
    sig = nominal.signals()
    inside = np.flatnonzero(sig.clearance_m <= 0)
    y1 = sig.coils.y1.copy()
    y1[inside[len(inside) // 2]] = True
    bad = cell_violations(replace(sig, coils=replace(sig.coils, y1=y1)), nominal.setup.cell)
    assert [v.rule for v in bad] == ["lift_moved_with_robot_inside"]


def test_youbot_sim_runs_the_cell_from_the_shipped_yaml(tmp_path) -> None:
    assert youbot_sim(["--config", str(CELL_YAML), "--out", str(tmp_path), "--quiet"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    result = json.loads((tmp_path / "result.json").read_text())
    assert summary["cell_violations"] == 0 and summary["cell"]["ended"] == "done"
    assert result["cube_final_height_m"] == summary["cube_final_height_m"] > 0.05
    assert (tmp_path / "cell_timeline.png").stat().st_size > 10_000
    rows = np.loadtxt(tmp_path / "youbot_scene6.csv", delimiter=",")
    assert rows.shape == (result["ticks"], 13) == (summary["steps"] + 1, 13)


def test_a_cell_run_that_max_run_s_cuts_short_is_not_a_success_though_the_cube_is_placed(tmp_path, capsys) -> None:
    """At 26 s the shipped cell has placed the cube and the robot has left (24.62 s), but the lift is still
    lowering: the result is not a success, and youbot-sim says FAILED with the reason and exits 1."""
    run = simulate_cell(setup(max_run_s=26.0))
    assert run.ended == "max_run_s" and run.result["placed"] and not run.result["success"]
    short = tmp_path / "short_cell.yaml"
    short.write_text(CELL_YAML.read_text().replace("max_run_s: 60.0", "max_run_s: 26.0"))
    assert "max_run_s: 26.0" in short.read_text()
    assert youbot_sim(["--config", str(short), "--out", str(tmp_path / "out")]) == 1
    out = capsys.readouterr().out
    assert "FAILED (cell)" in out and "the cell did not finish by cell.max_run_s = 26.00 s" in out
    assert json.loads((tmp_path / "out" / "result.json").read_text())["success"] is False


@pytest.mark.parametrize("task, message", [
    ({"cube_goal": [0.6, -1.2, 0.0]}, "task.cube_goal"),  # 0.6 m beside the platform
    ({"cube_initial": [0.1, -1.0, 0.0]}, "task.cube_initial"),  # the pick inside the zone
    ({"initial_config": [0.0, 0.0, -0.9, 0.0, -0.2, -0.6, -1.4, 0.0]}, "task.initial_config"),  # the robot inside
])
def test_a_task_that_does_not_fit_the_cell_is_refused_by_name(tmp_path, task, message) -> None:
    import yaml

    doc = yaml.safe_load(CELL_YAML.read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["task"].update(task)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc), encoding="utf-8")
    with pytest.raises(Exception, match=message.replace(".", r"\.")):
        CellSetup.from_file(bad)
    assert youbot_sim(["--config", str(bad), "--out", str(tmp_path / "out"), "--quiet"]) == 2


@pytest.mark.parametrize("lift_xy, goal_yaw", [
    ((0.0, 1.2), -np.pi / 2), ((1.2, 1.0), -np.pi / 2), ((-0.8, 1.0), -np.pi / 2),  # each failed before the fix
    ((1.5, -0.5), -np.pi / 2), ((-1.06, 0.82), 1.09),
], ids=["lift-north", "lift-northeast", "lift-northwest", "lift-east-near-the-pick", "lift-west-turned-goal"])
def test_a_moved_lift_cell_finishes_the_whole_robot_waiting_outside(lift_xy, goal_yaw) -> None:
    """The waiting pose keeps the whole robot out, not only {e}: with the lift elsewhere (and the cube's
    goal on its platform) the robot still leaves the zone after the place, so the lift lowers and the
    cell finishes. A waiting pose for {e} alone left the chassis, which trails {e}, inside the zone."""
    from youbot_cell.cell_plan import heading, resting_clearance, waiting_pose

    base = CellSetup.from_file(CELL_YAML)
    sim = base.sim.override("cell", lift_xy=list(lift_xy)).override("task", cube_goal=[*lift_xy, goal_yaw])
    s = CellSetup.of(sim, base.lift)
    wait = waiting_pose(s.sim.task, s.cell, s.sim.trajectory)
    reach = np.hypot(*(wait[:2, 3] - np.asarray(lift_xy)))
    assert reach >= s.cell.zone_radius_m + s.cell.wait_clearance_m - 1e-9
    assert resting_clearance(wait[:2, 3], heading(wait), s.cell) >= 0.0
    run = simulate_cell(s)
    summary = run.summary()
    assert run.ended == "done" and summary["success"] and summary["cell_violations"] == 0, summary.get("cell")
    inside = run.signals().clearance_m <= 0  # the physical truth: the robot's measured outline
    entered = first(inside)
    left = first(~inside & (np.arange(len(inside)) > entered))
    assert not np.any(inside[left:]), "the robot went back into the zone after it left"


def test_timeline_labels_in_one_row_never_overlap_and_a_label_takes_the_lowest_free_row() -> None:
    """Greedy packing of the lift's phase labels into lanes (cell_timeline.png, youbot_core.plot_labels.lanes):
    random starts and widths."""
    from youbot_core.plot_labels import lanes

    rng = np.random.default_rng(7)
    starts = np.sort(rng.uniform(0.0, 30.0, 40))
    widths = rng.uniform(0.5, 4.0, 40)
    rows = lanes([(s, s + w) for s, w in zip(starts, widths)], gap=0.1)
    for row in set(rows):
        members = [i for i, r in enumerate(rows) if r == row]
        for a, b in zip(members, members[1:]):
            assert starts[a] + widths[a] + 0.1 <= starts[b]
    for i, row in enumerate(rows):  # every lower row was still busy when label i started
        for lower in range(row):
            last = max(j for j in range(i) if rows[j] == lower)
            assert starts[last] + widths[last] + 0.1 > starts[i]


@pytest.mark.parametrize("fault", ["supply_pressure_loss", "x1_frozen"])
def test_the_params_files_lift_faults_are_the_batch_cells_faults_as_the_lift_node_takes_them(tmp_path, fault) -> None:
    """youbot-sim ran a cell whose lift_node section injected a fault as if the lift were sound, SUCCESS where the
    graph's lift faulted (attack 8, F1): the file's ``inject_faults`` are the lift's from t = 0 in the batch too."""
    import yaml

    from lift_hydraulics.lift_faults import Fault

    doc = yaml.safe_load(CELL_YAML.read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["cell"]["max_run_s"] = 30.0  # the sound cell is done at 28.1 s
    sound, faulty = tmp_path / "sound_cell.yaml", tmp_path / "faulty_cell.yaml"
    sound.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    doc["lift_node"]["ros__parameters"]["inject_faults"] = fault
    faulty.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    from_file = simulate_cell(CellSetup.from_file(faulty))
    explicit = simulate_cell(CellSetup.from_file(sound), faults=frozenset({Fault(fault)}))
    assert from_file.summary() == explicit.summary()
    # The sound cell is done by then; youbot-sim runs CellSetup.from_file(faulty) as here (youbot_cell.cli_cell).
    assert not from_file.result["success"] and from_file.summary()["cell"]["ended"] != "done"
