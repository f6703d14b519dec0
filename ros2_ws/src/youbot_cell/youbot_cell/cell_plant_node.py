"""The workcell's plant_node: the robot's plant with the cell's hooks filled.

It is :class:`youbot_sim.plant_node.PlantNode` (same name, topics and parameters, plus ``cell.*``)
that also reads ``cell/status`` and ``lift/cell_io``. Tick k advances only once the command stamped
t_k, the cell status of t_{k−1} and the lift's scan of t_k are there (lockstep; realtime takes the
newest of each). On the cell's robot hold the plant holds (zero speeds, the gripper as it is)
whatever it is commanded (:class:`youbot_cell.cell_plant.CellPlant`). A released cube rests on the
lift's platform when it is over it (the platform's position from ``lift/cell_io``) and rides it
down. The run ends when the gated reference has finished (the plant steps its own
:class:`youbot_cell.cell_plan.ReferenceGate`, as the trajectory node does), the lift's sequence is
over and the robot is out of the zone, or at ``cell.max_run_s`` (:func:`youbot_cell.cell_plant.run_over`,
as in ``youbot-sim``).
"""

from __future__ import annotations

import sys

import numpy as np
from sensor_msgs.msg import JointState

from youbot_cell.config import CellConfig, CellSimConfig
from youbot_core.task import Task
from youbot_mujoco.plant import refuse_workcell
from youbot_ros import qos, topics
from youbot_ros.main import run_node
from youbot_ros.previous_tick import PreviousTick
from youbot_sim.plant_node import PlantNode
from youbot_cell.cell_plan import ReferenceGate, cell_plan, cell_task
from youbot_cell.cell_plant import AT_HOME, CellPlant, run_over
from youbot_cell.cell_step import NOTHING_GIVEN, CellStatus, LiftIO


class CellPlantNode(PlantNode):
    """The plant of a cell: its tick also waits for the cell's status and the lift's scan."""

    GROUPS = {**PlantNode.GROUPS, "cell": CellConfig}

    def __init__(self, **node_kwargs) -> None:
        super().__init__(**node_kwargs)
        self.gate = ReferenceGate(cell_plan(self.task, self.cell, self.k, self.cfg["trajectory"]))
        self.cell_plant = CellPlant(self.session, self.cell)
        wait = not self.opts.realtime
        self.statuses: PreviousTick[CellStatus] = PreviousTick(wait=wait, first=NOTHING_GIVEN)
        # Looked up by the tick's own stamp (the lift's scan of t_k); before any, the platform at home.
        self.lift_io: PreviousTick[LiftIO] = PreviousTick(wait=wait, first=AT_HOME)
        self.given: CellStatus | None = None
        self.lift: LiftIO | None = None
        self.max_ticks = round(self.cell.max_run_s / self.dt)
        self.create_subscription(JointState, topics.CELL_STATUS, self.on_cell_status, qos.STREAM)
        self.create_subscription(JointState, topics.LIFT_CELL_IO, self.on_lift_io, qos.STREAM)

    def task_as_run(self) -> Task:
        self.cell: CellConfig = self.cfg["cell"]
        refuse_workcell(self.cfg["plant"].engine)  # before any publisher: a refusal leaves nothing on the domain
        return cell_task(self.cfg["task"], self.cell)  # the goal on the platform

    def run_config(self) -> dict:
        cfg = self.cfg
        return CellSimConfig(task=self.task, trajectory=cfg["trajectory"], control=cfg["control"], plant=self.plant,
                         cell=self.cell).to_flat()

    # --- inputs ---------------------------------------------------------------------------------
    def on_cell_status(self, msg: JointState) -> None:
        if (why := self.statuses.take(msg, topics.CELL_STATUS_FIELDS, CellStatus.from_values)) is not None:
            return self.diag.reject(msg.header.stamp, f"cell status dropped: {why}", kind="bad_cell_status")
        self.try_advance()

    def on_lift_io(self, msg: JointState) -> None:
        if (why := self.lift_io.take(msg, topics.LIFT_CELL_IO_FIELDS, LiftIO.from_values)) is not None:
            return self.diag.reject(msg.header.stamp, f"lift/cell_io dropped: {why}", kind="bad_lift_io")
        self.try_advance()

    def tick_inputs_ready(self) -> bool:
        self.given, self.lift = self.statuses.peek(self.previous_stamp_ns()), self.lift_io.peek(self.stamp_ns())
        return self.given is not None and self.lift is not None

    def take_tick_inputs(self) -> None:  # taken: drop them and anything older (realtime: the newest)
        self.given, self.lift = self.statuses.get(self.previous_stamp_ns()), self.lift_io.get(self.stamp_ns())

    def missing_tick_inputs(self) -> list[str]:
        missing = []
        if self.statuses.peek(self.previous_stamp_ns()) is None:
            missing.append(f"{topics.CELL_STATUS} of t_(k-1)")
        if self.lift_io.peek(self.stamp_ns()) is None:
            missing.append(f"{topics.LIFT_CELL_IO} of t_k")
        return missing

    # --- the tick -------------------------------------------------------------------------------
    def run_end(self) -> str | None:
        if self.tick >= self.max_ticks:
            return "max_run_s"
        return "done" if run_over(self.gate.row, self.gate.plan.last, self.lift, self.given) else None

    def hold(self, controls: np.ndarray, gripper: float) -> tuple[np.ndarray, float]:
        self.gate.step(self.given.outputs)
        return self.cell_plant.hold(self.given, self.lift, controls, gripper)

    def final_result(self, ended: str) -> dict:
        return self.cell_plant.result(ended, rejected_inputs=self.diag.counts)

    def unfinished_note(self, ended: str) -> str:
        return "; the cell did not finish by cell.max_run_s" if ended == "max_run_s" else ""


def main(args: list[str] | None = None) -> int:
    return run_node(CellPlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
