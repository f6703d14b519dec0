"""The cell on layouts nobody shipped: the lift moved all round the robot, zones of 0.35 to 0.6 m, picks
within 0.8 m of the lift's axis. Every accepted layout places the cube on the platform, the lift lowers
only after the robot has placed and left, and the graph runs two of them exactly as the batch does.

Two things made such layouts fail (issue 28): a pick close to the lift takes the robot into the zone
before the place (the supervisor then took that visit for the work done, and the lift lowered with the
cube still in the gripper; or, with the lift still moving, it held the robot for good), and the goal's
surface height was compared with float equality."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest

from youbot_core.sim_config import shipped_config
from youbot_cell.cell_plan import cell_plan
from youbot_cell.cell_sim import CellRun, CellSetup, simulate_cell
from youbot_cell.cell_step import CellMemory, LiftSample, cell_tick

CELL_YAML = shipped_config("cell")


@dataclass(frozen=True)
class Layout:
    """The lift's axis (m), its zone's radius (m), the cube's start (x, y m, yaw rad) and its goal's yaw (rad)."""

    lift: tuple[float, float]
    radius: float
    cube: tuple[float, float, float]
    goal_yaw: float

    def cell(self) -> dict:
        return {"lift_xy": list(self.lift), "zone_radius_m": self.radius,
                "platform_half_size_m": min(0.2, self.radius - 0.1)}

    def task(self) -> dict:
        return {"cube_initial": list(self.cube), "cube_goal": [*self.lift, self.goal_yaw]}

    def setup(self) -> CellSetup:
        base = CellSetup.from_file(CELL_YAML)
        sim = base.sim.override("cell", **self.cell()).override("task", **self.task())
        return CellSetup.of(sim, base.lift)

    def axis_distance(self) -> float:
        return float(np.hypot(self.cube[0] - self.lift[0], self.cube[1] - self.lift[1]))


#: From a seeded draw (the lift 1.0-1.8 m from the robot's start in any direction, the pick within 0.8 m
#: of its axis); the robot starts as in cell.yaml, at (-0.3, 0.2).
LAYOUTS = {
    "southwest": Layout((-1.32, -0.41), 0.55, (-0.78, -0.10, -0.13), -0.42),
    "north": Layout((-0.17, 1.96), 0.42, (0.25, 2.52, -2.99), -1.30),
    "southeast": Layout((0.79, -0.66), 0.39, (0.96, -0.14, -1.35), 2.33),
    "east-northeast": Layout((0.92, 0.70), 0.50, (0.72, 0.14, 1.51), 1.55),
    "southeast-far-pick": Layout((0.70, -0.88), 0.52, (1.03, -0.28, -1.81), 0.34),
    "west": Layout((-1.62, 0.69), 0.59, (-2.27, 0.33, 1.81), -0.78),
    "west-pick-towards-robot": Layout((-1.73, 0.74), 0.38, (-1.12, 0.73, 2.75), 0.0),
    "south": Layout((-0.41, -0.86), 0.55, (0.06, -0.41, -2.57), 0.04),
    "north-northeast": Layout((0.14, 1.55), 0.53, (-0.47, 1.17, 0.0), -0.81),
}


@pytest.fixture(scope="module")
def runs() -> dict[str, CellRun]:
    return {name: simulate_cell(layout.setup()) for name, layout in LAYOUTS.items()}


def test_the_layouts_span_what_the_cell_accepts() -> None:
    bearings = {round(float(np.degrees(np.arctan2(l.lift[1] - 0.2, l.lift[0] + 0.3))) / 90) for l in LAYOUTS.values()}
    assert len(bearings) >= 4  # the lift on every side of the robot
    assert min(l.radius for l in LAYOUTS.values()) < 0.4 and max(l.radius for l in LAYOUTS.values()) > 0.55
    assert all(l.radius < l.axis_distance() <= 0.8 for l in LAYOUTS.values())
    gated = {name: cell_plan(l.setup().sim.task, l.setup().cell, 1, l.setup().sim.trajectory).pick_gate is not None
             for name, l in LAYOUTS.items()}
    assert any(gated.values()) and not all(gated.values())  # picks that need the zone, and picks that do not


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_every_accepted_layout_places_the_cube_and_the_lift_lowers_only_after_the_place(runs, name) -> None:
    run = runs[name]
    summary = run.summary()
    assert run.ended == "done" and summary["success"] and summary["cell_violations"] == 0, summary["cell"]
    sig = run.signals()  # the physical truth: the robot's outline, the lift's coils
    inside = sig.clearance_m <= 0
    gripper = np.asarray(run.trace.gripper)
    released = int(np.flatnonzero(np.diff(gripper) < 0)[-1]) + 1  # the gripper opens over the platform
    assert inside[released], "the cube was let go outside the zone"
    left = released + int(np.argmax(~inside[released:]))
    lowering = np.flatnonzero(sig.coils.yn1)
    assert lowering.size and lowering[0] > left, "the lift lowered before the robot had placed and left"
    assert not np.any((sig.coils.y1 | sig.coils.yn1) & inside)


def test_a_pick_that_needs_the_zone_waits_for_the_permit_before_it_starts(runs) -> None:
    """The southwest pick stands the chassis in the zone: the reference waits on its first row until the
    permit comes, so the robot never meets a moving lift there."""
    run = runs["southwest"]
    assert run.plan.pick_gate == 0
    statuses = run.trace.status
    first_permit = next(i for i, s in enumerate(statuses) if s.outputs.permit)
    rows = np.asarray(run.trace.rows)
    assert np.all(rows[: first_permit + 1] == 0) and rows[first_permit + 2] == 1
    inside = run.signals().clearance_m <= 0
    assert inside[: run.plan.gate].any()  # it did go into the zone for the pick


def test_a_visit_without_a_place_is_no_work_done() -> None:
    """The supervisor's work_done is the place (the gripper opening in the zone) followed by leaving, not any
    visit: a robot that enters and leaves with its gripper closed has done nothing the lift can lower for."""
    from youbot_cell.config import CellConfig

    cfg = CellConfig(lift_xy=[1.0, 0.0], zone_radius_m=0.3, working_height_m=0.2)
    at_work = LiftSample(0.2, b2=True)
    outside, near = np.zeros(12), np.zeros(12)
    near[1] = 0.5  # the chassis' front over the zone's wall

    def visit(mem: CellMemory, opens: bool) -> tuple[CellMemory, object]:
        for config, gripper in ((outside, 1.0), (near, 1.0), (near, 0.0 if opens else 1.0), (outside, 0.0)):
            mem, status = cell_tick(mem, cfg, config, at_work, 0.01, gripper=gripper)
        return mem, status

    mem = CellMemory()
    for _ in range(6):  # the lift reports ready: the permit comes
        mem, status = cell_tick(mem, cfg, outside, at_work, 0.01, gripper=1.0)
    assert status.outputs.permit
    mem, status = visit(mem, opens=False)
    assert not status.robot_inside and not status.work_done
    mem, status = visit(mem, opens=True)
    assert not status.robot_inside and status.work_done


def test_a_goal_height_equal_to_the_platform_top_up_to_rounding_is_taken(tmp_path) -> None:
    """0.05 + 0.16 is 0.21000000000000002 in floating point: a goal surface of 0.21 m is the platform's top."""
    import yaml

    from youbot_batch.cli_sim import main as youbot_sim

    doc = yaml.safe_load(CELL_YAML.read_text(encoding="utf-8"))
    params = doc["/**"]["ros__parameters"]
    params["cell"].update(platform_height_at_home_m=0.05, working_height_m=0.16)
    params["task"]["goal_surface_height_m"] = 0.21
    path = tmp_path / "cell.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    setup = CellSetup.from_file(path)
    assert setup.sim.task.goal_surface_height_m == pytest.approx(0.21, abs=1e-12)
    params["task"]["goal_surface_height_m"] = 0.2  # a centimetre off is still a contradiction
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    assert youbot_sim(["--config", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2


@pytest.mark.parametrize("name", ["southwest", "southeast-far-pick"])
def test_two_layouts_run_in_the_graph_exactly_as_in_the_batch(tmp_path, runs, name) -> None:
    """One whose pick needs the zone (the pick gate) and one whose pick does not."""
    from .cellgraph import analyse, cell_params, run_cell_graph

    layout = LAYOUTS[name]
    proc = run_cell_graph(cell_params(tmp_path, cell=layout.cell(), task=layout.task()), tmp_path / "run")
    assert proc.returncode == 0, proc.stderr
    summary, sig = analyse(tmp_path / "run" / "bag")
    batch = runs[name]
    assert summary["cell"] == batch.summary()["cell"]
    assert summary["success"] and summary["cell_violations"] == 0
    assert np.max(np.abs(sig.scene6 - batch.scene6_rows())) < 1e-9
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    assert result["success"] and result["ended"] == "done"
